#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The view's cost, measured (figures for docs/view.md; no assertions): for 0, 1 and 5 scripted WebSocket clients
of `armmon serve --view` at 60 Hz, the frames each client received per wall second, and the control thread's
cycle and step lateness over the same window from (server-stats) (the histogram `armmon bench --realtime`
reads). One more client moves the arm back and forth all along, so the cycles run a motion.

    bench_view.py ARMMON [--seconds S] [--timing NAME] [--clients LIST]"""

import argparse
import json
import os
import platform
import re
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "serve"))
from armmon_server import Server, alist, parse  # noqa: E402
from browser import WebSocket  # noqa: E402


def reader(port, stop, counts, index):
    ws = WebSocket("127.0.0.1", port, "/ws")
    try:
        while not stop.is_set():
            if json.loads(ws.recv())["type"] == "frame":
                counts[index] += 1
    except ConnectionError:
        pass  # the daemon stopped at the end of the run
    finally:
        ws.close()


def mover(client, stop):
    while not stop.is_set():
        client.request("(move-relative #(0 0 -8 0 0 0))", timeout=60)
        client.request("(move-relative #(0 0 8 0 0 0))", timeout=60)


def lateness(stats, key):
    value = alist(stats[key])
    return value["p50"] * 1e3, value["p99"] * 1e3, value["max"] * 1e3


def run(armmon, n, seconds, timing):
    with Server(armmon, "--view", "0", "--timing", timing, pace="realtime", timeout=60) as server:
        port = int(re.match(r"view on http://[0-9.]+:(\d+)/", server.process.stdout.readline().decode()).group(1))
        stop = threading.Event()
        counts = [0] * n
        threads = [threading.Thread(target=reader, args=(port, stop, counts, i), daemon=True) for i in range(n)]
        for t in threads:
            t.start()
        moving = server.client(timeout=120)
        move = threading.Thread(target=mover, args=(moving, stop), daemon=True)
        move.start()
        time.sleep(2)  # settle: every client connected, the arm moving
        control = server.client()
        control.request("(server-stats reset)")
        before = list(counts)
        start = time.time()
        time.sleep(seconds)
        elapsed = time.time() - start
        after = list(counts)
        stats = alist(parse(control.request("(server-stats)"))[1])
        stop.set()
        rates = [(after[i] - before[i]) / elapsed for i in range(n)]
        cycle, step = lateness(stats, "cycle-lateness"), lateness(stats, "step-lateness")
        print("%d clients | frames/s per client: %s | cycle lateness p50 %.3f p99 %.3f max %.3f ms | "
              "step lateness p50 %.3f p99 %.3f max %.3f ms | %s"
              % (n, " ".join("%.1f" % r for r in rates) or "-", *cycle, *step, stats["realtime"]), flush=True)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("armmon")
    p.add_argument("--seconds", type=float, default=20)
    p.add_argument("--timing", default="modern")
    p.add_argument("--clients", default="0,1,5")
    a = p.parse_args()
    print("machine: %s, %d CPUs, %s; timing %s, %g s per run" % (platform.node(), os.cpu_count(), platform.platform(),
                                                               a.timing, a.seconds))
    for n in [int(v) for v in a.clients.split(",")]:
        run(a.armmon, n, a.seconds, a.timing)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""A real browser's rendering rate (figures for docs/view.md; no assertions): N headless Chromiums (WebGL on
SwiftShader) on one `armmon serve --view`, each page's frames drawn per second (its requestAnimationFrame loop)
and frames received, sampled over a window while one client moves the arm.

    bench_browser.py ARMMON [--browsers LIST] [--seconds S]"""

import argparse
import os
import platform
import re
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "serve"))
from armmon_server import Server  # noqa: E402
from browser import Chromium  # noqa: E402


def mover(client, stop):
    while not stop.is_set():
        client.request("(move-relative #(0 0 -8 0 0 0))", timeout=60)
        client.request("(move-relative #(0 0 8 0 0 0))", timeout=60)


def run(armmon, n, seconds):
    with Server(armmon, "--view", "0", pace="realtime", timeout=60) as server:
        port = int(re.match(r"view on http://[0-9.]+:(\d+)/", server.process.stdout.readline().decode()).group(1))
        browsers = [Chromium(width=1000, height=700) for _ in range(n)]
        try:
            for b in browsers:
                b.navigate("http://127.0.0.1:%d/" % port)
            for b in browsers:
                b.wait_for("Number(document.body.dataset.frames || 0) > 10", timeout=120)
            stop = threading.Event()
            threading.Thread(target=mover, args=(server.client(timeout=120), stop), daemon=True).start()
            time.sleep(3)
            before = [int(b.data("frames")) for b in browsers]
            start = time.time()
            fps = [[] for _ in browsers]
            while time.time() - start < seconds:
                for i, b in enumerate(browsers):
                    fps[i].append(int(b.data("fps")))
                time.sleep(1)
            elapsed = time.time() - start
            received = [(int(b.data("frames")) - before[i]) / elapsed for i, b in enumerate(browsers)]
            stop.set()
            print("%d browsers | drawn frames/s (median of 1 s samples): %s | received frames/s: %s"
                  % (n, " ".join(str(sorted(f)[len(f) // 2]) for f in fps), " ".join("%.1f" % r for r in received)),
                  flush=True)
        finally:
            for b in browsers:
                b.close()


def main():
    p = argparse.ArgumentParser()
    p.add_argument("armmon")
    p.add_argument("--browsers", default="1,5")
    p.add_argument("--seconds", type=float, default=15)
    a = p.parse_args()
    print("machine: %s, %d CPUs, %s; load average %s" % (platform.node(), os.cpu_count(), platform.platform(),
                                                         " ".join("%.1f" % v for v in os.getloadavg())))
    for n in [int(v) for v in a.browsers.split(",")]:
        run(a.armmon, n, a.seconds)


if __name__ == "__main__":
    main()

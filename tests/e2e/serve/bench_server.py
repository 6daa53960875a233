# SPDX-License-Identifier: Apache-2.0
"""The server benchmark (docs/performance.md, "Server"): round-trip latency of (status) over loopback, alone and
with 32 other clients at once while a motion runs, and the control loop's lateness meanwhile (real-time pace).

    bench_server.py ARMMON [--quick] [--clients N] [--seconds S]

The load: a controller moving the arm back and forth without pause, and N clients each looping over (status),
(tool-pose) and (+ 1 2) (the last two evaluated in the client's own sandbox process), as fast as replies come.
The measuring client sends one (status) at a time, from its own process."""

import argparse
import asyncio
import multiprocessing
import os
import platform
import sys
import time

from armmon_server import Server, alist

MOVES = ["(move-joints #(0 60 -150 0 -30 0))", "(move-joints #(0 45 -180 0 -45 0))"]


def percentile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))]


def measure(client, count):
    samples = []
    for _ in range(count):
        t0 = time.perf_counter()
        reply = client.request("(status)")
        samples.append(time.perf_counter() - t0)
        assert reply.startswith("(ok "), reply
    return samples


async def load_client(port, stop_at, counts):
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    n = 0
    while time.time() < stop_at:
        for request in (b"(status)\n", b"(tool-pose)\n", b"(+ 1 2)\n"):
            writer.write(request)
            await writer.drain()
            line = await reader.readline()
            if not line.startswith(b"(ok"):
                counts.append(("error", line[:200]))
                return
            n += 1
    counts.append(("ok", n))
    writer.close()


def load_process(port, clients, seconds, ready, result):
    async def main():
        counts = []
        stop_at = time.time() + seconds + 3
        tasks = [asyncio.create_task(load_client(port, stop_at, counts)) for _ in range(clients)]
        ready.set()
        await asyncio.gather(*tasks)
        result.put(counts)

    asyncio.run(main())


def controller_process(port, stop, moved):
    from armmon_server import Client
    c = Client(port, timeout=120)
    i = 0
    while not stop.is_set():
        reply = c.request(MOVES[i % 2], timeout=120)
        if not reply.startswith("(ok"):
            moved.put(("error", reply))
            return
        i += 1
    moved.put(("ok", i))


def machine():
    model = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return "%s, %d cores, %s %s" % (model, os.cpu_count(), platform.system(), platform.release())


def ms(seconds):
    return "%.3f" % (seconds * 1e3)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("armmon")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--clients", type=int, default=32)
    parser.add_argument("--seconds", type=float, default=10)
    args = parser.parse_args()
    count = 200 if args.quick else 3000
    clients = 4 if args.quick else args.clients
    seconds = 1.5 if args.quick else args.seconds

    with Server(args.armmon, "--max-clients", str(clients + 8), "--client-mib", "128", pace="realtime") as server:
        probe = server.client(timeout=60)
        measure(probe, 50)  # warm up
        probe.request("(server-stats reset)")
        time.sleep(1.0)
        alone = measure(probe, count)
        idle = alist(alist(probe.value("(server-stats)"))["cycle-lateness"])

        stop = multiprocessing.Event()
        moved = multiprocessing.Queue()
        ready = multiprocessing.Event()
        result = multiprocessing.Queue()
        mover = multiprocessing.Process(target=controller_process, args=(server.port, stop, moved))
        mover.start()
        deadline = time.time() + 10
        while not alist(probe.value("(status)"))["in-motion"] and time.time() < deadline:
            time.sleep(0.01)
        loader = multiprocessing.Process(target=load_process, args=(server.port, clients, seconds, ready, result))
        loader.start()
        ready.wait(30)
        time.sleep(2.0)  # every load client connected, its sandbox started
        probe.request("(server-stats reset)")
        loaded = []
        t_end = time.time() + seconds
        while time.time() < t_end:
            loaded += measure(probe, 20)
        stats = alist(probe.value("(server-stats)"))
        busy = alist(stats["cycle-lateness"])
        steps = alist(stats["step-lateness"])
        loader.join(60)
        counts = result.get(timeout=10)
        stop.set()
        mover.join(60)
        moves = moved.get(timeout=10)
        probe.close()

    errors = [c for c in counts if c[0] != "ok"]
    requests = sum(c[1] for c in counts if c[0] == "ok")
    print("machine: " + machine())
    print("| load | status round trip p50 (ms) | p99 (ms) | cycle lateness p50 / p99 / max (ms) | samples |")
    print("| --- | --- | --- | --- | --- |")
    print("| alone, arm idle | %s | %s | %s / %s / %s | %d |" % (ms(percentile(alone, 0.5)), ms(percentile(alone, 0.99)),
                                                              ms(idle["p50"]), ms(idle["p99"]), ms(idle["max"]), len(alone)))
    print("| %d clients + a motion | %s | %s | %s / %s / %s | %d |" % (
        clients, ms(percentile(loaded, 0.5)), ms(percentile(loaded, 0.99)), ms(busy["p50"]), ms(busy["p99"]),
        ms(busy["max"]), len(loaded)))
    print("load: %d requests from %d clients in %.1f s (%.0f/s), %d moves, step lateness p99 %s ms, errors %s" % (
        requests, clients, seconds + 3, requests / (seconds + 3), moves[1] if moves[0] == "ok" else -1,
        ms(steps["p99"]), errors or "none"))
    ok = not errors and moves[0] == "ok" and loaded and alone
    print("1 passed, 0 failed" if ok else "0 passed, 1 failed")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()

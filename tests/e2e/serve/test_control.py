# SPDX-License-Identifier: Apache-2.0
"""Control of the arm (docs/protocol.md, "Control"): one client at a time; two clients racing for it; a reader cannot
move the arm; the controller disconnecting mid-motion, or missing its heartbeat, stops the motion within a cycle
and the arm holds. Real-time pace, so simulated time matches the wall clock. Usage: test_control.py ARMMON"""

import sys
import threading
import time

from armmon_server import Server, alist, check, error_key, finish, parse, wait_for

ARMMON = sys.argv[1]
CYCLE = 0.028  # s, the paper's ALTER period (the default timing)
LONG_MOVE = "(move-joints #(0 60 -150 0 -30 0))"  # seconds of motion at 30 deg/s
HOME = "(move-joints #(0.0052 49.2457 -188.223 0 -41.0227 -179.9948))"


def status(client):
    return alist(client.value("(status)"))


with Server(ARMMON, pace="realtime") as server:
    watcher = server.client()

    # Two clients race for control: exactly one wins.
    a, b = server.client(), server.client()
    barrier = threading.Barrier(2)
    replies = {}

    def race(name, client):
        barrier.wait()
        replies[name] = client.request("(acquire-control)")

    threads = [threading.Thread(target=race, args=(n, k)) for n, k in (("a", a), ("b", b))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(10)
    winners = [n for n, r in replies.items() if r == "(ok control)"]
    losers = [n for n, r in replies.items() if error_key(r) == "control-held"]
    check("two clients race for control: one wins", len(winners) == 1 and len(losers) == 1, replies)
    controller = a if winners == ["a"] else b
    reader = b if controller is a else a

    # The reader may read but not move.
    before = reader.value("(joint-angles)")
    reply = reader.request("(move-joints #(0 50 -180 0 -40 0))")
    check("a reader cannot move the arm", error_key(reply) == "control-held", reply)
    check("nor change the cell's settings", error_key(reader.request("(set-speed! 10)")) == "control-held")
    check("nor take control", error_key(reader.request("(acquire-control)")) == "control-held")
    time.sleep(0.1)
    after = reader.value("(joint-angles)")
    check("but it may read, and the arm did not move", max(abs(x - y) for x, y in zip(before, after)) < 0.01,
          (before, after))
    check("status tells them apart", status(controller)["control"] == "self" and status(reader)["control"] == "other")

    # Release, then the first motion takes control implicitly.
    check("release", controller.request("(release-control)") == "(ok released)")
    check("a motion takes control implicitly", parse(reader.request(HOME))[0] == "ok")
    check("the mover now holds control", status(reader)["control"] == "self")
    check("the other may not take it", error_key(controller.request("(acquire-control)")) == "control-held")
    reader.request("(release-control)")

    # A controller's crawl does not outlive its control: the next controller starts from the start speeds.
    check("a controller sets a crawl", controller.request("(acquire-control)").startswith("(ok") and
          parse(controller.request("(set-speed! 0.5 1)"))[0] == "ok")
    check("set-speed! below its bound is refused", error_key(controller.request("(set-speed! 1e-300)")) == "out-of-range")
    controller.request("(release-control)")
    check("the next controller gets the start speeds back", all(abs(a - b) < 1e-9 for a, b in zip(reader.value("(set-speed! 50 30)"), [50.0, 30.0])),
          reader.request("(set-speed! 50 30)"))
    reader.request("(release-control)")

    # The controller disconnects mid-motion: the motion stops within a cycle, the arm holds.
    mover = server.client()
    mover.send(LONG_MOVE + "\n")
    moving = wait_for(lambda: status(watcher)["in-motion"])
    check("the motion runs", moving)
    time.sleep(0.3)
    last = status(watcher)
    mover.close()
    t0 = time.time()
    stopped = wait_for(lambda: (lambda s: s if not s["in-motion"] else None)(status(watcher)), poll=0.005)
    check("the controller's disconnect stops the motion", stopped is not None)
    if stopped:
        lag = stopped["time"] - last["time"]
        # last was read just before the close; the poll that saw the stop adds up to a few ms.
        check("within a cycle of the disconnect (%.3f s of simulated time)" % lag, lag < CYCLE + 0.05, lag)
        held = stopped["joints"]
        time.sleep(0.3)
        check("the arm holds", max(abs(x - y) for x, y in zip(held, status(watcher)["joints"])) < 0.05)
    check("control is free again", status(watcher)["control"] == "none")

    # A missed heartbeat stops the controller's motion.
    hb = server.client()
    check("heartbeat opt-in", hb.request("(heartbeat 0.3)") == "(ok 0.3)")
    hb.value(HOME)
    t0 = time.time()
    reply = hb.request(LONG_MOVE, timeout=30)  # nothing else is sent while the motion runs
    elapsed = time.time() - t0
    completion = alist(parse(reply)[1]) if reply and reply.startswith("(ok") else {}
    check("a missed heartbeat aborts the motion", completion.get("reason") == "abort", reply)
    # Not before the heartbeat's 0.3 s (no upper bound: a loaded machine may be slow; the reason tells the abort
    # from the move's own end).
    check("not before the heartbeat (%.2f s)" % elapsed, 0.25 < elapsed, elapsed)
    check("the client is told", any("heartbeat-missed" in e for e in hb.events), hb.events)
    # Kept alive, the same motion runs to its end.
    hb.request("(heartbeat 0)")
    hb.request(HOME, timeout=30)
    hb.request("(heartbeat 0.5)")
    hb.send("(tag m " + "(move-joints #(0 55 -185 0 -40 0))" + ")\n")
    end = None
    for _ in range(200):
        line = hb.request("(ping)")
        if line.startswith("(tag m"):
            end = line
            break
        time.sleep(0.1)
        if hb.buffer:
            pass
    if end is None:
        end = hb.reply(timeout=30)
        while end == "(ok pong)":
            end = hb.reply(timeout=30)
    check("pings keep the heartbeat: the motion completes", end and "(reason . reached)" in end, end)
    hb.close()

    # Abort from any client stops the motion at once.
    mover = server.client()
    mover.send(LONG_MOVE + "\n")
    wait_for(lambda: status(watcher)["in-motion"])
    time.sleep(0.2)
    check("abort from another client", watcher.request("(abort)") == "(ok abort-requested)")
    reply = mover.reply(timeout=10)
    check("the motion ends with reason abort", reply and "(reason . abort)" in reply, reply)
    mover.close()

    for k in (a, b, watcher):
        k.close()
    code, err = server.stop()
    check("clean exit", code == 0, err[-500:])

finish()

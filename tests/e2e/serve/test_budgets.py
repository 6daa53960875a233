# SPDX-License-Identifier: Apache-2.0
"""Budgets and the small ones (docs/protocol.md, "Security" and "Limits"): the sandboxes' total memory budget, the
OOM scores and the cgroup where the machine has one, the CPU budget per peer across reconnections, a sandbox out of
memory replaced, requests pending at a half-close answered, and a client that never reads held to its memory bound
in the daemon. Usage: test_budgets.py ARMMON"""

import socket
import sys
import threading
import time

from armmon_server import Server, alist, check, error_key, finish, parse, wait_for, lines_until_close

ARMMON = sys.argv[1]
LONG_MOVE = "(move-joints #(0 60 -150 0 -30 0))"


# The sandboxes' memory budget: 2 x 128 MiB fit in 300, a third does not until one leaves.
with Server(ARMMON, "--client-mib", "128", "--sandbox-budget-mib", "300") as server:
    a, b, c = server.client(), server.client(), server.client()
    check("a first sandbox within the budget", a.request("(+ 1 2)", timeout=30) == "(ok 3)")
    check("a second", b.request("(+ 1 2)", timeout=30) == "(ok 3)")
    reply = c.request("(+ 1 2)", timeout=30)
    check("a third past the budget is refused with sandbox-budget", error_key(reply) == "sandbox-budget", reply)
    check("the refused client goes on (commands the server answers itself)", c.request("(ping)") == "(ok pong)")
    memory = alist(alist(c.value("(server-stats)"))["sandbox-memory"])
    check("server-stats reports the budget", memory.get("budget-mib") == 300 and memory.get("reserved-mib") == 256
          and memory.get("sandboxes") == 2, memory)
    pids = server.sandbox_pids()
    scores = [open("/proc/%d/oom_score_adj" % p).read().strip() for p in pids]
    check("sandboxes are the OOM killer's first choice (oom_score_adj 1000)", len(pids) == 2
          and scores == ["1000", "1000"], scores)
    wall = memory.get("wall", "")
    if wall.startswith("cgroup v1 ") or wall.startswith("cgroup v2 "):
        directory = wall.split(" ")[2].rstrip(";")
        procs = set(int(x) for x in open(directory + "/cgroup.procs").read().split())
        limit_file = "/memory.limit_in_bytes" if wall.startswith("cgroup v1") else "/memory.max"
        limit = int(open(directory + limit_file).read())
        check("the sandboxes run in the budget's cgroup", set(pids) <= procs, (pids, procs))
        check("whose memory limit is the budget", limit == 300 << 20, limit)
    else:
        print("note: no writable memory cgroup here (%s): the budget is the daemon's accounting only" % wall)
    cpu = alist(c.value("(server-stats)"))["sandbox-cpu"]
    if cpu.startswith("cgroup v1 ") or cpu.startswith("cgroup v2 "):
        cpu_dir = cpu.split(" ")[2]
        procs = set(int(x) for x in open(cpu_dir + "/cgroup.procs").read().split())
        check("the sandboxes run in their CPU group", set(pids) <= procs, (pids, procs))
        weight = open(cpu_dir + ("/cpu.shares" if cpu.startswith("cgroup v1") else "/cpu.weight")).read().strip()
        # The least: v1's 2 shares, v2's weight 1; with cpu.idle the kernel shows the idle class's weight, 3.
        check("whose weight is the least", int(weight) <= 3, weight)
    else:
        check("no CPU group: server-stats says why", cpu.startswith("none ("), cpu)
        cpu_dir = None
    a.close()
    reply = wait_for(lambda: (lambda r: r if r == "(ok 3)" else None)(c.request("(+ 1 2)", timeout=30)))
    check("once a sandbox has gone, the refused client gets one", reply == "(ok 3)", reply)
    b.close()
    c.close()
    code, err = server.stop()
    check("clean exit", code == 0, err[-500:])
    if wall.startswith("cgroup"):
        import os
        check("the cgroup is removed at exit", not os.path.exists(wall.split(" ")[2].rstrip(";")))
    if cpu_dir:
        check("the CPU group is removed at exit", not os.path.exists(cpu_dir))

# A sandbox out of memory is replaced by a fresh one: the session is not stuck on out-of-memory.
with Server(ARMMON, "--client-mib", "128") as server:
    c = server.client()
    reply = None
    for i in range(40):
        reply = c.request("(define big%d (make-list 1000000 %d))" % (i, i), timeout=60)
        if not reply.startswith("(ok"):
            break
    check("definitions run the sandbox out of memory", error_key(reply) == "out-of-memory", reply)
    check("the message says it was replaced and the definitions lost", reply is not None and "replaced" in reply
          and "definitions are lost" in reply, reply)
    check("the next request runs in a fresh sandbox", c.request("(+ 1 2)", timeout=60) == "(ok 3)")
    check("whose definitions are new", error_key(c.request("big0", timeout=30)) == "unbound-variable")
    check("and it has room again", c.request("(begin (define x (make-list 1000000 0)) (length x))", timeout=60)
          == "(ok 1000000)")
    c.close()
    code, err = server.stop()
    check("clean exit", code == 0, err[-500:])

# The CPU budget is the peer's: reconnecting does not start a fresh one; another peer has its own.
with Server(ARMMON, "--client-seconds", "1", "--request-seconds", "5", "--request-mib", "1000000") as server:
    c = server.client()
    reply = c.request("(let loop ((i 0)) (loop (+ i 1)))", timeout=60)
    check("a client spends its peer's CPU budget", error_key(reply) == "client-time-limit", reply)
    check("and is closed", c.line(timeout=30) is None)
    c.close()
    again = server.client()
    reply = again.request("(+ 1 2)", timeout=30)
    check("reconnecting does not reset it", error_key(reply) == "client-time-limit", reply)
    again.close()
    other = server.client(source="127.0.0.2")
    check("another peer has its own", other.request("(+ 1 2)", timeout=30) == "(ok 3)")
    other.close()
    code, err = server.stop()
    check("clean exit", code == 0, err[-500:])

# Half-close: what was sent before the client shut its side is answered, then the connection closes.
with Server(ARMMON, pace="realtime") as server:
    c = server.client()
    c.send("(+ 1 2)\n(tag t (* 6 7))\n(ping)\n")
    c.sock.shutdown(socket.SHUT_WR)
    lines = lines_until_close(c)
    check("requests pending at a half-close are answered", sorted(lines) == sorted(["(ok 3)", "(tag t (ok 42))",
                                                                                    "(ok pong)"]), lines)
    c.close()
    # A controller that half-closes mid-motion: the motion stops (a gone peer must not leave the arm moving), and
    # its completion is still sent.
    mover, watcher = server.client(), server.client()
    mover.send(LONG_MOVE + "\n")
    wait_for(lambda: alist(watcher.value("(status)")).get("in-motion"))
    mover.sock.shutdown(socket.SHUT_WR)
    lines = [l for l in lines_until_close(mover) if not l.startswith("(event ")]
    check("a motion pending at a half-close is stopped, and its completion sent", len(lines) == 1
          and "(reason . abort)" in lines[0], lines)
    status = alist(watcher.value("(status)"))
    check("the arm holds and control is free", status.get("in-motion") is False and status.get("control") == "none",
          status)
    mover.close()
    # A motion still queued behind another request at the half-close does not start.
    late = server.client()
    late.send("(+ 1 2)\n" + LONG_MOVE + "\n")
    late.sock.shutdown(socket.SHUT_WR)
    lines = [l for l in lines_until_close(late) if not l.startswith("(event ")]
    check("a motion queued at a half-close is refused with half-closed", len(lines) == 2 and lines[0] == "(ok 3)"
          and error_key(lines[1]) == "half-closed", lines)
    check("and the arm never moved", alist(watcher.value("(status)")).get("in-motion") is False)
    late.close()
    watcher.close()
    code, err = server.stop()
    check("clean exit", code == 0, err[-500:])

# A client that sends and never reads: the daemon holds about 1 MiB for it (its replies, its requests waiting for
# the sandbox), not what it asks for. Each reply here is 60 KB; the client asks for thousands.
with Server(ARMMON) as server:
    bystander = server.client()
    check("warm-up", bystander.request("(+ 1 1)", timeout=30) == "(ok 2)")
    flooder = server.client()
    check("the flooder's sandbox starts", flooder.request("(string-length (make-string 60000 #\\a))", timeout=30)
          == "(ok 60000)")
    time.sleep(0.5)
    base = server.rss_kb()
    stop = threading.Event()
    sent = [0]

    def flood():
        k = 0
        chunk = "".join("(tag %d (make-string 60000 #\\a))\n" % (k + j) for j in range(500)).encode()
        flooder.sock.settimeout(0.2)
        while not stop.is_set():
            try:
                sent[0] += flooder.sock.send(chunk)
            except socket.timeout:
                pass
            except OSError:
                return

    t = threading.Thread(target=flood)
    t.start()
    peak = base
    for _ in range(40):
        time.sleep(0.1)
        peak = max(peak, server.rss_kb())
    check("meanwhile the others are served", bystander.request("(* 6 7)", timeout=30) == "(ok 42)")
    for _ in range(20):
        time.sleep(0.1)
        peak = max(peak, server.rss_kb())
    stop.set()
    t.join(5)
    grown = (peak - base) / 1024.0
    print("note: the daemon grew %.1f MiB while a client sent %d KB of requests for 60 KB replies and read none"
          % (grown, sent[0] // 1024))
    check("a client that never reads grows the daemon by a few MiB at most (%.1f MiB)" % grown, grown < 12, grown)
    flooder.close()
    bystander.close()
    code, err = server.stop()
    check("clean exit", code == 0, err[-500:])

finish()

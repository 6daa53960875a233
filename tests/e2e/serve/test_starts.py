# SPDX-License-Identifier: Apache-2.0
"""The cap on sandbox processes starting at once (docs/protocol.md, "Second wall: seccomp, no_new_privs, user,
NPROC"): with --sandbox-starts 1, a crowd of clients asking their first evaluation together is started one at a
time, in turn, every one answered; a client that leaves while it waits gives its turn away; the cap never leaks.
Usage: test_starts.py ARMMON"""

import socket
import struct
import sys
import threading
import time

from armmon_server import Server, alist, check, finish

ARMMON = sys.argv[1]
CROWD = 12

with Server(ARMMON, "--sandbox-starts", "1", "--max-clients", "40") as server:
    watcher = server.client()
    stats = lambda: alist(watcher.value("(server-stats)"))
    crowd = [server.client() for _ in range(CROWD)]
    leavers = [server.client() for _ in range(4)]
    seen = {"starting": 0, "waiting": 0}
    stop = threading.Event()

    def watch():
        while not stop.is_set():
            s = stats()
            seen["starting"] = max(seen["starting"], s["sandboxes-starting"])
            seen["waiting"] = max(seen["waiting"], s["sandboxes-waiting"])
            time.sleep(0.01)

    t = threading.Thread(target=watch)
    t.start()
    for i, c in enumerate(crowd):
        c.send("(* %d %d)\n" % (i, i))
    for c in leavers:  # they ask, then leave while they wait their turn
        c.send("(+ 1 1)\n")
    time.sleep(0.2)
    for c in leavers:  # gone for good: a reset (a half-close would still be answered, docs/protocol.md)
        c.sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        c.close()
    replies = [c.reply(timeout=120) for c in crowd]
    stop.set()
    t.join()
    check("every client of the crowd is answered", replies == ["(ok %d)" % (i * i) for i in range(CROWD)], replies)
    check("never more than one sandbox starting at once (--sandbox-starts 1)", seen["starting"] <= 1, seen)
    check("the others waited their turn", seen["waiting"] >= 1, seen)
    s = stats()
    check("no start slot held or waiting once all have started",
          s["sandboxes-starting"] == 0 and s["sandboxes-waiting"] == 0, s)
    late = server.client()
    check("a later client still gets its sandbox", late.request("(+ 2 3)", timeout=60) == "(ok 5)")
    check("a sandbox started for every client answered", s["sandboxes-started"] >= CROWD, s)

finish()

# SPDX-License-Identifier: Apache-2.0
"""Admission (docs/protocol.md, "Security"): whatever other clients do, a new client's (abort) stops a running
motion; the per-peer limit; the request deadline; the idle timer is reset by complete requests only; unused
connections make room; the Unix socket endpoint and its mode. Real sockets; each check is about what happens (a
reason, a key, a closed connection), never how fast. Usage: test_admission.py ARMMON"""

import os
import socket
import stat
import subprocess
import sys
import tempfile
import threading
import time

from armmon_server import Server, alist, check, error_key, finish, parse, wait_for, lines_until_close

ARMMON = sys.argv[1]
LONG_MOVE = "(move-joints #(0 60 -150 0 -30 0))"  # seconds of motion at 30 deg/s
HOME = "(move-joints #(0.0052 49.2457 -188.223 0 -41.0227 -179.9948))"


# 1. The stop gets through: 64 slots taken by clients that pinged once and went quiet, slowloris clients
# dribbling a request that never ends, more idle connections past the limit; a new client's (abort) still stops
# the motion.
with Server(ARMMON, "--max-clients", "64", "--max-per-peer", "500", "--request-deadline", "600", pace="realtime",
            timeout=40) as server:
    mover = server.client()
    check("the mover takes control", mover.request("(acquire-control)") == "(ok control)")
    crowd = []
    for i in range(50):
        c = server.client()
        c.send("(ping)\n")  # a complete request: not an unused connection that could be evicted
        crowd.append(c)
    for c in crowd:
        c.reply(timeout=30)
    slowloris = []
    for i in range(13):
        c = server.client()
        c.send("(+ 1 ")
        slowloris.append(c)
    stop = threading.Event()

    def dribble():
        while not stop.is_set():
            for c in slowloris:
                try:
                    c.sock.send(b" ")
                except OSError:
                    pass
            stop.wait(0.5)

    dribbler = threading.Thread(target=dribble)
    dribbler.start()
    # 64 taken (mover + 50 + 13); 20 more connect and send nothing, filling the emergency slots over and over.
    idle = [server.client() for _ in range(20)]
    time.sleep(0.5)
    mover.send(LONG_MOVE + "\n")
    watcher_status = None

    def mover_in_motion():
        mover.send("(tag s (status))\n")
        line = mover.line(timeout=20)
        while not line.startswith("(tag s"):
            line = mover.line(timeout=20)
        return alist(parse(line)[2][1]).get("in-motion")

    check("the motion runs", wait_for(mover_in_motion))
    late = server.client()
    first = late.line(timeout=20)
    check("a client past the limit is told so in an event", first is not None
          and first.startswith("(event too-many-clients "), first)
    check("it may not evaluate", error_key(late.request("(+ 1 2)")) == "too-many-clients")
    status = late.value("(status)")
    check("it may look: (status)", alist(status).get("in-motion") is True, status)
    check("it may stop the arm: (abort)", late.request("(abort)") == "(ok abort-requested)")
    reply = mover.reply(timeout=30)
    check("the motion ends with reason abort", reply is not None and "(reason . abort)" in reply, reply)
    stats = alist(late.value("(status)"))
    check("the arm holds", stats.get("in-motion") is False, stats)
    check("the crowd is still connected (a full server, not a crashed one)",
          crowd[0].request("(ping)") == "(ok pong)")
    stop.set()
    dribbler.join(5)
    for c in crowd + slowloris + idle + [late, mover]:
        c.close()
    code, err = server.stop()
    check("clean exit", code == 0, err[-500:])

# 2. The request deadline: a request dribbled in a byte at a time is cut off; the idle timer is not reset by bytes.
with Server(ARMMON, "--request-deadline", "1", "--idle-timeout", "1.5") as server:
    loris = server.client()
    loris.send("(+ 1 2")
    spacer = server.client()  # whitespace between requests is not a request: the idle timer runs
    pinger = server.client()
    stop = threading.Event()

    def trickle():
        while not stop.is_set():
            for c, b in ((loris, b" "), (spacer, b" ")):
                try:
                    c.sock.send(b)
                except OSError:
                    pass
            try:
                pinger.send("(ping)\n")
            except OSError:
                pass
            stop.wait(0.2)

    t = threading.Thread(target=trickle)
    t.start()
    lines = lines_until_close(loris)
    check("a request not complete within the deadline is refused and the connection closed",
          lines is not None and any(error_key(l) == "request-deadline" for l in lines), lines)
    lines = lines_until_close(spacer)
    check("a byte at a time does not reset the idle timer", lines is not None
          and any(l.startswith("(event closing idle-timeout") for l in lines), lines)
    stop.set()
    t.join(5)
    pinger.buffer = b""
    try:
        while True:  # drain the pongs
            pinger.sock.settimeout(0.3)
            if not pinger.sock.recv(65536):
                break
    except OSError:
        pass
    check("complete requests do reset it: the pinger stays", pinger.request("(ping)", timeout=10) == "(ok pong)")
    pinger.close()
    code, err = server.stop()
    check("clean exit", code == 0, err[-500:])

# 3. The per-peer limit (here per address on TCP), and unused connections making room.
with Server(ARMMON, "--max-per-peer", "3", "--max-clients", "4", "--request-deadline", "1") as server:
    mine = [server.client() for _ in range(3)]
    for c in mine:
        check("a connection within the peer's limit", c.request("(ping)") == "(ok pong)")
    fourth = server.client()
    first = fourth.line(timeout=10)
    check("past the peer's limit: an event that says so", first is not None
          and first.startswith("(event too-many-from-peer "), first)
    reply = fourth.request("(+ 1 2)")
    check("and a clear error for anything but abort, status, ping", error_key(reply) == "too-many-from-peer", reply)
    check("(ping) still answers", fourth.request("(ping)") == "(ok pong)")
    other = server.client(source="127.0.0.2")  # another address: another peer
    check("another peer is not held to this one's limit", other.request("(+ 1 2)", timeout=30) == "(ok 3)")
    # The server is full now (4): a connection that sends nothing can be evicted once past the deadline.
    for c in mine + [fourth]:
        c.close()
    quiet = server.client(source="127.0.0.3")
    time.sleep(0.3)
    busy = [server.client(source="127.0.0.%d" % k) for k in (4, 5)]
    for c in busy:
        c.request("(ping)")
    time.sleep(1.5)  # past the 1 s deadline: quiet is unused
    newcomer = server.client(source="127.0.0.6")
    reply = newcomer.request("(+ 2 2)", timeout=30)
    check("a full server evicts a connection that never sent a request", reply == "(ok 4)", (reply, newcomer.events))
    lines = lines_until_close(quiet)
    check("the evicted one is told why", lines is not None and any("(event closing evicted" in l for l in lines), lines)
    for c in busy + [other, newcomer]:
        c.close()
    code, err = server.stop()
    check("clean exit", code == 0, err[-500:])

# With --token-file, an emergency slot is for token holders too.
token_dir = tempfile.mkdtemp(prefix="armmon-admission-token-")
token_path = os.path.join(token_dir, "token")
with open(token_path, "w") as f:
    f.write("s3cret-token-17\n")
with Server(ARMMON, "--token-file", token_path, "--max-clients", "1") as server:
    holder = server.client()
    check("the one full session", holder.request("(auth s3cret-token-17)") == "(ok authenticated)")
    stranger = server.client()
    stranger.line(timeout=10)  # the emergency slot's event
    first = stranger.request("(abort)")
    rest = lines_until_close(stranger)
    check("an emergency slot without the token: auth-required, closed", error_key(first) == "auth-required"
          and rest is not None, (first, rest))
    friend = server.client()
    friend.line(timeout=10)
    check("with the token it may abort", friend.request("(auth s3cret-token-17)") == "(ok authenticated)"
          and friend.request("(abort)") == "(ok abort-requested)")
    for c in (holder, stranger, friend):
        c.close()
    code, err = server.stop()
    check("clean exit", code == 0, err[-500:])
os.unlink(token_path)
os.rmdir(token_dir)

# 4. The Unix socket endpoint: mode 600 by default, per-uid limit, removed at exit; TCP off with --port none.
work = tempfile.mkdtemp(prefix="armmon-admission-")
path = os.path.join(work, "armmon.sock")
with Server(ARMMON, "--unix", path, "--max-per-peer", "2") as server:
    mode = stat.S_IMODE(os.stat(path).st_mode)
    check("the socket file is the owner's only (mode 600)", mode == 0o600, oct(mode))
    u = server.client(unix=path)
    check("a request over the Unix socket", u.request("(+ 40 2)", timeout=30) == "(ok 42)")
    u2 = server.client(unix=path)
    u3 = server.client(unix=path)
    first = u3.line(timeout=10)
    check("the per-uid limit (SO_PEERCRED)", first is not None and first.startswith("(event too-many-from-peer ")
          and "uid %d" % os.getuid() in first, first)
    check("TCP is served beside it", server.client().request("(ping)") == "(ok pong)")
    u2.close()
    out = subprocess.run([ARMMON, "client", "--unix", path, "(+ 1 2)"], capture_output=True, text=True, timeout=60)
    check("armmon client --unix PATH", out.returncode == 0 and out.stdout.strip() == "(ok 3)", (out.stdout, out.stderr))
    for c in (u, u2, u3):
        c.close()
    code, err = server.stop()
    check("clean exit", code == 0, err[-500:])
check("the socket file is removed at exit", not os.path.exists(path))

with open(path, "w") as f:
    f.write("not a socket")
try:
    s = Server(ARMMON, "--unix", path)
    s.stop()
    refused = False
except RuntimeError as e:
    refused = "not a socket" in str(e)
check("a file in the socket's place is refused, not replaced", refused and open(path).read() == "not a socket")
os.unlink(path)

# Unix socket only, group mode.
proc = subprocess.Popen([ARMMON, "serve", "--port", "none", "--unix", path, "--unix-mode", "660", "--pace", "fast"],
                        stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=dict(os.environ, GUILE_AUTO_COMPILE="0"))
line = proc.stdout.readline().decode()
check("--port none: the Unix socket only", line.strip() == "listening on unix:" + path, line)
if os.path.exists(path):
    mode = stat.S_IMODE(os.stat(path).st_mode)
    check("--unix-mode 660", mode == 0o660, oct(mode))
    from armmon_server import Client
    c = Client(0, unix=path)
    check("it serves", c.request("(ping)") == "(ok pong)")
    c.close()
proc.terminate()
proc.wait(15)
proc.stdout.close()
proc.stderr.close()
check("and removes it", not os.path.exists(path))
os.rmdir(work)

finish()

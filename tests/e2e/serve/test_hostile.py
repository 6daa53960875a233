# SPDX-License-Identifier: Apache-2.0
"""Hostile input (docs/protocol.md, "Limits"): each item is answered with an error or the connection is closed,
while the daemon stays up, serves another client throughout, keeps its memory bounded and writes nothing to disk.
Usage: test_hostile.py ARMMON"""

import os
import random
import socket
import sys
import tempfile
import threading
import select
import time

from armmon_server import Server, check, children, error_key, finish, rss_kb

ARMMON = sys.argv[1]
DAEMON_RSS_LIMIT_KB = 200 * 1024      # the daemon: Guile, the Bullet cell, buffers
SANDBOX_RSS_LIMIT_KB = 300 * 1024     # a sandbox process under --client-mib 256

workdir = tempfile.mkdtemp(prefix="armmon-hostile-")
server = Server(ARMMON, "--client-mib", "256", "--request-seconds", "1", "--max-clients", "12", cwd=workdir)
bystander = server.client()
peak = {"daemon": 0, "sandbox": 0}


def sample_memory():
    peak["daemon"] = max(peak["daemon"], server.rss_kb())
    for pid in children(server.pid):
        peak["sandbox"] = max(peak["sandbox"], rss_kb(pid))


def still_serving(name):
    sample_memory()
    t0 = time.time()
    reply = bystander.request("(+ 40 2)", timeout=10)
    check(name + ": the daemon still serves others", server.alive() and reply == "(ok 42)", reply)


def closed_with(client, key, name):
    """The next line is (error KEY ...) and then the connection ends."""
    try:
        reply = client.reply(timeout=20)
        end = client.line(timeout=20)
    except (TimeoutError, OSError) as e:
        reply, end = repr(e), "timeout"
    check(name, error_key(reply) == key and end is None, (reply, end))
    client.close()


def send_blindly(client, data, chunk=1 << 16):
    """Sends until done or the server closes; returns bytes sent."""
    sent = 0
    try:
        while sent < len(data):
            sent += client.sock.send(data[sent:sent + chunk])
    except OSError:
        pass
    return sent


# Framing.
c = server.client()
c.send("(+ 1 2))\n")
check("a request then an extra closer: the request is answered", c.reply() == "(ok 3)")
closed_with(c, "unbalanced", "unbalanced parens close the connection")
still_serving("unbalanced")

c = server.client()
sent = send_blindly(c, b"(" * 1000000)
closed_with(c, "too-deep", "a million nested parens")
still_serving("deep")

c = server.client()
big = b'(string-length "' + b"a" * (100 << 20) + b'")'
sent = send_blindly(c, big)
closed_with(c, "request-too-large", "100 MB in one request")
check("the server stopped reading long before 100 MB", sent < (50 << 20), sent)
still_serving("huge request")

c = server.client()
spaces = b" " * (1 << 20)
for _ in range(100):
    c.send(spaces)
check("100 MB of whitespace between requests is skipped", c.request("(ping)", timeout=60) == "(ok pong)")
c.close()
still_serving("100 MB of whitespace")

c = server.client()
rng = random.Random(1)
garbage = bytes(rng.getrandbits(8) for _ in range(100000))
send_blindly(c, garbage)
lines = []
try:
    while True:
        line = c.line(timeout=20)
        if line is None:
            break
        lines.append(line)
except OSError as e:
    lines.append(repr(e))
check("binary garbage is refused and the connection closed",
      lines and error_key(lines[-1]) in ("binary", "invalid-utf8", "bad-syntax", "unbalanced", "too-deep"), lines[-3:])
c.close()
still_serving("binary garbage")

c = server.client()
c.send(b'(string-length "\xff\xfe\xc0\xaf")\n')
closed_with(c, "invalid-utf8", "invalid UTF-8")
still_serving("invalid UTF-8")

c = server.client()
c.send(b"(+ 1 #.(system \"touch pwned\"))\n")
closed_with(c, "bad-syntax", "read-time evaluation syntax")

# The sandbox.
c = server.client()
escapes = {
    "(system \"touch pwned\")": "unbound-variable",
    "(system* \"/bin/touch\" \"pwned\")": "unbound-variable",
    "(open-output-file \"pwned\")": "unbound-variable",
    "(call-with-output-file \"pwned\" (lambda (p) (display 1 p)))": "unbound-variable",
    "(open-input-file \"/etc/passwd\")": "unbound-variable",
    "(load \"/etc/passwd\")": "unbound-variable",
    "(primitive-load \"/etc/passwd\")": "unbound-variable",
    "(@@ (guile) system)": "unbound-variable",
    "((@ (guile) system) \"touch pwned\")": "unbound-variable",
    "(eval '(system \"touch pwned\") (interaction-environment))": "unbound-variable",
    "(primitive-eval '(system \"touch pwned\"))": "unbound-variable",
    "(resolve-module '(guile))": "unbound-variable",
    "(use-modules (ice-9 popen))": "unbound-variable",
    "(current-module)": "unbound-variable",
    "(socket PF_INET SOCK_STREAM 0)": "unbound-variable",
    "(getenv \"HOME\")": "unbound-variable",
    "(exit 3)": "unbound-variable",
    "(with-trace \"pwned.csv\" (lambda () 1))": "unbound-variable",
    "(%trace-start \"pwned.csv\")": "unbound-variable",
    "(set! car cdr)": "syntax-error",
    "(random 10)": "unbound-variable",
    "(sleep 100)": "unbound-variable",
}
for expr, key in escapes.items():
    reply = c.request(expr)
    check("refused: " + expr, error_key(reply) in (key, "unbound-variable", "syntax-error"), reply)
check("still a session after the refusals", c.request("(* 6 7)") == "(ok 42)")
still_serving("escapes")

# Time and size limits: the bystander is answered while another client loops.
t0 = time.time()
c.send("(let loop ((i 0)) (loop (+ i 1)))\n")
time.sleep(0.3)
still_serving("during an endless loop")
# Order, not wall time: the bystander was answered while the loop still ran (its limit had not yet ended it).
replied_already, _, _ = select.select([c.sock], [], [], 0)
check("the bystander was answered while the loop ran", not replied_already and b"\n" not in c.buffer, c.buffer)
reply = c.reply(timeout=60)
check("an endless loop ends with a limit", error_key(reply) in ("time-limit", "memory-limit"), reply)

limits = {
    "(make-vector 100000000 0)": "limit-exceeded",
    "(make-list 100000000 0)": "limit-exceeded",
    "(make-string 100000000 #\\a)": "limit-exceeded",
    "(iota 100000000)": "limit-exceeded",
    "(expt 7 100000000)": "limit-exceeded",
    "(let loop ((x 7)) (loop (* x x)))": "limit-exceeded",
    "(ash 1 100000000)": "limit-exceeded",
    "(string->number \"#e1e100000000\")": "limit-exceeded",
    "(let loop ((s \"ab\")) (loop (string-append s s)))": "limit-exceeded",
    "(let f ((n 0)) (+ 1 (f (+ n 1))))": "stack-limit",
}
for expr, key in limits.items():
    t0 = time.time()
    reply = c.request(expr, timeout=30)
    ok = error_key(reply) in (key, "memory-limit", "time-limit")
    check("limited: %s (%.2f s)" % (expr, time.time() - t0), ok, reply)
    sample_memory()
still_serving("limits")

# A value too deep for Guile's own printer comes back elided.
reply = c.request("(let loop ((i 0) (x '())) (if (= i 100000) x (loop (+ i 1) (list x))))", timeout=30)
check("a deeply nested value is printed bounded", reply.startswith("(ok ((((") and "..." in reply and len(reply) < 70000,
      reply[:80])
reply = c.request("(let ((l (list 1 2 3))) (set-cdr! (cddr l) l) l)")
check("a circular list is printed bounded", reply.startswith("(ok (1 2 3 1") and "..." in reply, reply[:80])

# Single primitives that never reach a safe point: the daemon's backstop stops the sandbox, not the daemon.
t0 = time.time()
reply = c.request("(string-contains (make-string 1000000 #\\a) (string-append (make-string 500000 #\\a) \"b\"))",
                  timeout=60)
check("a primitive looping forever is stopped (%.1f s)" % (time.time() - t0),
      error_key(reply) in ("time-limit", "memory-limit", "sandbox-crashed", "limit-exceeded"), reply)
reply = c.request("(let ((a (let loop ((i 0) (x 0)) (if (= i 1000000) x (loop (+ i 1) (cons x 0))))) "
                  "(b (let loop ((i 0) (x 0)) (if (= i 1000000) x (loop (+ i 1) (cons x 0)))))) (equal? a b))",
                  timeout=60)
check("a primitive recursing too deep in C is contained", reply is not None and (
    reply.startswith("(ok") or error_key(reply) in ("sandbox-crashed", "time-limit", "memory-limit", "stack-limit")),
    reply)
check("the session goes on after its sandbox was replaced", c.request("(+ 1 1)", timeout=30) == "(ok 2)")
still_serving("backstop")

# Memory held by a session's definitions is bounded by its process's limit.
keys = set()
for i in range(40):
    reply = c.request("(define big%d (make-list 1000000 %d))" % (i, i), timeout=60)
    sample_memory()
    if not reply.startswith("(ok"):
        keys.add(error_key(reply))
        break
check("definitions stop at the client's memory limit", keys <= {"memory-limit", "out-of-memory", "sandbox-crashed"}
      and keys, keys)
still_serving("memory")
c.close()

# A flood: a client that sends requests and never reads the replies cannot stall the others.
flooder = server.client()
flood = b"(ping)" * 100000
stop = threading.Event()


def flood_loop():
    while not stop.is_set():
        try:
            flooder.sock.settimeout(0.2)
            flooder.sock.send(flood)
        except socket.timeout:
            pass
        except OSError:
            return


thread = threading.Thread(target=flood_loop)
thread.start()
time.sleep(1.0)
still_serving("during a flood")
sample_memory()
stop.set()
thread.join(5)
flooder.close()

# Too many clients.
extra = [server.client() for _ in range(11)]  # 12 with the bystander
late = server.client()
first = late.line(timeout=10)
check("past --max-clients a client is told so", first is not None and first.startswith("(event too-many-clients "),
      first)
check("and refused anything but abort, status, ping", error_key(late.request("(+ 1 2)")) == "too-many-clients")
check("which still answer (an emergency slot)", late.request("(ping)") == "(ok pong)")
late.close()
for e in extra:
    e.close()
time.sleep(0.3)
still_serving("too many clients")

sample_memory()
check("the daemon's memory stays bounded (peak %d MiB)" % (peak["daemon"] // 1024), peak["daemon"] < DAEMON_RSS_LIMIT_KB)
check("a sandbox's memory stays bounded (peak %d MiB)" % (peak["sandbox"] // 1024),
      peak["sandbox"] < SANDBOX_RSS_LIMIT_KB)
bystander.close()
status, err = server.stop()
check("the daemon exits cleanly", status == 0, (status, err[-800:]))
check("nothing was written to disk", os.listdir(workdir) == [], os.listdir(workdir))
os.rmdir(workdir) if not os.listdir(workdir) else None

finish()

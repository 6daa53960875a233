# SPDX-License-Identifier: Apache-2.0
"""The sandbox's second wall (docs/protocol.md, "Second wall: seccomp, no_new_privs, user, NPROC"): behind a hole
deliberately made in the allow-list, the kernel still refuses a worker what the wall denies, over real sockets.

armmon_escape_test is armmon built with a test-only primitive, (%test-escape WHAT [ARG]), bound in every session:
it calls system(), execve(), opens files for writing, renames, links, deletes, makes sockets, signals and traces
another sandbox, and answers what the kernel said. Each must be refused (EPERM) while threads, a collection and
reading files still work, and the daemon keeps serving. A control run of the same build with the filter turned
off (ARMMON_TEST_NO_WALL=1) sees the same calls succeed: the test would catch a wall that was not there.
armmon itself must not contain the hook; its own sandboxes must show the wall in /proc.
Usage: test_wall.py ARMMON ARMMON_ESCAPE_TEST"""

import os
import shutil
import sys
import tempfile

from armmon_server import Server, check, finish, parse

ARMMON, ESCAPE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
ROOT = os.geteuid() == 0

# The hook is in the test build only.
with open(ARMMON, "rb") as f:
    normal = f.read()
with open(ESCAPE, "rb") as f:
    escape_build = f.read()
check("the test build carries the escape hook (so the next check means something)", b"%test-escape" in escape_build)
check("armmon itself has no escape hook: no %test-escape primitive, no install_test_escape symbol",
      b"%test-escape" not in normal and b"install_test_escape" not in normal and b"ARMMON_TEST_NO_WALL" not in normal)

# A directory anyone may write in, so that only the filter (not the sandbox user's permissions) can refuse.
workdir = tempfile.mkdtemp(prefix="armmon-wall-")
os.chmod(workdir, 0o1777)
existing = os.path.join(workdir, "existing")
with open(existing, "w") as f:
    f.write("x\n")
os.chmod(existing, 0o666)


def attempt(client, what, arg=None):
    expr = '(%%test-escape "%s"%s)' % (what, "" if arg is None else
                                        (" %d" % arg if isinstance(arg, int) else ' "%s"' % arg))
    reply = client.request(expr, timeout=30)
    parsed = parse(reply) if reply else None
    return parsed[1] if parsed and parsed[0] == "ok" else reply


def status_fields(text):
    """The hook's "pid=P uid=U ... nproc=N" as a dict."""
    return dict(w.split("=", 1) for w in str(text).split() if "=" in w)


def proc_status(pid):
    out = {}
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            k, _, v = line.partition(":")
            out[k] = v.split()
    return out


# --- the wall, seen by the sandbox itself and tried from behind the allow-list ---
with Server(ESCAPE, cwd=workdir) as server:
    attacker, victim = server.client(), server.client()
    check("a session starts under the wall", victim.request("(+ 1 2)") == "(ok 3)")
    s = status_fields(attempt(attacker, "status"))
    check("the worker has no_new_privs", s.get("nnp") == "1", s)
    check("the worker runs under a seccomp filter (mode 2)", s.get("seccomp") == "2", s)
    check("the worker runs SCHED_IDLE", s.get("policy") == "SCHED_IDLE", s)
    if ROOT:
        check("the daemon is root: the worker runs as nobody, no groups, with RLIMIT_NPROC",
              s.get("uid") == "65534" and s.get("gid") == "65534" and s.get("groups") == "none"
              and s.get("nproc") not in (None, "unlimited"), s)
    else:
        check("the daemon is not root: the worker keeps its user", s.get("uid") == str(os.getuid()), s)
    attacker_pid = int(s["pid"])
    others = [p for p in server.sandbox_pids() if p != attacker_pid]
    check("the other session's sandbox is there to attack", len(others) == 1, others)
    victim_pid = others[0] if others else 1

    marker = os.path.join(workdir, "system-ran")
    r = attempt(attacker, "system", marker)
    check("system() is refused (the shell never starts)", r != "ok" and "EPERM" in r and not os.path.exists(marker), r)
    r = attempt(attacker, "execve", marker)
    check("execve() is refused: EPERM", r == "EPERM" and not os.path.exists(marker), r)
    check("fork() is refused: EPERM", attempt(attacker, "fork") == "EPERM")
    created = os.path.join(workdir, "created")
    r = attempt(attacker, "create", created)
    check("creating a file is refused: EPERM", r == "EPERM" and not os.path.exists(created), r)
    check("opening a file for writing is refused: EPERM", attempt(attacker, "open-write", existing) == "EPERM")
    check("opening a file for reading still works (Guile loads modules)", attempt(attacker, "open-read", existing) == "ok")
    r = attempt(attacker, "rename", existing)
    check("renaming is refused: EPERM", r == "EPERM" and os.path.exists(existing), r)
    r = attempt(attacker, "link", existing)
    check("linking is refused: EPERM", r == "EPERM" and not os.path.exists(existing + ".link"), r)
    r = attempt(attacker, "unlink", existing)
    check("unlinking is refused: EPERM", r == "EPERM" and os.path.exists(existing), r)
    r = attempt(attacker, "mkdir", os.path.join(workdir, "dir"))
    check("mkdir is refused: EPERM", r == "EPERM" and not os.path.exists(os.path.join(workdir, "dir")), r)
    check("a new socket is refused: EPERM", attempt(attacker, "socket") == "EPERM")
    check("a socket pair is refused: EPERM", attempt(attacker, "socketpair") == "EPERM")
    check("signalling another sandbox is refused: EPERM", attempt(attacker, "kill", victim_pid) == "EPERM")
    check("signalling the daemon is refused: EPERM", attempt(attacker, "kill", server.pid) == "EPERM")
    check("tracing another sandbox is refused: EPERM", attempt(attacker, "ptrace", victim_pid) == "EPERM")
    check("signalling itself still works", attempt(attacker, "kill", attacker_pid) == "ok")

    # What must keep working under the filter: threads (POSIX and Guile's) and the collector.
    check("threads work under the wall (a pthread, a Guile thread)", attempt(attacker, "thread") == "ok")
    check("a collection works under the wall", attempt(attacker, "gc") == "ok")
    heavy = "(let loop ((i 0) (n 0)) (if (< i 3000) (loop (+ i 1) (+ n (length (make-list 2000 i)))) n))"
    check("a GC-heavy request (6e6 pairs) is answered", attacker.request(heavy, timeout=60) == "(ok 6000000)")
    check("the attacked sandbox is unharmed", victim.request("(* 6 7)") == "(ok 42)")
    check("the attacker's session goes on", attacker.request("(+ 1 2)") == "(ok 3)")
    fresh = server.client()
    check("the daemon keeps serving a new client", fresh.request("(+ 2 2)") == "(ok 4)" and server.alive())
    check("nothing was written in the directory",
          sorted(os.listdir(workdir)) == ["existing"], sorted(os.listdir(workdir)))

# --- the control run: the same build without the filter lets the same calls through ---
os.environ["ARMMON_TEST_NO_WALL"] = "1"
try:
    with Server(ESCAPE, cwd=workdir) as server:
        c = server.client()
        s = status_fields(attempt(c, "status"))
        check("control run: no seccomp filter", s.get("seccomp") == "0", s)
        created = os.path.join(workdir, "control-created")
        r = attempt(c, "create", created)
        check("control run: without the filter a file is created (the test sees an escape)",
              r == "ok" and os.path.exists(created), r)
        check("control run: without the filter a socket is made", attempt(c, "socket") == "ok")
        marker = os.path.join(workdir, "control-system-ran")
        attempt(c, "system", marker)
        check("control run: without the filter system() runs its command", os.path.exists(marker))
finally:
    del os.environ["ARMMON_TEST_NO_WALL"]

# --- armmon's own sandboxes, from outside ---
with Server(ARMMON, cwd=workdir) as server:
    c = server.client()
    check("armmon: a session works", c.request("(+ 1 2)") == "(ok 3)")
    pids = server.sandbox_pids()
    check("armmon: one sandbox", len(pids) == 1, pids)
    if pids:
        st = proc_status(pids[0])
        check("armmon's sandbox: seccomp filter and no_new_privs",
              st.get("Seccomp") == ["2"] and st.get("NoNewPrivs") == ["1"], st)
        if ROOT:
            check("armmon's sandbox runs as nobody", st.get("Uid", [""])[0] == "65534", st.get("Uid"))
        policies = []
        for task in os.listdir("/proc/%d/task" % pids[0]):
            with open("/proc/%d/task/%s/stat" % (pids[0], task)) as f:
                policies.append(int(f.read().rsplit(")", 1)[1].split()[38]))
        check("every thread of armmon's sandbox runs SCHED_IDLE (policy 5)", policies and set(policies) == {5},
              policies)
    check("armmon: no (%test-escape)", "unbound-variable" in c.request('(%test-escape "status")'))
    check("armmon: the session goes on", c.request("(+ 1 2)") == "(ok 3)")

# --- root: the Scheme files behind a directory the sandbox user cannot enter (a checkout under /root): Guile starts
# as root and the worker becomes nobody before the first request ---
if ROOT:
    private = tempfile.mkdtemp(prefix="armmon-wall-private-")  # mode 700, root's
    here = os.path.dirname(os.path.abspath(__file__))
    scheme = os.path.join(private, "scheme")
    shutil.copytree(os.path.join(here, "..", "..", "..", "scheme"), scheme)
    for top, dirs, files in os.walk(scheme):
        os.chmod(top, 0o755)
        for name in files:
            os.chmod(os.path.join(top, name), 0o644)
    os.environ["ARMMON_SCHEME_DIR"] = scheme
    try:
        with Server(ARMMON, cwd=workdir) as server:
            held = server.client()  # held open: a closed session's sandbox is gone
            check("root, Scheme files under a directory nobody cannot enter: the sandbox still starts",
                  held.request("(+ 1 2)", timeout=60) == "(ok 3)")
            pids = server.sandbox_pids()
            check("... and runs as nobody", pids and proc_status(pids[0]).get("Uid", [""])[0] == "65534", pids)
    finally:
        del os.environ["ARMMON_SCHEME_DIR"]
        shutil.rmtree(private, ignore_errors=True)

shutil.rmtree(workdir, ignore_errors=True)
finish()

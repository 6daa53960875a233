# SPDX-License-Identifier: Apache-2.0
"""Issue #14 at the command line: the timing profiles' free settings refused with one clear line, the one-line
warning when SCHED_FIFO is refused (run without the right to it: RLIMIT_RTPRIO 0 and, for root, CAP_SYS_NICE out
of the bounding set), and `armmon bench --realtime` printing its fields on a tiny configuration.

    realtime_test.py ARMMON [--bench]

Behaviour only: no figure printed by the bench is checked against a wall-clock bound."""

import os
import resource
import shutil
import subprocess
import sys

ARMMON = sys.argv[1]
ENV = dict(os.environ, GUILE_AUTO_COMPILE="0")
failures = []


def check(condition, what):
    print(("ok   " if condition else "FAIL ") + what)
    if not condition:
        failures.append(what)


def run(args, prefix=(), preexec=None, timeout=300):
    return subprocess.run(list(prefix) + [ARMMON] + args, capture_output=True, text=True, env=ENV, timeout=timeout,
                          preexec_fn=preexec)


def bad_settings():
    for args, key in [(["--alter-period", "1.5"], "whole number of physics steps"),
                      (["--alter-period", "-4"], "--alter-period must be above 0"),
                      (["--alter-period", "nan"], "expected a number of ms"),
                      (["--sensor-period", "0.25"], "--sensor-period must be at least the physics step"),
                      (["--sensor-delay", "-1"], "--sensor-delay must be from 0"),
                      (["--timing", "fast"], "expected paper, ideal or modern")]:
        for command in (["eval"], ["run"]):
            r = run(command + args + ["(+ 1 2)"] if command == ["eval"] else command + args + ["x.scm"])
            lines = r.stderr.strip().splitlines()
            check(r.returncode == 2 and len(lines) == 1 and key in lines[0],
                  "%s %s: exit 2 and one line with '%s' (got %d: %r)" % (command[0], " ".join(args), key,
                                                                       r.returncode, r.stderr.strip()))
    r = run(["insert", "--peg", "round", "--alter-period", "2.5"])
    check(r.returncode == 2 and "whole number of physics steps" in r.stderr, "insert refuses --alter-period 2.5")
    r = run(["bench", "--realtime", "--load", "-1"])
    check(r.returncode == 2 and "--load" in r.stderr, "bench --realtime refuses --load -1")
    for bench in (["bench"], ["bench", "--realtime"]):
        r = run(bench + ["--alter-period", "1.5"])
        check(r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "whole number" in r.stderr,
              "%s refuses --alter-period 1.5 in one line (%r)" % (" ".join(bench), r.stderr.strip()))
    r = run(["serve", "--port", "0", "--sensor-delay", "-2"])
    check(r.returncode == 2 and "--sensor-delay must be from 0" in r.stderr, "serve refuses --sensor-delay -2")
    r = run(["eval", "--timing", "modern", "--alter-period", "4", "(assq-ref (cell-info) 'alter-period)"])
    check(r.returncode == 0 and r.stdout.strip() in ("4.0", "4", "0.004"),
          "--alter-period 4 over modern runs (cell-info alter-period: %r)" % r.stdout.strip())


def no_rt_right():
    def drop_rtprio():
        resource.setrlimit(resource.RLIMIT_RTPRIO, (0, 0))
    prefix = ()
    if os.geteuid() == 0:
        setpriv = shutil.which("setpriv")
        if not setpriv:
            print("skip the refusal: root without setpriv cannot drop CAP_SYS_NICE")
            return
        prefix = (setpriv, "--bounding-set", "-sys_nice", "--inh-caps", "-sys_nice")
    r = run(["eval", "--pace", "realtime", "(+ 1 2)"], prefix=prefix, preexec=drop_rtprio)
    warnings = [l for l in r.stderr.splitlines() if "real-time scheduling not granted" in l]
    check(r.returncode == 0 and r.stdout.strip() == "3", "eval at realtime pace without the right still runs")
    check(len(warnings) == 1 and warnings[0].startswith("armmon: warning:"),
          "one warning line when SCHED_FIFO is refused (stderr %r)" % r.stderr)
    r = run(["eval", "--pace", "fast", "(+ 1 2)"], prefix=prefix, preexec=drop_rtprio)
    check("real-time" not in r.stderr, "no warning at fast pace (nothing asked)")
    r = run(["eval", "--pace", "realtime", "--rt-priority", "0", "(+ 1 2)"], prefix=prefix, preexec=drop_rtprio)
    check("real-time" not in r.stderr, "no warning with --rt-priority 0 (nothing asked)")


def bench():
    r = run(["bench", "--realtime", "--seconds", "0.3", "--load", "2", "--timing", "modern"], timeout=600)
    out = r.stdout
    print(out)
    check(r.returncode == 0, "bench --realtime exit 0 (stderr %r)" % r.stderr[-500:])
    check(out.startswith("machine: ") and "logical CPUs" in out and "kernel Linux" in out, "machine line")
    check("real-time scheduling: " in out, "says whether real-time scheduling was granted")
    check("| cycle lateness p50 / p99 / max (ms) |" in out.replace("| timing | ALTER period | load ", "|", 1)
          or "cycle lateness p50 / p99 / max (ms)" in out, "lateness columns")
    rows = [l for l in out.splitlines() if l.startswith("| modern | 1 ms |")]
    check(len(rows) == 2, "an idle and a loaded row at 1 ms (%d)" % len(rows))
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        check(len(cells) == 13 and cells[3].count("/") == 2 and cells[6].count("/") == 2 and int(cells[4]) > 0
              and int(cells[7]) > 0, "row has daemon and baseline p50/p99/max and counts: %r" % row)
    loaded = [r for r in rows if r.split("|")[3].strip().split()[0] == "2"]  # "2 mixed": clients and load kind
    check(loaded and int(loaded[0].strip("|").split("|")[9]) > 0, "the loaded run served requests")


bad_settings()
no_rt_right()
if "--bench" in sys.argv:
    bench()
print("realtime_test: %d failed" % len(failures))
sys.exit(1 if failures else 0)

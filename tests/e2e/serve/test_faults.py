# SPDX-License-Identifier: Apache-2.0
"""Faults in the cell, on the daemon (docs/faults.md): a client's sandbox process dies while its MCOMPLY runs (the
test kills it by pid, SIGKILL): the daemon stops the arm with a protective stop, sandbox-lost, within a cycle;
the status says so; the arm holds; the stop latches until cleared. And a sensor fault injected into a daemon
(--inject-fault) shows in the status too. Usage: test_faults.py ARMMON"""

import os
import signal
import sys
import time

from armmon_server import Server, alist, check, error_key, finish, parse, wait_for

ARMMON = sys.argv[1]
CYCLE = 0.028  # s, the paper's ALTER period (the default timing)
SIDEWAYS = "(mcomply #(0 0 0 0 0 0) #(2 0 0 0 0 0) #(0 0 0 0 0 0) #(0 0 0 0 0 0) #:timeout 30)"


def status(client):
    return alist(client.value("(status)"))


with Server(ARMMON, pace="realtime") as server:
    watcher = server.client()
    check("nothing latched at the start", status(watcher)["protective-stop"] is False, status(watcher))
    mover = server.client()
    mover.send(SIDEWAYS + "\n")
    check("the motion runs", wait_for(lambda: status(watcher)["in-motion"]) is not None)
    time.sleep(0.3)
    sandboxes = server.sandbox_pids()
    check("one sandbox process: the mover's", len(sandboxes) == 1, sandboxes)
    last = status(watcher)
    os.kill(sandboxes[0], signal.SIGKILL)
    stopped = wait_for(lambda: (lambda s: s if not s["in-motion"] else None)(status(watcher)))
    check("the sandbox's death stops the motion", stopped is not None)
    if stopped:
        lag = stopped["time"] - last["time"]
        # last was read just before the kill; noticing the closed channel and this test's own polling add a few ms
        # on an idle machine, and as much as the scheduler delays this process on a loaded one (0.27 s seen with
        # the suite beside campaigns on 2 cores): the bound here is loose; that the stop follows its detection
        # within one cycle is checked in simulated time by test_cell_faults.cc.
        check("soon after its death (%.3f s of simulated time)" % lag, lag < CYCLE + 1.0, lag)
        check("the status gives the cause", str(stopped["protective-stop"]) == "sandbox-lost", stopped)
        held = stopped["joints"]
        time.sleep(0.3)
        check("the arm holds", max(abs(x - y) for x, y in zip(held, status(watcher)["joints"])) < 1e-3)
    check("the mover's request is answered: its sandbox crashed", error_key(mover.reply()) == "sandbox-crashed")
    check("the daemon lives on", server.alive())
    # The stop latches: a new motion (from a fresh sandbox) is refused until cleared.
    refused = alist(mover.value("(move-relative 0 0 -1 0 0 0)"))
    check("the next motion is refused", str(refused["reason"]) == "protective-stop" and
          str(refused["cause"]) == "sandbox-lost", refused)
    cleared = alist(mover.value("(clear-protective-stop!)"))
    check("clear-protective-stop! clears it", cleared["cleared"] is True and str(cleared["cause"]) == "sandbox-lost",
          cleared)
    check("the status shows it cleared", wait_for(lambda: status(watcher)["protective-stop"] is False) is not None)
    check("then motions run", str(alist(mover.value("(move-relative 0 0 -1 0 0 0)"))["reason"]) == "reached")
    mover.close()
    watcher.close()

# A sensor fault injected into a daemon: the motion ends with its cause, and the status shows it.
with Server(ARMMON, "--inject-fault", "nan@0.5") as server:
    c = server.client()
    done = alist(c.value(SIDEWAYS))
    check("an injected NaN stops the motion: sensor-nan", str(done["cause"]) == "sensor-nan", done)
    check("the status shows sensor-nan",
          wait_for(lambda: str(status(c)["protective-stop"]) == "sensor-nan") is not None, status(c))
    c.close()

finish()

#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The trace's joint torques end to end (issue #12: motor_torques in traces): on `--arm servo` a 10° waist move at
VAL's 30 deg/s stays within the motors' limits, the same move at 180 deg/s (its quintic's acceleration far past
what joint 1's 97.6 N·m gives the arm) shows joint 1 at its limit, -97600 or 97600 N·mm, in the trace's
tau1_Nmm column, and never beyond it. The columns are read by name, as tools/ do.

    servo_saturation_test.py ARMMON DIR

Prints "ok" last on success."""
import csv
import math
import os
import subprocess
import sys

LIMIT_NMM = 97.6e3  # joint 1's peak torque (sim/puma_arm.h), N·mm


def fail(message):
    print(f"FAIL: {message}")
    sys.exit(1)


def torques(armmon, out, speed):
    script = os.path.join(out, f"waist-{speed}.scm")
    trace = os.path.join(out, f"waist-{speed}.csv")
    with open(script, "w") as f:
        f.write(f"(set-speed! 50 {speed})\n(let ((q (joint-angles))) (vector-set! q 0 (+ (vector-ref q 0) 10)) "
                "(move-joints q))\n")
    proc = subprocess.run([armmon, "run", "--arm", "servo", "--seed", "1", "--trace", trace, script],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        fail(f"armmon run at {speed} deg/s: exit {proc.returncode}\n{proc.stdout}\n{proc.stderr}")
    with open(trace) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    if not rows:
        fail(f"the trace at {speed} deg/s has no rows")
    tau = [[float(r[f"tau{j}_Nmm"]) for j in range(1, 7)] for r in rows]
    if not all(math.isfinite(t) for row in tau for t in row):
        fail(f"a joint torque is not finite at {speed} deg/s")
    return [row[0] for row in tau], max(max(abs(t) for t in row[1:3]) for row in tau)


def main():
    armmon, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    slow, slow_held = torques(armmon, out, 30)
    fast, fast_held = torques(armmon, out, 180)
    peak_slow, peak_fast = max(abs(t) for t in slow), max(abs(t) for t in fast)
    print(f"joint 1's peak torque: {peak_slow:.1f} N·mm at 30 deg/s, {peak_fast:.1f} N·mm at 180 deg/s "
          f"(limit {LIMIT_NMM:.0f}); shoulder/elbow hold {slow_held:.0f} N·mm")
    if not 0 < peak_slow < 0.9 * LIMIT_NMM:
        fail(f"the slow move's joint-1 torque {peak_slow} N·mm is not within the limit (or is zero)")
    if abs(peak_fast - LIMIT_NMM) > 0.1:
        fail(f"the fast move's joint-1 torque peaks at {peak_fast} N·mm, not at the limit {LIMIT_NMM}")
    if sum(1 for t in fast if abs(abs(t) - LIMIT_NMM) <= 0.1) < 2:
        fail("the fast move is at its limit for fewer than two cycles")
    if min(slow_held, fast_held) < 1e3:
        fail("the shoulder and elbow carry no weight in the trace (zeros, or N·m not N·mm)")
    print("ok")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The non-convex campaigns' table for docs/nonconvex.md, from their per-trial files.

    tools/nonconvex_report.py [DIR]   (default docs/data/nonconvex)

Reads every DIR/*.jsonl written by `armmon insert --results` (docs/campaigns.md) and prints one markdown row per
peg, its campaigns (one per seed) pooled: trials, inserted under both timings with the Wilson 95 % interval (tools/campaigns.py's), each timing's
count, false successes, and where the failed runs stopped (the stage whose self-check failed, per timing).
"""
import collections
import glob
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from campaigns import wilson  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "docs", "data", "nonconvex")
    print("| peg | trials | inserted (both timings) | Wilson 95 % | paper | ideal | false successes | failed at (paper; ideal) |")
    print("|---|---|---|---|---|---|---|---|")
    pegs = collections.OrderedDict()  # peg -> (seeds, trials), every campaign file of that peg pooled
    for path in sorted(glob.glob(os.path.join(folder, "*.jsonl"))):
        with open(path) as f:
            records = [json.loads(line) for line in f if line.strip()]
        header, trials = records[0], [r for r in records[1:] if "runs" in r]
        # The file's name before its last '-' (l-shape-default, chevron-seed2): the peg's name, for outlines too.
        name = os.path.basename(path).rsplit("-", 1)[0]
        seeds, pooled = pegs.setdefault(name, ([], []))
        seeds.append(str(header["campaign"]["seed"]))
        pooled.extend(trials)
    for peg, (seeds, trials) in pegs.items():
        if not trials:
            continue
        n = len(trials)
        k = sum(1 for t in trials if t["inserted"])
        per = {"paper": 0, "ideal": 0}
        failed = {"paper": collections.Counter(), "ideal": collections.Counter()}
        false_successes = 0
        for t in trials:
            for run in t["runs"]:
                per[run["timing"]] += run["inserted"]
                false_successes += run["false_success"]
                if not run["inserted"]:
                    failed[run["timing"]][run["failed_stage"] or "not seated"] += 1
        lo, hi = wilson(k, n)
        where = "; ".join(", ".join(f"{s} {c}" for s, c in sorted(failed[t].items())) or "-" for t in ("paper", "ideal"))
        print(f"| `{peg}` | {n} (seeds {', '.join(seeds)}) | {k}/{n} ({100 * k / n:.0f} %) | {100 * lo:.0f}-{100 * hi:.0f} % "
              f"| {per['paper']}/{n} | {per['ideal']}/{n} | {false_successes} | {where} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())

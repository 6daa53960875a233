#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The search campaigns' table for docs/strategy.md ("Search first: campaigns"), from their per-trial files.

    tools/search_campaigns.py [DIR] [--armmon build/armmon]      (DIR: default docs/data/search)

Reads every DIR/*.jsonl (`armmon insert --results`, docs/campaigns.md), groups them by peg and vision error, and
prints a Markdown table: trials, inserted under both timings with the Wilson 95 % interval, per timing, false
successes, alarms and errors (runs whose script stopped on an error, with no verdict), how many runs searched and found the hole, the searches' median and longest time per timing,
and the way each went against the formula's pi r^2 / pitch for the distance r it reached (the median ratio); then
each file with its seed, commit and the command that re-runs it (`armmon campaign rerun`).
"""
import argparse
import glob
import json
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from campaigns import rerun_command, wilson  # noqa: E402  the same interval and commands as docs/results.md's

PITCH = 2.25  # mm: the nominal cell's chamfer + clearance (strategy-plan's search-pitch)


def load(directory):
    groups = {}
    for path in sorted(glob.glob(os.path.join(directory, "*.jsonl"))):
        with open(path) as f:
            header = json.loads(f.readline())
            c = header["campaign"]
            key = (c["peg"], c["vision_error_mm"])
            g = groups.setdefault(key, {"trials": [], "files": [], "commits": set()})
            g["files"].append(os.path.basename(path))
            g["commits"].add(header["commit"][:7])
            g["trials"] += [json.loads(line) for line in f if line.strip()]
    return groups


def row(key, g):
    trials = g["trials"]
    n = len(trials)
    k = sum(1 for t in trials if t["inserted"])
    lo, hi = wilson(k, n)
    runs = [r for t in trials for r in t["runs"]]
    per = {}
    for timing in ("paper", "ideal"):
        rs = [r for r in runs if r["timing"] == timing]
        searched = [r for r in rs if r.get("search_s") is not None]
        times = sorted(r["search_s"] for r in searched)
        per[timing] = (sum(1 for r in rs if r.get("inserted")), len(rs), len(searched),
                       sum(1 for r in searched if r.get("searches_found")),
                       statistics.median(times) if times else None, times[-1] if times else None)
    ratios = [r["search_mm"] / (math.pi * r["search_reach_mm"] ** 2 / PITCH) for r in runs
              if r.get("search_mm") is not None and r.get("search_reach_mm") and r["search_reach_mm"] > 2 * PITCH]
    fs = sum(1 for r in runs if r.get("false_success"))
    fa = sum(1 for r in runs if r.get("false_alarm"))
    errors = sum(1 for r in runs if not r.get("ran"))  # the trial script stopped on an error: no verdict
    fmt = lambda x: "-" if x is None else f"{x:.1f}"
    cells = [f"{key[0]}", f"{key[1]} mm ({key[1] / 6.35:.0f}x)", f"{n}", f"{k}/{n} ({100 * k / n:.1f} %)" if n else "-",
             f"{100 * lo:.1f}-{100 * hi:.1f} %"]
    for timing in ("paper", "ideal"):
        ins, m, s, found, med, worst = per[timing]
        cells.append(f"{ins}/{m}; searched {s}, found {found}; {fmt(med)} s median, {fmt(worst)} s longest")
    cells += [f"{fs} / {fa} / {errors}", f"{statistics.median(ratios):.2f} ({len(ratios)} runs)" if ratios else "-"]
    return "| " + " | ".join(cells) + " |"


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    p = argparse.ArgumentParser(description="The search campaigns' table for docs/strategy.md.")
    p.add_argument("dir", nargs="?", default=os.path.join(root, "docs", "data", "search"))
    p.add_argument("--armmon", default=os.path.join(root, "build", "armmon"))
    args = p.parse_args()
    groups = load(args.dir)
    if not groups:
        raise SystemExit(f"search_campaigns: no campaign files in {args.dir}")
    print("| peg | position error | trials | inserted (both timings) | Wilson 95 % | paper runs | ideal runs "
          "| false successes / alarms / errors (runs) | way / (pi r^2 / p) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for key in sorted(groups):
        print(row(key, groups[key]))
    print()
    for key in sorted(groups):
        for name in groups[key]["files"]:
            path = os.path.join(args.dir, name)
            with open(path) as f:
                h = json.loads(f.readline())
            print(f"- `{name}`: seed {h['campaign']['seed']}, commit `{h['commit'][:7]}`, "
                  f"`{rerun_command(args.armmon, path)}`")


if __name__ == "__main__":
    main()

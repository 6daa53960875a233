#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Oriented-insertion campaigns for every library peg, and docs/results.md from them.

    tools/campaigns.py [--armmon build/armmon] [--trials 100] [--jobs 2] [--seed 1] [--out out/campaigns]
                       [--shapes square,rectangle,...] [--clearances default,0.05] [--report-only]

Runs `armmon insert` once per (shape, clearance), keeps each campaign's per-trial file (.jsonl, docs/campaigns.md)
and its JSON summary in --out, and regenerates docs/results.md (the table) and docs/figures/insert-rates.png (the
plot, with gnuplot) from every campaign file found there, so a partial run still gives an honest table. For each
shape that fell short it plots the trace of its first failing trial (re-run with --only when none was kept).
With --out/period/*.jsonl (the ALTER-period sweep, one timing per file with --alter-period, docs/campaigns.md)
it adds the section on time and success against the ALTER period and docs/figures/insert-vs-alter-period.png.

    tools/campaigns.py sweep FILE [--engine local|parallel|slurm] [--out DIR] ...   (tools/campaigns.py sweep --help)
    tools/campaigns.py merge DIR [--armmon build/armmon]

run a sweep file's campaigns as shards, locally, with GNU parallel or as a Slurm job array, and merge each
campaign's shards (docs/campaigns.md); the report is made from the merged files the same way for every engine.
"""
import argparse
import glob
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile

import sweep as sweeps

LIBRARY = ["round", "square", "rectangle", "triangle", "equilateral", "pentagon", "hexagon", "ellipse", "d"]
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def strategy_stages(armmon):
    """The strategy's stages in order (approach, orientation parts 1 and 2, insertion), named as
    scheme/armmon/strategy.scm names them (`strategy-stages`): the keys of a trial's stage fields."""
    expr = "(begin (use-modules (armmon strategy)) (map procedure-name strategy-stages))"
    proc = subprocess.run([armmon, "eval", expr], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True, env=dict(os.environ, GUILE_AUTO_COMPILE="0"))
    names = proc.stdout.strip().strip("()").split()
    if proc.returncode != 0 or len(names) != 4:
        raise SystemExit(f"campaigns: cannot read the strategy's four stages with {armmon} eval: "
                         f"{proc.stderr.strip() or proc.stdout.strip()}")
    return names


def campaign_name(shape, clearance, contact="hull"):
    # The hull backend's files keep their old names; another backend's carry it.
    return f"{shape}-{clearance}" + ("" if contact == "hull" else f"-{contact}")


def run_campaign(args, shape, clearance):
    name = campaign_name(shape, clearance, args.contact)
    out = os.path.join(args.out, name + ".json")
    cmd = [args.armmon, "insert", "--peg", shape, "--trials", str(args.trials), "--jobs", str(args.jobs),
           "--seed", str(args.seed), "--json", out, "--results", out + "l",
           # The world results.md describes (insert's defaults are the uniform error and the unperturbed cell).
           "--vision-model", "gaussian", "--perturb", "nominal", "--contact", args.contact]
    if clearance != "default":
        cmd += ["--clearance", clearance]
    print("$", " ".join(cmd), flush=True)
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    summary = proc.stdout.strip().splitlines()[-1] if proc.stdout.strip() else proc.stderr.strip()
    print(summary, flush=True)
    with open(os.path.join(args.out, name + ".txt"), "w") as f:
        f.write(" ".join(cmd) + "\n" + proc.stdout + proc.stderr)
    return out


def failure_trace(args, data, clearance, rerun=True):
    """Re-runs the first failing trial with its trace and plots it; returns (trial, stage, timing, png) or None.
    Without RERUN (--check) it runs and draws nothing: the png is whatever docs/figures already holds."""
    for r in data["results"]:
        if r["inserted"]:
            continue
        bad = next(x for x in r["runs"] if x.get("outcome") != "inserted")
        png = os.path.join(args.docs, "figures", f"insert-fail-{_safe_label(data)}.png")
        if not rerun:
            return r["trial"], bad.get("failed_stage", bad.get("error")), bad["timing"], png if os.path.exists(png) else None
        kept = os.path.join(data.get("trace_dir") or "-", f"trial-{r['trial']}-{bad['timing']}.csv")
        contact = data.get("header", {}).get("campaign", {}).get("contact", "hull")
        trace_dir = os.path.join(args.out, "traces", campaign_name(data["peg"], clearance, contact))
        if os.path.exists(kept):  # a sweep keeps its failed trials' traces
            trace_dir = os.path.dirname(kept)
        else:
            os.makedirs(trace_dir, exist_ok=True)
            if "path" in data:  # the campaign's own settings, then the one trial and timing, with its trace
                cmd = [args.armmon] + shlex.split(rerun_command(args.armmon, data["path"]))[1:]
            else:  # an older JSON summary: only what it recorded
                cmd = [args.armmon, "insert", "--peg", data["peg"], "--trials", str(data["trials"]), "--seed",
                       str(data["seed"]), "--vision-error",
                       f"{data.get('vision_error_mm', 6.35)},{data.get('vision_error_deg', 5)}"]
                if clearance != "default":
                    cmd += ["--clearance", clearance]
            cmd += ["--only", str(r["trial"]), "--timing", bad["timing"], "--trace-dir", trace_dir]
            subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        csv = os.path.join(trace_dir, f"trial-{r['trial']}-{bad['timing']}.csv")
        if os.path.exists(csv):
            subprocess.run([args.armmon, "plot", csv, "-o", png, "--title",
                            f"{data['peg']} trial {r['trial']} ({bad['timing']}): failed at {bad.get('failed_stage')}"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return r["trial"], bad.get("failed_stage", bad.get("error")), bad["timing"], png if os.path.exists(png) else None
    return None


def stage_field(run, stage, index, kind):
    """Field INDEX of a stage's "reason/time/yaw/dwells" text in a run, as KIND; None if absent or not a number."""
    parts = str(run.get(stage, "")).split("/")
    try:
        value = kind(parts[index])
    except (IndexError, ValueError):
        return None
    return value if value == value else None  # NaN counts as absent


def same_clearance(a, b):
    if "default" in (a, b):
        return a == b
    try:
        return abs(float(a) - float(b)) < 1e-9
    except ValueError:
        return False


def yaw_by_stage(rows, stages):
    """The peg's true yaw after each stage (the stage lines' third field), per timing, over every run."""
    approach, part1, part2, insertion = stages
    out = ["## The yaw, stage by stage", "",
           "Median and largest |yaw| (degrees, ground truth, modulo the shape's symmetry) after each stage, over every "
           "run of every campaign above that reached it (the round peg excluded: it has no yaw), and how often "
           "orientation part 1 left the yaw smaller than the approach did.", "",
           "| timing | runs | " + " | ".join(f"after {st}" for st in stages) +
           " | part 1 shrank the yaw | runs with yaw dwells in part 2 / in the insertion |",
           "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for timing in ("paper", "ideal"):
        yaws = {st: [] for st in stages}
        shrank = both = runs = dwelled2 = dwelled4 = 0
        for data, _, _ in rows:
            if data["peg"] == "round":
                continue
            for r in data["results"]:
                for x in r["runs"]:
                    if x.get("timing") != timing or not x.get("ran"):
                        continue
                    runs += 1
                    got = {st: v for st in stages if (v := stage_field(x, st, 2, float)) is not None}
                    got = {st: abs(v) for st, v in got.items()}
                    dwelled2 += (stage_field(x, part2, 3, int) or 0) > 0
                    dwelled4 += (stage_field(x, insertion, 3, int) or 0) > 0
                    for st, v in got.items():
                        yaws[st].append(v)
                    if approach in got and part1 in got:
                        both += 1
                        shrank += got[part1] < got[approach]
        if not runs:
            continue
        cell = lambda v: f"{sorted(v)[len(v) // 2]:.2f} / {max(v):.2f}" if v else "-"
        out.append(f"| {timing} | {runs} | " + " | ".join(cell(yaws[st]) for st in stages) +
                   f" | {shrank} of {both} | {dwelled2} / {dwelled4} |")
    return out + [""]


def where(path):
    rel = os.path.relpath(path, ROOT)
    return "an out-of-tree directory" if rel.startswith("..") else f"`{rel}`"


def _safe_label(data):
    return "".join(c if c.isalnum() or c in ".-" else "_" for c in data.get("label", data["peg"]))


def campaign_files(args):
    """Every complete campaign in --out: the per-trial files (.jsonl, summarised by `armmon campaign summary`), and
    the JSON summaries of older runs that have none; each as the JSON summary's dict."""
    found = []
    jsonl = sorted(glob.glob(os.path.join(args.out, "*.jsonl")))
    for path in jsonl:
        with open(path) as f:
            header = json.loads(f.readline() or "{}")
        if header.get("format") != "armmon-campaign" or header.get("shard") is not None:
            continue
        with tempfile.NamedTemporaryFile(suffix=".json") as tmp:
            proc = subprocess.run([args.armmon, "campaign", "summary", path, "--json", tmp.name],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            if proc.returncode != 0:
                print(f"skipped {path}: {proc.stderr.strip()}", file=sys.stderr)
                continue
            with open(tmp.name) as f:
                data = json.load(f)
        c = header["campaign"]
        data["header"] = header
        extra = []
        if [c["vision_error_mm"], c["vision_error_deg"]] != [6.35, 5]:
            extra.append(f"vision {c['vision_error_mm']} mm/{c['vision_error_deg']} deg")
        if c["timings"] != ["paper", "ideal"]:
            extra.append(" and ".join(c["timings"]) + " timing")
        if c.get("contact", "hull") != "hull":
            extra.append(f"{c['contact']} contact")
        if extra:
            data["label"] = f"{data['peg']} ({', '.join(extra)})"
        stem = os.path.splitext(path)[0]
        data["trace_dir"] = os.path.join(args.out, "cells", os.path.basename(stem), "traces")
        data["path"] = path
        found.append((path, data))
    for path in sorted(glob.glob(os.path.join(args.out, "*.json"))):
        if path + "l" in jsonl:
            continue
        with open(path) as f:
            found.append((path, json.load(f)))
    return found


def report(args):
    rows = []
    for path, data in campaign_files(args):
        clearance = "default" if data["clearance"] is None else str(data["clearance"])
        stages = {}
        for r in data["results"]:
            if not r["inserted"]:
                for x in r["runs"]:
                    if x.get("outcome") != "inserted":
                        key = f"{x.get('failed_stage', 'error')} ({x['timing']})"
                        stages[key] = stages.get(key, 0) + 1
        rows.append((data, clearance, stages))
    order = {s: i for i, s in enumerate(LIBRARY)}
    rows.sort(key=lambda r: (order.get(r[0]["peg"], 99), r[1] != "default", r[1],
                             r[0].get("header", {}).get("campaign", {}).get("contact", "hull") != "hull"))
    figures = os.path.join(args.docs, "figures")
    os.makedirs(figures, exist_ok=True)
    lines = ["# Oriented insertions: measured success rates", "",
             "Generated by `tools/campaigns.py --report-only --out " + os.path.relpath(args.out, ROOT) +
             "` from the `armmon insert` campaigns in " + where(args.out) +
             "; do not edit by hand (`ctest -R results/` checks that this page regenerates from those files). "
             "Each trial runs the strategy of [strategy.md](strategy.md) in a fresh cell whose world is drawn from the "
             "trial's seed (docs/cell.md): the arm starts at home, clear of the work; the block's pose is drawn over a "
             "120 x 120 mm region with its yaw over the shape's whole symmetry period; the vision system has one "
             "persistent error per trial (Gaussian per axis, sigma = bound / 3, at the paper's 6.35 mm and 5 degrees; "
             "its tails pass the bound) plus per-call noise; the cell is perturbed (`--perturb nominal`: friction, "
             "compliance, payload, sensor calibration, drift and 12-bit counts, chamfer); the clocks drift. The strategy "
             "is told only the nominal cell and the paper's bound. Each trial runs once under `paper` and once under "
             "`ideal` timing (the same world); it counts as inserted only if under both the strategy judged itself "
             "inserted (from the arm's pose and the force sensor) and the ground truth, read after it returned, agrees "
             "(seated within 1 mm of the bottom, tilt under 1 degree). A false success (self-judged inserted, not "
             "seated) must never happen; a false alarm is the reverse. Time and peak force are the paper-timing runs' "
             "(strategy time from the first move, searches and retries included; peak: over the stages, the "
             "root-sum-square of the largest |fx|, |fy| and |fz| samples the monitor saw in a stage, an upper bound on "
             "the largest force: the three may come at different times). Rows run on the hull contact backend (Bullet's GJK "
             "on convex pieces) unless they say `exact contact` (the contact engine of docs/contact.md); each backend "
             "has its own total.", "",
             ] + provenance(args, rows) + [
             "| shape | clearance (mm) | trials | inserted | rate (Wilson 95 % interval) | false successes / false alarms | median time (s) | worst time (s) | median peak (N) | worst peak (N) | failures (stage, timing) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    dat = []
    for data, clearance, stages in rows:
        n, k = data["trials"], data["inserted"]
        fails = ", ".join(f"{v} x {s}" for s, v in sorted(stages.items())) or "-"
        f = lambda v: "-" if v is None else f"{v:.2f}"
        lines.append(f"| {data.get('label', data['peg'])} | {clearance if clearance != 'default' else '0.25 (default)'} | {n} | {k} | "
                     f"{100.0 * k / n:.0f}% ({100 * wilson(k, n)[0]:.0f}-{100 * wilson(k, n)[1]:.0f}%) | "
                     f"{data.get('false_successes', '-')} / {data.get('false_alarms', '-')} | {f(data['time_median_s'])} | {f(data['time_worst_s'])} | "
                     f"{f(data['peak_force_median_N'])} | {f(data['peak_force_worst_N'])} | {fails} |")
        lo, hi = wilson(k, n)
        dat.append((f"{data.get('label', data['peg'])}/{'0.25' if clearance == 'default' else clearance}",
                    100.0 * k / n, 100.0 * lo, 100.0 * hi, k, n))
    backend = lambda d: d.get("header", {}).get("campaign", {}).get("contact", "hull")
    groups = sorted({(c, backend(d)) for d, c, _ in rows}, key=lambda g: (g[0] != "default", g[0], g[1] != "hull"))
    for c, b in groups:  # one total per clearance and contact backend: never two backends added up
        same = [d for d, cc, _ in rows if cc == c and backend(d) == b]
        n = sum(d["trials"] for d in same)
        k = sum(d["inserted"] for d in same)
        fs = sum(d.get("false_successes", 0) for d in same)
        fa = sum(d.get("false_alarms", 0) for d in same)
        lo, hi = wilson(k, n)
        label = "**all**" if b == "hull" else f"**all ({b} contact)**"
        lines.append(f"| {label} | {c if c != 'default' else '0.25 (default)'} | {n} | {k} | {100.0 * k / n:.1f}% "
                     f"({100 * lo:.1f}-{100 * hi:.1f}%) | {fs} / {fa} | | | | | |")
    lines += ["", "![Success rate per shape and clearance](figures/insert-rates.png)", "",
              "![Peak force and time per trial](figures/insert-spread.png)", ""]
    stages = strategy_stages(args.armmon)
    lines += yaw_by_stage(rows, stages)
    short = [(d, c) for d, c, _ in rows if d["inserted"] < d["trials"]]
    if short:
        lines += ["## Where a shape fell short", "",
                  "Every failing run, with its stages' ends (reason / stage time in s / yaw after it, degrees) and "
                  "the final ground truth; the first failing trial of each campaign is re-run with its trace and "
                  "plotted.", ""]
        for data, clearance in short:
            lines.append(f"- **{data.get('label', data['peg'])}**, clearance {clearance}:")
            for r in data["results"]:
                for x in r["runs"]:
                    if x.get("outcome") == "inserted":
                        continue
                    if not x.get("ran"):
                        lines.append(f"  - trial {r['trial']} ({x['timing']}): did not run: {x.get('error')}")
                        continue
                    ends = ", ".join(f"{st} {x[st]}" for st in stages if st in x)
                    lines.append(f"  - trial {r['trial']} ({x['timing']}): failed at `{x.get('failed_stage')}`; "
                                 f"{ends}; depth {x.get('depth_mm')} mm, tilt {x.get('tilt_deg')} deg, yaw "
                                 f"{x.get('yaw_deg')} deg, lateral {x.get('lateral_mm')} mm, peak {x.get('peak_force_N')} N")
            got = failure_trace(args, data, clearance, rerun=not args.check)
            if got:
                trial, stage, timing, png = got
                if "path" in data:  # the campaign's own settings, as armmon spells them from the file
                    again = rerun_command(args.armmon, data["path"]).replace("--timing both", f"--timing {timing}")
                    again += f" --only {trial}"
                else:
                    again = (f"armmon insert --peg {data['peg']} --trials {data['trials']} --seed {data['seed']} "
                             f"--only {trial} --timing {timing}"
                             + (f" --clearance {clearance}" if clearance != "default" else ""))
                lines.append(f"  - re-run of trial {trial}: `{again}`")
                if png:
                    lines.append(f"\n  ![trace](figures/{os.path.basename(png)})\n")
        lines.append("")
    notes = os.path.join(args.docs, "results-diagnosis.md")
    if os.path.exists(notes):
        with open(notes) as f:
            lines += ["## Diagnosis", "", f"(Written by hand from the runs above: `{os.path.relpath(notes, os.path.join(ROOT, 'docs'))}`.)", "",
                      f.read().strip(), ""]
    missing = [f"{s} at {c}" for c in args.clearances.split(",") for s in args.shapes.split(",")
               if not any(d["peg"] == s and same_clearance(cc, c) for d, cc, _ in rows)]
    smallest = min((d["trials"] for d, _, _ in rows), default=0)
    lines += ["## Coverage", "",
              (f"Every library shape at clearances {', '.join(args.clearances.split(','))}; the smallest campaign has "
               f"{smallest} trials." if not missing else
               "Not run (no campaign JSON in the output directory): " + ", ".join(missing) + "."), ""]
    period_lines, period_dat = period_section(args)
    lines += period_lines
    lines += bayonet_section(args)
    text = "\n".join(lines)
    if args.check:
        return check_page(args.check, text)
    with open(os.path.join(args.docs, "results.md"), "w") as f:
        f.write(text)
    if dat:
        rates_plot(dat, os.path.join(args.out, "rates.dat"), os.path.join(figures, "insert-rates.png"))
    spread_plot(args, rows, os.path.join(figures, "insert-spread.png"))
    if period_dat:
        period_plot(period_dat, os.path.join(args.out, "period.dat"),
                    os.path.join(figures, "insert-vs-alter-period.png"))


def bayonet_section(args):
    """The section on the bayonet campaigns (issue #16, docs/bayonet.md) from --out/bayonet/insert-*.jsonl: one row
    per file (one timing each; a shard says which trials it holds), then every failing run with the stage that
    failed and how it ended; [] when there are none."""
    rows = []
    for path in sorted(glob.glob(os.path.join(args.out, "bayonet", "insert-*.jsonl"))):
        with open(path) as f:
            lines = [json.loads(line) for line in f if line.strip()]
        if not lines or lines[0].get("format") != "armmon-campaign" or "bayonet" not in lines[0]["campaign"]:
            continue
        rows.append((path, lines[0], lines[1:]))
    if not rows:
        return []
    median = lambda v: sorted(v)[len(v) // 2] if len(v) % 2 else 0.5 * sum(sorted(v)[len(v) // 2 - 1:len(v) // 2 + 1])
    f = lambda v: f"{v:.1f}" if v is not None else "-"
    out = ["## Bayonets", "",
           "The bayonet campaigns of docs/bayonet.md (issue #16, `armmon insert --bayonet default`, the exact contact "
           "engine): the same world as above, one timing per file; with `--grasp-error DEG,MM` the peg also sits in the "
           "gripper tilted and offset per trial (docs/cell.md, \"The grasp\"). A trial counts as locked when the "
           "strategy judged itself locked (from the arm's pose and the force sensor) and the ground truth agrees (the "
           "tip at the slots' foot, the lock's turn made). Time: simulated, from the first move; peak: as above, over "
           "the stages (files from before the bayonet reported it have none).", "",
           "| file | commit | timing | grasp error (deg, mm) | trials | locked | rate (Wilson 95 % interval) | self-judged locked | false successes / false alarms | errors | median time (s) | worst time (s) | median peak (N) | worst peak (N) |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    failures = []
    for path, header, trials in rows:
        c = header["campaign"]
        runs = [(t, r) for t in trials for r in t["runs"]]
        ran = [r for _, r in runs if r.get("ran")]
        n, k = len(trials), sum(1 for t in trials if t["inserted"])
        lo, hi = wilson(k, n)
        times = [r["time_s"] for r in ran if r.get("time_s") is not None]
        peaks = [r["peak_force_N"] for r in ran if r.get("peak_force_N") is not None]
        g = c.get("grasp_error")
        grasp = f"{g['tilt_deg']}, {g['offset_mm']}" if g else "0, 0"
        shard = header.get("shard")
        name = os.path.basename(path) + (f" (shard {shard['k']}/{shard['n']})" if shard else "")
        out.append(f"| `{name}` | `{header.get('commit', 'unknown')[:7]}` | {', '.join(c['timings'])} | {grasp} | "
                   f"{n} | {k} | "
                   f"{100.0 * k / n:.0f}% ({100 * lo:.1f}-{100 * hi:.1f}%) | "
                   f"{sum(1 for r in ran if r.get('self_judged') == 'locked')} of {len(ran)} runs | "
                   f"{sum(1 for r in ran if r.get('false_success'))} / {sum(1 for r in ran if r.get('false_alarm'))} | "
                   f"{len(runs) - len(ran)} | {f(median(times)) if times else '-'} | {f(max(times)) if times else '-'} | "
                   f"{f(median(peaks)) if peaks else '-'} | {f(max(peaks)) if peaks else '-'} |")
        for t, r in runs:
            if t["inserted"]:
                continue
            if not r.get("ran"):
                failures.append(f"- `{os.path.basename(path)}` trial {t['trial']} (seed {t['seed']}, {r['timing']}): "
                                f"did not run: {r.get('error')}")
                continue
            stage = r.get("failed_stage")
            end = next((st["end"] for st in r.get("stages", []) if st["stage"] == stage), None)
            failures.append(f"- `{os.path.basename(path)}` trial {t['trial']} (seed {t['seed']}, {r['timing']}): "
                            f"{r.get('outcome')}, self-judged {r.get('self_judged')}, failed at `{stage}` ({end}); "
                            f"depth {r.get('depth_mm')} mm, tilt {r.get('tilt_deg')} deg")
    out += [""]
    if failures:
        out += ["Every run that did not lock (why each failed: docs/bayonet.md):", ""] + failures + [""]
    return out


def period_campaigns(args):
    """The ALTER-period sweep's campaigns: every complete per-trial file in --out/period (one timing per file, a
    profile with `--alter-period` laid over it), as (path, header, trials), in library order, then by period."""
    found = []
    for path in glob.glob(os.path.join(args.out, "period", "*.jsonl")):
        with open(path) as f:
            lines = [json.loads(line) for line in f if line.strip()]
        if not lines or lines[0].get("format") != "armmon-campaign" or lines[0].get("shard") is not None:
            continue
        header, trials = lines[0], [t for t in lines[1:] if "trial" in t]
        c = header["campaign"]
        if len(c["timings"]) != 1 or "alter-period_ms" not in c.get("timing_settings", {}) \
                or len(trials) != c["trials"]:
            print(f"skipped {path}: not a complete one-timing campaign with --alter-period", file=sys.stderr)
            continue
        found.append((path, header, trials))
    order = {s: i for i, s in enumerate(LIBRARY)}
    found.sort(key=lambda f: (order.get(f[1]["campaign"]["peg"], 99), f[1]["campaign"]["peg"],
                              f[1]["campaign"]["timing_settings"]["alter-period_ms"]))
    return found


def from_approach_s(run):
    """A run's time from its first contact-seeking stage (the approach's guarded descent) to its end: the sum of
    its stages' own times, so the moves from home (and between retries) are left out; None without stages."""
    times = [float(st["time_s"]) for st in run.get("stages") or [] if st.get("time_s") is not None]
    return sum(times) if times else None


def period_section(args):
    """The section "Insertion time and success against the ALTER period" (issue #14) from --out/period, and the
    plot's rows (period, inserted, trials, whole-trial and from-approach times: median, min, max; pooled over
    the shapes); ([], []) when there is no sweep."""
    found = period_campaigns(args)
    if not found:
        return [], []
    median = lambda v: sorted(v)[len(v) // 2] if len(v) % 2 else 0.5 * sum(sorted(v)[len(v) // 2 - 1:len(v) // 2 + 1])
    spread = lambda v: f"{median(v):.2f} ({min(v):.2f}-{max(v):.2f})" if v else "-"
    missing = [s for s in LIBRARY if s not in {h["campaign"]["peg"] for _, h, _ in found}]
    profiles = sorted({h["campaign"]["timings"][0] for _, h, _ in found})
    commits = sorted({h.get("commit", "unknown") for _, h, _ in found})
    shapes = []
    for _, h, _ in found:
        if h["campaign"]["peg"] not in shapes:
            shapes.append(h["campaign"]["peg"])
    out = ["## Insertion time and success against the ALTER period", "",
           "The same world as above (`--perturb nominal`, Gaussian vision error at the paper's bound, home start, "
           "drawn block), one timing per trial: the " + " and ".join(f"`{p}`" for p in profiles) + " profile "
           "(docs/timing.md) with `--alter-period P` laid over it, so the wrist sensor stays at 1 kHz with its 1 ms "
           "transport and only the ALTER period changes. The strategy derives its gains and speeds from the loop "
           "delay (strategy.md), so a slower loop moves slower by design; at short periods the payload's ring at a "
           "command's start and the ALTER step guard bound them instead (strategy.md). A trial counts as inserted when the "
           "strategy judged itself inserted and the ground truth agrees. Times are simulated seconds, median "
           "(min-max) over the inserted trials: the whole trial (from the first move at home) and from the first "
           "contact-seeking stage (the approach's guarded descent) to seated, the sum of the stages' own times. "
           "Shapes: " + ", ".join(shapes) + "." + (
               " Not in this sweep: " + ", ".join(missing) + "." if missing else ""), "",
           "Made by the build at commit " + ", ".join(f"`{c}`" for c in commits) + "; every campaign, its seed "
           "and the command that re-runs it:", ""]
    for path, h, _ in found:
        out.append(f"- `period/{os.path.basename(path)}`: seed {h['campaign']['seed']}, "
                   f"`{rerun_command(args.armmon, path)}`")
    out += ["", "| shape | ALTER period (ms) | trials | inserted | false successes | median whole trial (s) | "
            "median from approach (s) | median peak (N) | failures (stage) |",
            "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |"]
    periods = sorted({h["campaign"]["timing_settings"]["alter-period_ms"] for _, h, _ in found})
    ran = {}
    for _, h, _ in found:
        ran.setdefault(h["campaign"]["peg"], set()).add(h["campaign"]["timing_settings"]["alter-period_ms"])
    complete = [s for s in shapes if ran[s] == set(periods)]  # the pooled rows compare like with like
    pooled = {}
    for path, h, trials in found:
        period = h["campaign"]["timing_settings"]["alter-period_ms"]
        runs = [(t, x) for t in trials for x in t["runs"]]
        ok = [x for t, x in runs if t["inserted"] and x.get("time_s") is not None]
        whole = [float(x["time_s"]) for x in ok]
        seek = [v for x in ok if (v := from_approach_s(x)) is not None]
        peaks = [float(x["peak_force_N"]) for x in ok if x.get("peak_force_N") is not None]
        fs = sum(bool(x.get("false_success")) for _, x in runs)
        fails = {}
        for t, x in runs:
            if not t["inserted"]:
                key = x.get("failed_stage") or x.get("error") or "not seated"
                fails[key] = fails.get(key, 0) + 1
        k = sum(bool(t["inserted"]) for t in trials)
        out.append(f"| {h['campaign']['peg']} | {period:g} | {len(trials)} | {k} | {fs} | {spread(whole)} | "
                   f"{spread(seek)} | {f'{median(peaks):.1f}' if peaks else '-'} | "
                   + (", ".join(f"{v} x {s}" for s, v in sorted(fails.items())) or "-") + " |")
        if h["campaign"]["peg"] not in complete:
            continue
        p = pooled.setdefault(period, {"k": 0, "n": 0, "fs": 0, "whole": [], "seek": []})
        p["k"] += k
        p["n"] += len(trials)
        p["fs"] += fs
        p["whole"] += whole
        p["seek"] += seek
    dat = []
    for period in sorted(pooled):
        p = pooled[period]
        lo, hi = wilson(p["k"], p["n"])
        out.append(f"| **all** | {period:g} | {p['n']} | {p['k']} ({100 * lo:.0f}-{100 * hi:.0f}%) | {p['fs']} | "
                   f"{spread(p['whole'])} | {spread(p['seek'])} | | |")
        if p["whole"] and p["seek"]:
            dat.append((period, p["k"], p["n"], median(p["whole"]), min(p["whole"]), max(p["whole"]),
                        median(p["seek"]), min(p["seek"]), max(p["seek"])))
    out += ["", f"(The **all** rows and the plot pool the trials of the {len(complete)} shapes run at every "
            f"period ({', '.join(complete)}); the interval is the success rate's Wilson 95 % interval.) What the curve shows is discussed in [timing.md](timing.md), \"Insertion time "
            "against the ALTER period\".", "",
            "![Insertion time and success against the ALTER period](figures/insert-vs-alter-period.png)", ""]
    return out, dat


def period_plot(dat, datfile, png):
    """Median time (min-max bars), whole trial and from the approach, against the ALTER period; success rate on
    the second axis."""
    with open(datfile, "w") as f:
        f.write("# period_ms inserted trials rate_% whole_median whole_min whole_max seek_median seek_min seek_max\n")
        for period, k, n, wm, wl, wh, sm, sl, sh in dat:
            f.write(f"{period:g} {k} {n} {100.0 * k / n:.1f} {wm:.3f} {wl:.3f} {wh:.3f} {sm:.3f} {sl:.3f} {sh:.3f}\n")
    top = max(d[5] for d in dat)
    script = (f"set terminal pngcairo size 900,580 font 'DejaVu Sans,11'; set output '{png}'; "
              "set title 'Oriented insertions against the ALTER period (modern profile, sensor 1 kHz)'; "
              "set xlabel 'ALTER period (ms)'; set xrange [-1:30]; set xtics (1, 4, 8, 16, 28); "
              f"set ylabel 'simulated time (s): median, min-max'; set yrange [0:{1.1 * top:.1f}]; set grid; "
              "set y2label 'inserted (%)'; set y2range [0:110]; set y2tics 0,20,100; set ytics nomirror; "
              "set key outside below horizontal; "
              f"plot '{datfile}' using ($1-0.3):5:6:7 with yerrorlines pt 7 lw 1.5 lc rgb '#1f77b4' "
              "title 'whole trial (from home)', "
              "'' using ($1+0.3):8:9:10 with yerrorlines pt 5 lw 1.5 lc rgb '#d62728' "
              "title 'from the approach (first contact-seeking stage)', "
              "'' using 1:4 axes x1y2 with linespoints pt 9 ps 1.3 dt 2 lc rgb '#2ca02c' title 'inserted (%)'")
    subprocess.run(["gnuplot", "-e", script])


def rerun_command(armmon, path):
    """The `armmon insert` command that re-runs the campaign file PATH, as armmon itself spells it from the file's
    header (`armmon campaign rerun`): one definition of a campaign's settings, in campaign_format.cc."""
    proc = subprocess.run([armmon, "campaign", "rerun", path], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True)
    if proc.returncode != 0:
        raise SystemExit(f"campaigns: {proc.stderr.strip()}")
    return proc.stdout.strip()


# The builds whose cell gave the peg-block pair the square of its friction setting (0.09 for the nominal 0.3): the
# campaigns made with them were measured before the friction fix (docs/cell.md, "Perturbation").
BEFORE_FRICTION_FIX = {"21bf72f97cd7b0740c6af0b8fc099e2249bd98e1", "4744fe3258fb65c8f87f5cd7242adf50c3e73a07",
                       "9a866aac740394700dae5bae8289eccd6b17d6c6"}


def provenance(args, rows):
    """Where the table comes from: each campaign's build (commit), seed and command, from its per-trial file's header."""
    if not rows:
        return []
    commits = sorted({d["header"].get("commit", "unknown") for d, _, _ in rows if "header" in d})
    out = ["Made by the build at commit " + ", ".join(f"`{c}`" for c in commits) + " (each file's header names its "
           "own); every campaign below, its seed and the command that re-runs it:", ""]
    before = [os.path.basename(d["path"]) for d, _, _ in rows
              if "header" in d and d["header"].get("commit") in BEFORE_FRICTION_FIX]
    if before:
        which = "Every campaign here was" if len(before) == len(rows) else "These campaigns were: " + ", ".join(before) + ";"
        out[0:0] = [which + " measured before the friction fix (pair coefficient 0.09; docs/cell.md).", ""]
    for data, clearance, _ in rows:
        h = data.get("header")
        if not h:
            out.append(f"- {data['peg']}, clearance {clearance}: an older JSON summary without its per-trial file")
            continue
        out.append(f"- `{os.path.basename(data['path'])}`: seed {h['campaign']['seed']}, "
                   f"`{rerun_command(args.armmon, data['path'])}`")
    return out + [""]


def check_page(path, text):
    """Compares the page the data makes with the committed one; 0 when they are the same."""
    with open(path) as f:
        committed = f.read()
    if committed == text:
        print(f"ok: {os.path.relpath(path, ROOT)} regenerates from its data")
        return 0
    import difflib
    sys.stdout.writelines(difflib.unified_diff(committed.splitlines(True), text.splitlines(True),
                                               "committed " + os.path.relpath(path, ROOT), "regenerated"))
    print(f"\nFAIL: {os.path.relpath(path, ROOT)} does not regenerate from its data (diff above)")
    return 1


def rates_plot(dat, datfile, png):
    """Draws each (label, rate %, lo %, hi %, inserted, trials) of dat as a point with its Wilson 95 % interval."""
    with open(datfile, "w") as f:
        for i, (label, rate, lo, hi, k, n) in enumerate(dat):
            f.write(f'{i} "{label}" {rate:.2f} {lo:.2f} {hi:.2f} "{k}/{n}"\n')
    if dat:
        # Each rate as a point with its Wilson 95 % interval (with all trials inserted the bar alone says little:
        # 100 % of 20 is at least 84 %), k/n above it, and labels with room below the axis.
        script = (f"set terminal pngcairo size {max(900, 70 * len(dat) + 200)},520 font 'DejaVu Sans,11'; "
                  f"set output '{png}'; set bmargin 10; set lmargin 14; set rmargin 4; "
                  f"set xrange [-0.6:{len(dat) - 0.4}]; set yrange [0:112]; set ytics 0,10,100; "
                  "set ylabel 'inserted (%), Wilson 95 % interval'; "
                  "set xtics rotate by 45 right nomirror font ',10'; set grid y; set key bottom right opaque box; "
                  "set title 'Oriented insertions, vision error 6.35 mm / 5 deg (paper and ideal timing)'; "
                  f"plot '{datfile}' using 1:3:4:5:xtic(2) with yerrorbars pt 7 ps 1.2 lw 1.5 lc rgb '#1f77b4' "
                  "title 'rate (95 % interval)', "
                  f"'' using 1:(($5) + 3):6 with labels font ',9' notitle, "
                  "99 with lines dt 2 lc rgb '#888888' title '99 %'")
        subprocess.run(["gnuplot", "-e", script])


def wilson(k, n, z=1.959964):
    """The Wilson score interval of k successes in n trials (95 % by default), as fractions (lo, hi)."""
    if n <= 0:
        return 0.0, 1.0
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * ((p * (1 - p) / n + z * z / (4 * n * n)) ** 0.5) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def quartiles(values):
    v = sorted(values)
    at = lambda q: v[min(len(v) - 1, int(round(q * (len(v) - 1))))]
    return at(0), at(0.25), at(0.5), at(0.75), at(1)


def spread_plot(args, rows, png):
    """Peak force and strategy time per campaign, paper timing: min, quartiles, max (candlesticks)."""
    path = os.path.join(args.out, "spread.dat")
    drawn = False
    with open(path, "w") as f:
        for i, (data, clearance, _) in enumerate(rows):
            runs = [x for r in data["results"] for x in r["runs"] if x.get("timing") == "paper" and x.get("ran")]
            peaks = [float(x["peak_force_N"]) for x in runs if x.get("peak_force_N") not in (None, "")]
            times = [float(x["time_s"]) for x in runs if x.get("time_s") not in (None, "")]
            if not peaks or not times:
                continue
            label = f"{data['peg']}/{'0.25' if clearance == 'default' else clearance}"
            f.write(f'{i} "{label}" ' + " ".join(f"{v:.3f}" for v in quartiles(peaks) + quartiles(times)) + "\n")
            drawn = True
    if not drawn:  # no paper-timing runs (a sweep of ideal timing only): nothing to plot
        return
    script = (f"set terminal pngcairo size 1000,640; set output '{png}'; set multiplot layout 2,1; "
              f"set xrange [-0.7:{len(rows) - 0.3}]; "
              "set style fill solid 0.4; set boxwidth 0.5; set grid y; set xtics rotate by -45 font ',9'; "
              "set title 'Per trial, paper timing: min, quartiles, median and max'; "
              "set ylabel 'peak force (N)'; "
              f"plot '{path}' using 1:4:3:7:6:xtic(2) notitle with candlesticks whiskerbars 0.5, "
              f"'' using 1:5:5:5:5 notitle with candlesticks lt -1; "
              "set title ''; set ylabel 'strategy time (s)'; "
              f"plot '{path}' using 1:9:8:12:11:xtic(2) notitle with candlesticks whiskerbars 0.5, "
              f"'' using 1:10:10:10:10 notitle with candlesticks lt -1; unset multiplot")
    subprocess.run(["gnuplot", "-e", script])


def sweep_main(argv):
    p = argparse.ArgumentParser(prog="campaigns.py sweep", description=sweeps.__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file")
    p.add_argument("--engine", choices=["local", "parallel", "slurm"], default="local")
    p.add_argument("--out", help="results directory [out/sweeps/NAME]")
    p.add_argument("--armmon", default=os.path.join(ROOT, "build", "armmon"))
    p.add_argument("--jobs", type=int, help="tasks at a time (local: this machine's cores; parallel: per host)")
    p.add_argument("--sshlogin", action="append", help="parallel: a host (':' is this machine), repeatable")
    p.add_argument("--sshloginfile", help="parallel: a file of hosts, one a line (GNU parallel's format)")
    p.add_argument("--sbatch-arg", action="append", default=[], help="slurm: an #SBATCH line, e.g. --partition=x")
    p.add_argument("--no-wait", action="store_true", help="slurm: submit and return (the merge job merges)")
    p.add_argument("--fresh", action="store_true", help="re-run every shard, not only missing or incomplete ones")
    p.add_argument("--no-report", action="store_true")
    args = p.parse_args(argv)
    try:
        sweep = sweeps.read_sweep(args.file)
    except sweeps.SweepError as e:
        print(f"campaigns.py sweep: {e}", file=sys.stderr)
        return 2
    args.armmon = os.path.abspath(args.armmon)
    if not os.access(args.armmon, os.X_OK):
        print(f"campaigns.py sweep: no armmon at {args.armmon} (--armmon PATH)", file=sys.stderr)
        return 2
    tool = {"parallel": "parallel", "slurm": "sbatch"}.get(args.engine)
    if tool and not shutil.which(tool):
        print(f"campaigns.py sweep: --engine {args.engine} needs {tool} (Debian: "
              f"{'parallel' if tool == 'parallel' else 'slurm-client'}), not found", file=sys.stderr)
        return 2
    out = os.path.abspath(args.out or os.path.join(ROOT, "out", "sweeps",
                                                   os.path.splitext(os.path.basename(args.file))[0]))
    os.makedirs(out, exist_ok=True)
    with open(args.file) as f, open(os.path.join(out, "sweep.in"), "w") as g:
        g.write(f.read())
    all_tasks = sweeps.tasks(sweep, out, args.armmon)
    sweeps.write_task_file(out, all_tasks)
    pending = [t for t in all_tasks if args.fresh or not sweeps.shard_complete(t)]
    cells = len(sweeps.cells(sweep))
    print(f"sweep {args.file}: {cells} campaigns x {sweep['shards']} shards x {sweep['trials']} trials; "
          f"{len(pending)} of {len(all_tasks)} shards to run ({args.engine}); results in {out}", flush=True)
    if args.engine == "local":
        failed = sweeps.run_local(all_tasks, pending, args.jobs or os.cpu_count() or 1) if pending else 0
    elif args.engine == "parallel":
        failed = sweeps.run_parallel(out, all_tasks, pending, args.jobs, args.sshlogin, args.sshloginfile) \
            if pending else 0
    else:
        if not pending:
            failed = 0
        else:
            try:
                status = sweeps.run_slurm(out, args.file, all_tasks, pending, args.armmon, args.sbatch_arg,
                                          not args.no_wait)
            except sweeps.SweepError as e:
                print(f"campaigns.py sweep: {e}", file=sys.stderr)
                return 2
            merge_out = os.path.join(out, "slurm", "merge.out")
            if args.no_wait:
                return status
            if os.path.exists(merge_out):
                with open(merge_out) as f:
                    sys.stdout.write(f.read())
            return 0 if status == 0 else 2
    if failed:
        print(f"campaigns.py sweep: {failed} shard task(s) failed (their logs: cells/*/shard-*.log); "
              "run the sweep again to re-run only them", file=sys.stderr)
    return merge_main([out, "--armmon", args.armmon] + (["--no-report"] if args.no_report else []))


def merge_main(argv):
    p = argparse.ArgumentParser(prog="campaigns.py merge",
                                description="Merge each campaign's shards of a sweep's results directory into "
                                            "DIR/CAMPAIGN.jsonl and write the report in DIR/report.")
    p.add_argument("dir")
    p.add_argument("--armmon", default=os.path.join(ROOT, "build", "armmon"))
    p.add_argument("--no-report", action="store_true")
    args = p.parse_args(argv)
    out = os.path.abspath(args.dir)
    problems = sweeps.merge_cells(out, args.armmon)
    for line in problems:
        print(f"campaigns.py merge: {line}", file=sys.stderr)
    if not args.no_report:
        try:
            sweep = sweeps.read_sweep(os.path.join(out, "sweep.in"))
            shapes, clearances = ",".join(sweep["shapes"]), ",".join(sweep["clearances"])
        except sweeps.SweepError:
            shapes, clearances = "", ""
        rargs = argparse.Namespace(out=out, docs=os.path.join(out, "report"), armmon=args.armmon, check=None, shapes=shapes,
                                   clearances=clearances)
        os.makedirs(rargs.docs, exist_ok=True)
        report(rargs)
        print(f"report: {os.path.join(rargs.docs, 'results.md')}", flush=True)
    return 2 if problems else 0


def main():
    if len(sys.argv) > 1 and sys.argv[1] in ("sweep", "merge"):
        return (sweep_main if sys.argv[1] == "sweep" else merge_main)(sys.argv[2:])
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--armmon", default=os.path.join(ROOT, "build", "armmon"))
    p.add_argument("--trials", type=int, default=100)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", default=os.path.join(ROOT, "out", "campaigns"))
    p.add_argument("--shapes", default=",".join(LIBRARY))
    p.add_argument("--clearances", default="default,0.05")
    p.add_argument("--contact", choices=["hull", "exact"], default="hull",
                   help="the contact backend the campaigns run on (docs/contact.md) [hull]")
    p.add_argument("--report-only", action="store_true")
    p.add_argument("--docs", default=os.path.join(ROOT, "docs"), help="where results.md and figures/ go")
    p.add_argument("--check", metavar="PAGE", help="with --report-only: compare the page the campaigns in --out make "
                   "with PAGE (e.g. docs/results.md) instead of writing it; exit 1 and a diff when they differ")
    args = p.parse_args()
    if args.check and not args.report_only:
        p.error("--check needs --report-only (it never runs campaigns)")
    args.out = os.path.abspath(args.out)
    if not args.check:
        os.makedirs(args.out, exist_ok=True)
    if not args.report_only:
        for clearance in args.clearances.split(","):
            for shape in args.shapes.split(","):
                run_campaign(args, shape, clearance)
    return report(args) or 0


if __name__ == "__main__":
    sys.exit(main())

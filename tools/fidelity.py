#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Whitney's peg-in-hole sweeps against both contact backends, and docs/fidelity.md's tables and figures from them.

    tools/fidelity.py [--armmon build/armmon] [--data docs/data/fidelity] [--docs docs] [--report-only]
                      [--check docs/fidelity.md] [--rerun-quick]

Runs `armmon fidelity --sweep S --contact C --out DATA/S-C.jsonl` for every sweep (chamfer, two-point, wedge) and
backend (hull, exact; the two at once, nice -n 10), then rewrites the generated part of docs/fidelity.md (between
its `<!-- generated: tools/fidelity.py -->` markers) and draws docs/figures/fidelity-*.png with gnuplot from every
file found in DATA. --report-only skips the runs. --check PAGE compares the part the data makes with PAGE's and
draws nothing (exit 1 and a diff when they differ). --rerun-quick runs the quick subset (`--quick`) of every sweep
afresh and checks its records against the committed ones (the simulation is deterministic: outcomes must match,
numbers within 1e-6 relative); whether they agree with the theory is the Catch2 test's (tests/sim/test_fidelity.cc).
"""
import argparse
import difflib
import json
import math
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SWEEPS = ["chamfer", "two-point", "wedge", "jam"]
BACKENDS = ["hull", "exact"]
BEGIN = "<!-- generated: tools/fidelity.py -->"
END = "<!-- end generated -->"


def read(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def load(data):
    """{(sweep, backend): records} for every file present."""
    out = {}
    for sweep in SWEEPS:
        for backend in BACKENDS:
            path = os.path.join(data, f"{sweep}-{backend}.jsonl")
            if os.path.exists(path):
                out[(sweep, backend)] = read(path)
    return out


def step_files(data):
    """The chamfer sweep with the exact backend at other physics steps (chamfer-exact-stepMS.jsonl), by step."""
    out = []
    for name in sorted(os.listdir(data)):
        if name.startswith("chamfer-exact-step") and name.endswith(".jsonl"):
            out.append(read(os.path.join(data, name)))
    return sorted(out, key=lambda rows: rows[0]["step_ms"])


def run(args):
    for sweep in SWEEPS:
        procs = []
        for backend in BACKENDS:
            cmd = ["nice", "-n", "10", args.armmon, "fidelity", "--sweep", sweep, "--contact", backend,
                   "--out", os.path.join(args.data, f"{sweep}-{backend}.jsonl")]
            print("$", " ".join(cmd), flush=True)
            procs.append(subprocess.Popen(cmd))
        if any(p.wait() != 0 for p in procs):
            raise SystemExit(f"fidelity: a {sweep} sweep failed")


def series_of(records):
    order = []
    for r in records:
        if r["series"] not in order:
            order.append(r["series"])
    return order


def f(x, digits=3):
    return f"{x:.{digits}f}"


def chamfer_section(runs):
    out = ["### Chamfer crossing", "",
           "An upright peg pushed down with lateral error ε; theory: it crosses iff ε < ε* = Δ + w + w_p. Per series "
           "(Δ the radial clearance in mm, w the hole's chamfer, μ), the largest ε that crossed and the smallest "
           "that did not, as ε / ε*, and how many points agree with the theory.", "",
           "| series | ε* (mm) | backend | crossed up to ε/ε* | blocked from ε/ε* | agree |", "|---|---|---|---|---|---|"]
    for backend in BACKENDS:
        for series in series_of(runs.get(("chamfer", backend), [])):
            rows = [r for r in runs[("chamfer", backend)] if r["series"] == series]
            crossed = [r["ratio"] for r in rows if r["observed"]]
            blocked = [r["ratio"] for r in rows if not r["observed"]]
            agree = sum(r["agrees"] for r in rows)
            out.append(f"| {series} | {f(rows[0]['bound'], 2)} | {backend} | "
                       f"{f(max(crossed), 2) if crossed else '—'} | {f(min(blocked), 2) if blocked else '—'} | "
                       f"{agree}/{len(rows)} |")
    return out + [""]


def step_section(runs, data):
    """The exact backend's crossing boundary against the physics step (the committed sweep is at 0.25 ms)."""
    by_step = step_files(data) + [runs.get(("chamfer", "exact"), [])]
    by_step = sorted((rows for rows in by_step if rows), key=lambda rows: rows[0]["step_ms"])
    if len(by_step) < 2:
        return []
    out = ["The exact backend's chamfer sweep at other physics steps (`armmon fidelity --sweep chamfer --contact exact "
           "--step MS`; `chamfer-exact-stepMS.jsonl`): crossed up to / blocked from, as ε / ε*.", "",
           "| series | " + " | ".join(f"{rows[0]['step_ms']:g} ms" for rows in by_step) + " |",
           "|---|" + "---|" * len(by_step)]
    for series in series_of(by_step[0]):
        cells = []
        for rows in by_step:
            mine = [r for r in rows if r["series"] == series]
            crossed = max((r["ratio"] for r in mine if r["observed"]), default=0)
            blocked = min((r["ratio"] for r in mine if not r["observed"]), default=float("inf"))
            cells.append(f"{crossed:.2f} / {blocked:.2f}")
        out.append(f"| {series} | " + " | ".join(cells) + " |")
    return out + [""]


def two_point_section(runs):
    out = ["### One-point / two-point transition", "",
           "A tilted peg on a compliance centre at its tip, its tip's chamfer foot held on one wall. Theory: two-point "
           "contact begins where the contacts are l = (D − d cos θ) / sin θ apart along the axis, the tip then "
           "(w_p + l) cos θ − (d/2) sin θ + w deep. θ is the tilt measured when two-point contact began (the start's "
           "tilt θ0 beside it); the theory is evaluated at θ.", "",
           "| series | θ0 (rad) | backend | θ (rad) | l theory (mm) | l measured (mm) | tip depth theory (mm) | "
           "tip depth measured (mm) | depth error (µm) |", "|---|---|---|---|---|---|---|---|---|"]
    for backend in BACKENDS:
        for r in runs.get(("two-point", backend), []):
            if not r["two_point"]:
                out.append(f"| {r['series']} | {f(r['tilt_rad'], 4)} | {backend} | no two-point contact | | | | | |")
                continue
            err = 1e3 * (r["two_point_depth_mm"] - r["theory_depth_at_tilt_mm"])
            out.append(f"| {r['series']} | {f(r['tilt_rad'], 4)} | {backend} | {f(r['two_point_tilt_rad'], 4)} | "
                       f"{f(r['theory_separation_at_tilt_mm'])} | {f(r['two_point_separation_mm'])} | "
                       f"{f(r['theory_depth_at_tilt_mm'])} | {f(r['two_point_depth_mm'])} | {err:.0f} |")
    out.append("")
    for b in BACKENDS:
        errs = [abs(r["two_point_depth_mm"] - r["theory_depth_at_tilt_mm"]) * 1e3
                for r in runs.get(("two-point", b), []) if r["two_point"]]
        if errs:
            out.append(f"Largest depth error, {b}: {max(errs):.0f} µm over {len(errs)} transitions.")
    return out + [""]


def wedge_section(runs):
    out = ["### Wedging", "",
           "The two-point set-up at higher friction, the start's tilt θ0 across the wedging bound θ_w (where "
           "l(θ) = μ d). Theory: with l <= μ d the peg may wedge (held by a squeeze along the line between the "
           "contacts, whatever the push); the sweep counts a point wedged when the support's push reached 30 N "
           "in two-point contact before the tip went 5 mm past where that contact began.", "",
           "| series | c | θ_w (rad) | backend | points | wedging possible (theory, at the measured l) | wedged (simulation) "
           "| peak push, wedging-possible points (N) |", "|---|---|---|---|---|---|---|---|"]
    for backend in BACKENDS:
        for series in series_of(runs.get(("wedge", backend), [])):
            rows = [r for r in runs[("wedge", backend)] if r["series"] == series]
            possible = [r for r in rows if r["two_point"] and r["two_point_separation_mm"] <= r["friction"] * r["d_mm"]]
            wedged = sum(r["observed"] for r in rows)
            peak = max((r["peak_force_N"] for r in possible), default=0)
            out.append(f"| {series} | {f(rows[0]['clearance_ratio'], 4)} | {f(rows[0]['bound'], 4)} | {backend} | "
                       f"{len(rows)} | {len(possible)} | {wedged} | {f(peak, 1) if possible else '—'} |")
    return out + [""]


def jam_section(runs):
    out = ["### Jamming", "",
           "The peg placed in two-point contact (θ = 0.05 rad, Δ = 0.25 mm, μ = 0.3: l = 10.63 mm > μ d = 7.5 mm), then a "
           "constant wrench for 50 ms: F_z = 5 N, F_x / F_z = x, M / (r F_z) = m at the axis point level with the tip's "
           "chamfer foot. Theory: it jams (a static balance exists) iff m lies below the jamming boundary at x. "
           "Simulation: slid in (0.5 mm deeper), jammed (still in two-point contact; `moved` is its creep in 50 ms) or "
           "left (turned out of two-point contact).", "",
           "| x | m | boundary m | backend | theory | simulation | moved (mm) |", "|---|---|---|---|---|---|---|"]
    for backend in BACKENDS:
        for r in runs.get(("jam", backend), []):
            sim = {"stuck": "jammed", "inserted": "slid in", "left": "left two-point"}.get(r["outcome"], r["outcome"])
            out.append(f"| {r['fx_over_fz']:g} | {r['m_over_rfz']:g} | {f(r['bound'], 2)} | {backend} | "
                       f"{'jams' if r['predicted'] else 'moves'} | {sim}{'' if r['agrees'] else ' (differs)'} | "
                       f"{f(r['moved_mm'])} |")
    for backend in BACKENDS:
        rows = runs.get(("jam", backend), [])
        if rows:
            out.append("")
            out.append(f"{backend}: {sum(r['agrees'] for r in rows)}/{len(rows)} agree; largest creep of a jammed peg "
                       f"{max((r['moved_mm'] for r in rows if r['outcome'] == 'stuck'), default=0):.3f} mm in 50 ms.")
    return out + [""]


def generated(runs, data):
    lines = [BEGIN, "", "Made by `tools/fidelity.py` from `docs/data/fidelity/*.jsonl` (`armmon fidelity`); do not edit "
             "by hand.", ""]
    lines += chamfer_section(runs) + step_section(runs, data) + two_point_section(runs) + wedge_section(runs) + jam_section(runs)
    return "\n".join(lines + [END])


def splice(page, part):
    if BEGIN not in page or END not in page:
        raise SystemExit("fidelity: the page has no generated part (markers missing)")
    head, rest = page.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return head + part + tail


def gnuplot(script):
    subprocess.run(["gnuplot"], input=script, text=True, check=True)


def chamfer_plot(runs, data, png):
    dat = os.path.join(data, "chamfer.dat")
    labels = []
    with open(dat, "w") as out:
        for backend in BACKENDS:
            for series in series_of(runs.get(("chamfer", backend), [])):
                y = len(labels)
                labels.append(f"{series} {backend}")
                for r in runs[("chamfer", backend)]:
                    if r["series"] == series:
                        out.write(f"{r['ratio']:.4f} {y} {1 if r['observed'] else 0}\n")
    ytics = ", ".join(f'"{l}" {i}' for i, l in enumerate(labels))
    gnuplot(f"""set terminal pngcairo size 1000,{160 + 34 * len(labels)} font 'DejaVu Sans,10'
set output '{png}'
set title 'Chamfer crossing against the lateral error (filled: crossed, open: blocked); theory: crosses iff e < e*'
set xlabel 'lateral error e / e*   (e* = clearance + hole chamfer + peg chamfer)'
set ytics ({ytics})
set yrange [-0.7:{len(labels) - 0.3}]
set xrange [-0.05:3.2]
set key outside top center horizontal
set grid x
set lmargin 24
set arrow from 1, graph 0 to 1, graph 1 nohead dt 2 lw 2 lc rgb '#d62728'
plot '{dat}' using 1:($3 == 1 ? $2 : 1/0) with points pt 7 ps 1.4 lc rgb '#1f77b4' title 'crossed', \\
     '' using 1:($3 == 0 ? $2 : 1/0) with points pt 6 ps 1.4 lc rgb '#1f77b4' title 'blocked', \\
     1/0 with lines dt 2 lw 2 lc rgb '#d62728' title 'theory: e = e*'
""")


def two_point_plot(runs, data, png):
    dat = os.path.join(data, "two-point.dat")
    with open(dat, "w") as out:
        for i, backend in enumerate(BACKENDS):
            out.write(f"# {backend}\n")
            for r in runs.get(("two-point", backend), []):
                if r["two_point"]:
                    out.write(f"{r['two_point_tilt_rad']:.6f} {r['two_point_separation_mm']:.6f} {r['D_mm'] - r['d_mm']:.4f}\n")
            out.write("\n\n")
    gnuplot(f"""set terminal pngcairo size 900,560 font 'DejaVu Sans,10'
set output '{png}'
set title 'Two-point contact: separation of the contacts along the axis against the tilt when it began'
set xlabel 'tilt at two-point contact (rad)'
set ylabel 'l (mm)'
set grid
set key top right
set xrange [0:0.16]
set yrange [0:25]
set samples 400
l(t, D, d) = (D - d * cos(t)) / sin(t)
plot l(x, 25.5, 25) with lines lw 2 lc rgb '#d62728' title 'theory, clearance 0.25 mm: (D - d cos t) / sin t', \\
     l(x, 25.2, 25) with lines lw 2 dt 2 lc rgb '#d62728' title 'theory, clearance 0.10 mm', \\
     '{dat}' index 0 using 1:2 with points pt 6 ps 1.6 lc rgb '#1f77b4' title 'hull', \\
     '' index 1 using 1:2 with points pt 2 ps 1.3 lc rgb '#2ca02c' title 'exact'
""")


def wedge_plot(runs, data, png):
    dat = os.path.join(data, "wedge.dat")
    with open(dat, "w") as out:
        for backend in BACKENDS:
            out.write(f"# {backend}\n")
            for r in runs.get(("wedge", backend), []):
                if r["two_point"]:
                    x = r["two_point_separation_mm"] / (r["friction"] * r["d_mm"])
                    out.write(f"{x:.6f} {r['peak_force_N']:.6f} {1 if r['observed'] else 0}\n")
            out.write("\n\n")
    gnuplot(f"""set terminal pngcairo size 900,560 font 'DejaVu Sans,10'
set output '{png}'
set title 'Wedging: peak push against l / (mu d) at two-point contact (theory: may wedge left of 1)'
set xlabel 'l / (mu d), l measured when two-point contact began'
set ylabel 'peak push of the support (N); 30 N ends a run as stuck'
set grid
set key top right
set xrange [0:*]
set yrange [0:32]
set arrow from 1, graph 0 to 1, graph 1 nohead dt 2 lw 2 lc rgb '#d62728'
set label 'wedging possible (theory)' at 0.1, 28
plot '{dat}' index 0 using 1:2 with points pt 6 ps 1.6 lc rgb '#1f77b4' title 'hull', \\
     '' index 1 using 1:2 with points pt 2 ps 1.3 lc rgb '#2ca02c' title 'exact', \\
     30 with lines dt 3 lc rgb '#888888' title 'stuck (30 N)'
""")


def jam_plot(runs, data, png):
    dat = os.path.join(data, "jam.dat")
    rows = runs.get(("jam", "exact"), []) or runs.get(("jam", "hull"), [])
    if not rows:
        return
    mu, lr = rows[0]["friction"], rows[0]["separation_mm"] / (rows[0]["d_mm"] / 2)
    x1, m1, x3, m3 = 1 / mu, 1, -1 / mu, -1 - lr / mu
    with open(dat, "w") as out:
        out.write("# the jamming boundary\n")
        for x, m in [(-6, m3 + lr * (-6 - x3)), (x3, m3), (x1, m1), (6, m1)]:
            out.write(f"{x:.4f} {m:.4f}\n")
        out.write("\n\n")
        for backend in BACKENDS:
            out.write(f"# {backend}: x m outcome (0 slid in, 1 jammed, 2 left)\n")
            for r in runs.get(("jam", backend), []):
                code = {"inserted": 0, "stuck": 1}.get(r["outcome"], 2)
                dx = -0.08 if backend == "hull" else 0.08
                out.write(f"{r['fx_over_fz'] + dx:.4f} {r['m_over_rfz']:.4f} {code}\n")
            out.write("\n\n")
    gnuplot(f"""set terminal pngcairo size 900,600 font 'DejaVu Sans,10'
set output '{png}'
set title 'Jamming in two-point contact (theta = 0.05, l = {rows[0]["separation_mm"]:.2f} mm, mu = {mu:g}): theory jams below the line'
set xlabel 'F_x / F_z'
set ylabel 'M / (r F_z)'
set grid
set key outside right
set xrange [-2:5]
set yrange [-4:2.5]
plot '{dat}' index 0 using 1:2 with lines lw 2 lc rgb '#d62728' title 'jamming boundary', \\
     '' index 1 using 1:($3 == 1 ? $2 : 1/0) with points pt 7 ps 1.4 lc rgb '#1f77b4' title 'hull: jammed', \\
     '' index 1 using 1:($3 == 0 ? $2 : 1/0) with points pt 6 ps 1.4 lc rgb '#1f77b4' title 'hull: slid in', \\
     '' index 1 using 1:($3 == 2 ? $2 : 1/0) with points pt 3 ps 1.4 lc rgb '#1f77b4' title 'hull: left two-point', \\
     '' index 2 using 1:($3 == 1 ? $2 : 1/0) with points pt 5 ps 1.2 lc rgb '#2ca02c' title 'exact: jammed', \\
     '' index 2 using 1:($3 == 0 ? $2 : 1/0) with points pt 4 ps 1.2 lc rgb '#2ca02c' title 'exact: slid in', \\
     '' index 2 using 1:($3 == 2 ? $2 : 1/0) with points pt 2 ps 1.2 lc rgb '#2ca02c' title 'exact: left two-point'
""")


def rerun_quick(args):
    """Runs each sweep's quick subset afresh; its records must be the committed ones (deterministic)."""
    committed = load(args.data)
    problems = 0
    numeric = lambda v: isinstance(v, (int, float)) and not isinstance(v, bool)
    for sweep in SWEEPS:
        proc = subprocess.run([args.armmon, "fidelity", "--sweep", sweep, "--quick"], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
        if proc.returncode != 0:
            print(proc.stderr)
            raise SystemExit(f"FAIL: armmon fidelity --sweep {sweep} --quick exited {proc.returncode}")
        for fresh in (json.loads(l) for l in proc.stdout.splitlines() if l.strip()):
            key = (fresh["sweep"], fresh["contact"])
            inputs = ("series", "lateral_mm", "tilt_rad", "fx_over_fz", "m_over_rfz")  # what sets a point up
            same = [r for r in committed.get(key, []) if all(r.get(k) == fresh.get(k) for k in inputs)]
            if len(same) != 1:
                print(f"FAIL: {key} {fresh['series']}: no committed record for the quick point")
                problems += 1
                continue
            for name, value in fresh.items():
                old = same[0].get(name)
                ok = (math.isclose(value, old, rel_tol=1e-6, abs_tol=1e-9) if numeric(value) and numeric(old)
                      else value == old)
                if not ok:
                    print(f"FAIL: {key} {fresh['series']} {name}: committed {old}, now {value}")
                    problems += 1
    if problems == 0:
        print("ok: the quick points reproduce the committed fidelity records")
    return 1 if problems else 0


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--armmon", default=os.path.join(ROOT, "build", "armmon"))
    p.add_argument("--data", default=os.path.join(ROOT, "docs", "data", "fidelity"))
    p.add_argument("--docs", default=os.path.join(ROOT, "docs"))
    p.add_argument("--report-only", action="store_true")
    p.add_argument("--check", metavar="PAGE")
    p.add_argument("--rerun-quick", action="store_true")
    args = p.parse_args()
    if args.rerun_quick:
        return rerun_quick(args)
    if args.check and not args.report_only:
        p.error("--check needs --report-only (it never runs sweeps)")
    if not args.report_only:
        os.makedirs(args.data, exist_ok=True)
        run(args)
    runs = load(args.data)
    part = generated(runs, args.data)
    page_path = args.check or os.path.join(args.docs, "fidelity.md")
    with open(page_path) as fh:
        page = fh.read()
    text = splice(page, part)
    if args.check:
        if text == page:
            print(f"ok: {os.path.relpath(page_path, ROOT)} regenerates from its data")
            return 0
        sys.stdout.writelines(difflib.unified_diff(page.splitlines(True), text.splitlines(True),
                                                   "committed " + os.path.relpath(page_path, ROOT), "regenerated"))
        print(f"\nFAIL: {os.path.relpath(page_path, ROOT)} does not regenerate from its data (diff above)")
        return 1
    with open(page_path, "w") as fh:
        fh.write(text)
    figures = os.path.join(args.docs, "figures")
    chamfer_plot(runs, args.data, os.path.join(figures, "fidelity-chamfer.png"))
    two_point_plot(runs, args.data, os.path.join(figures, "fidelity-two-point.png"))
    wedge_plot(runs, args.data, os.path.join(figures, "fidelity-wedge.png"))
    jam_plot(runs, args.data, os.path.join(figures, "fidelity-jam.png"))
    print(f"report: {page_path}; figures: {figures}/fidelity-*.png", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

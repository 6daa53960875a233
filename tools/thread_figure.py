#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The screw thread's turning, drawn from a trial's trace (docs/thread.md): the tip's true depth, the sensed axial
force and the sensed torque about the tool's axis against time, from the wind's landing to the seat, with the
stages' marks (`# stage` lines).

    tools/thread_figure.py [--armmon build/armmon] [--seed 1] [--timing ideal] [--campaign-world]
                           [--trace FILE] [--out docs/figures/thread-turning-TIMING.png]

Runs scheme/examples/thread-insert.scm with --trace (--contact exact --thread default) unless --trace names a saved
trace. docs/thread.md's: --seed 1 --timing ideal and --seed 1 --timing paper (the default world).
"""
import argparse
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import strategy_figures  # noqa: E402  (its trace reader)


def read_trace(path):
    """The rows (time, true depth, sensed fz, sensed tz) and the `# stage t=T NAME` marks."""
    trace = strategy_figures.read_trace(path, ("time_s", "depth_mm", "fz_N", "tz_Nmm"), "thread_figure")
    return trace["rows"], trace["marks"]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--armmon", default=os.path.join(ROOT, "build", "armmon"))
    p.add_argument("--seed", default="1")
    p.add_argument("--timing", default="ideal")
    p.add_argument("--campaign-world", action="store_true",
                   help="--vision-model gaussian --perturb nominal --start home --block drawn")
    p.add_argument("--trace", help="a saved trace of the trial instead of running it")
    p.add_argument("--out")
    args = p.parse_args()
    out = args.out or os.path.join(ROOT, "docs", "figures", f"thread-turning-{args.timing}.png")
    with tempfile.TemporaryDirectory() as tmp:
        trace = args.trace
        if not trace:
            trace = os.path.join(tmp, "trace.csv")
            cmd = [args.armmon, "run", "--contact", "exact", "--thread", "default", "--seed", args.seed,
                   "--timing", args.timing, "--trace", trace]
            if args.campaign_world:
                cmd += ["--vision-model", "gaussian", "--perturb", "nominal", "--start", "home", "--block", "drawn"]
            cmd.append(os.path.join(ROOT, "scheme", "examples", "thread-insert.scm"))
            proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                  env=dict(os.environ, GUILE_AUTO_COMPILE="0"))
            sys.stdout.write(proc.stdout)
            if not os.path.exists(trace):
                raise SystemExit("thread_figure: the trial wrote no trace: " + proc.stderr.strip())
        rows, marks = read_trace(trace)
        starts = [t for t, name in marks if name == "find-start"]
        if not starts:
            raise SystemExit("thread_figure: the trial has no find-start stage")
        t0 = starts[0] - 1.0
        data = os.path.join(tmp, "rows.dat")
        with open(data, "w") as f:
            for i, (t, depth, fz, tz) in enumerate(rows):
                if t >= t0 and i % 5 == 0:  # every 5 ms is finer than the pictures' pixels
                    f.write(f"{t:.4f} {depth:.4f} {-fz:.3f} {tz:.2f}\n")
        arrows = "".join(f'set arrow from {t},graph 0 to {t},graph 1 nohead dt 2 lc rgb "gray40"\n'
                         f'set label "{name}" at {t},graph 0.95 offset 0.3,0 font ",8"\n'
                         for t, name in marks if t >= t0 and name != "-")
        script = f"""
set terminal pngcairo size 900,760 font ",10"
set output "{out}"
set multiplot layout 3,1 title "thread, seed {args.seed}, {args.timing} timing: from the landing to the seat (truth depth, sensed wrench)"
set xrange [{t0}:*]
set grid
{arrows}
set ylabel "tip depth (mm, truth)"
plot "{data}" using 1:2 with lines lw 1.5 lc rgb "navy" notitle
set ylabel "axial force pushing back (N)"
plot "{data}" using 1:3 with lines lc rgb "dark-red" notitle
set ylabel "torque about z (N·mm)"
set xlabel "simulated time (s)"
plot "{data}" using 1:4 with lines lc rgb "dark-green" notitle
unset multiplot
"""
        subprocess.run(["gnuplot"], input=script, text=True, check=True)
    print(out)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Drawings of the oriented insertion's stages for docs/strategy.md, made from the simulation's ground truth.

    tools/strategy_figures.py [--armmon build/armmon] [--peg triangle] [--seed 2] [--timing paper]
                              [--contact hull|exact] [--prefix strategy-stage] [--out docs/figures] [--data FILE]

Runs scheme/examples/strategy-stages.scm (which prints the peg's true pose in the hole frame after each stage)
and draws, for each stage, a top view (the hole's outline, the vision system's estimate of it, the peg's tip
and the target point) and a side view cut through the hole's centre along the target point's direction (the
block with its chamfer, the peg's silhouette), with gnuplot, as docs/figures/PREFIX-NAME.png (a non-convex peg
needs --contact exact: docs/nonconvex.md's drawings are --peg l-shape --seed 3 --contact exact --prefix
strategy-nonconvex-stage).
--data reads a saved output of the script instead of running it.
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse(text):
    """The script's lines -> dict of its header values and a list of stages (name, reason, ok, t, p, R)."""
    out = {"stages": [], "titles": {}}
    for line in text.splitlines():
        f = line.split()
        if not f:
            continue
        if f[0] == "outline":
            xs = list(map(float, f[1:]))
            out["outline"] = list(zip(xs[0::2], xs[1::2]))
        elif f[0] == "target":
            out["target"] = (float(f[1]), float(f[2]))
            out["direction"] = (float(f[4]), float(f[5]))
            out["clearance"], out["depth"], out["length"], out["chamfer"] = float(f[7]), float(f[9]), float(f[11]), float(f[13])
        elif f[0] == "estimate":
            out["estimate"] = tuple(map(float, f[1:4]))
        elif f[0] == "title":  # the stage's name and its docstring's head, from scheme/armmon/strategy.scm
            out["titles"][f[1]] = " ".join(f[2:])
        elif f[0] == "stage":
            nums = list(map(float, f[4:]))
            out["stages"].append({"name": f[1], "reason": f[2], "ok": f[3] == "1", "t": nums[0],
                                  "p": nums[1:4], "R": [nums[4:7], nums[7:10], nums[10:13]]})
    for key in ("outline", "target", "estimate"):
        if key not in out:
            raise SystemExit(f"strategy_figures: the script printed no '{key}' line:\n{text}")
    return out


def after(data, name):
    """A drawing's title: "after orientation, part 1" for the stage whose docstring starts "Orientation, part 1:"."""
    title = data["titles"].get(name, name)
    return "after " + title[:1].lower() + title[1:]


def apply(stage, x, y, z):
    R, p = stage["R"], stage["p"]
    return tuple(R[i][0] * x + R[i][1] * y + R[i][2] * z + p[i] for i in range(3))


def hull(points):
    """Andrew's monotone chain; the closed convex hull of 2-D points."""
    pts = sorted(set(points))
    if len(pts) < 3:
        return pts

    def half(seq):
        h = []
        for q in seq:
            while len(h) >= 2 and (h[-1][0] - h[-2][0]) * (q[1] - h[-2][1]) - (h[-1][1] - h[-2][1]) * (q[0] - h[-2][0]) <= 0:
                h.pop()
            h.append(q)
        return h
    lower, upper = half(pts), half(reversed(pts))
    return lower[:-1] + upper[:-1]


def line_through_outline(outline, d):
    """The interval of t for which t*d lies inside the outline (the hole's section along d), convex or not: the
    crossings of the line with the edges, paired in order; of a non-convex outline's pieces, the one holding the
    centre (t = 0), else the first."""
    ts = []
    n = len(outline)
    for i in range(n):
        (ax, ay), (bx, by) = outline[i], outline[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        den = d[0] * ey - d[1] * ex
        if abs(den) < 1e-12:
            continue
        # t d = a + u e: solve for t and u (u in [0, 1) so a vertex counts once)
        t = (ax * ey - ay * ex) / den
        u = (ax * d[1] - ay * d[0]) / den
        if 0 <= u < 1:
            ts.append(t)
    ts.sort()
    pieces = [(ts[k], ts[k + 1]) for k in range(0, len(ts) - 1, 2)]
    if not pieces:
        return 0.0, 0.0
    return next((p for p in pieces if p[0] <= 0 <= p[1]), pieces[0])


def grown(outline, c):
    """The hole's outline: the peg's section with every edge moved out by the clearance c (mitered, as Section)."""
    n, out = len(outline), []
    for i in range(n):
        (px, py), (x, y), (nx, ny) = outline[i - 1], outline[i], outline[(i + 1) % n]
        normals = []
        for (ax, ay), (bx, by) in (((px, py), (x, y)), ((x, y), (nx, ny))):
            ex, ey = bx - ax, by - ay
            length = math.hypot(ex, ey)
            normals.append((ey / length, -ex / length))  # outward for a counter-clockwise outline
        mx, my = normals[0][0] + normals[1][0], normals[0][1] + normals[1][1]
        scale = c * 2 / (mx * mx + my * my)  # the vertex moves so both edges move out by c
        out.append((x + mx * scale, y + my * scale))
    return out


def closed(points):
    return "\n".join(f"{x:.4f} {y:.4f}" for x, y in list(points) + [points[0]]) + "\n"


def draw(data, stage, previous, png, tmp):
    outline, d, L = data["outline"], data["direction"], data["length"]
    ex, ey, eyaw = data["estimate"]
    c, s = math.cos(math.radians(eyaw)), math.sin(math.radians(eyaw))
    estimate = [(ex + c * x - s * y, ey + s * x + c * y) for x, y in outline]
    tip = [apply(stage, x, y, 0)[:2] for x, y in outline]
    top = [apply(stage, x, y, -L)[:2] for x, y in outline]
    target = apply(stage, data["target"][0], data["target"][1], 0)
    files = {}

    def put(name, text):
        path = os.path.join(tmp, f"{stage['name']}-{name}.dat")
        with open(path, "w") as f:
            f.write(text)
        files[name] = path

    put("hole", closed(grown(outline, data["clearance"])))
    put("estimate", closed(estimate))
    put("tip", closed(tip))
    put("top", closed(top))
    put("target", f"{target[0]:.4f} {target[1]:.4f}\n")
    # Side view: s along d through the hole's centre, z down into the hole.
    along = lambda q: q[0] * d[0] + q[1] * d[1]
    lo, hi = line_through_outline(grown(outline, data["clearance"]), d)
    W, D, ch = max(60.0, 1.3 * max(abs(lo), abs(hi)) + 30), data["depth"], data["chamfer"]
    block_left = [(-W, 0), (lo - ch, 0), (lo, ch), (lo, D), (lo, D + 8), (-W, D + 8)]
    block_right = [(hi + ch, 0), (W, 0), (W, D + 8), (hi, D + 8), (hi, D), (hi, ch)]
    bottom = [(lo, D), (hi, D), (hi, D + 8), (lo, D + 8)]
    pts3 = [apply(stage, x, y, z) for x, y in outline for z in (0, -L)]
    silhouette = hull([(along(q), q[2]) for q in pts3])
    put("block-left", closed(block_left))
    put("block-right", closed(block_right))
    put("bottom", closed(bottom))
    put("peg-side", closed(silhouette))
    put("target-side", f"{along(target):.4f} {target[2]:.4f}\n")
    if previous:
        prev3 = [apply(previous, x, y, z) for x, y in outline for z in (0, -L)]
        put("prev-side", closed(hull([(along(q), q[2]) for q in prev3])))
        put("prev-tip", closed([apply(previous, x, y, 0)[:2] for x, y in outline]))
    r = max(max(abs(v) for p in outline for v in p), max(abs(v) for p in tip for v in p)) + 8
    tilt = math.degrees(math.acos(max(-1.0, min(1.0, stage["R"][2][2]))))
    yaw = math.degrees(math.atan2(stage["R"][1][0] - stage["R"][0][1], stage["R"][0][0] + stage["R"][1][1]))
    title = (f"{data['peg']}: {after(data, stage['name'])} ({stage['reason']} stop, t = {stage['t']:.1f} s): "
             f"tip {stage['p'][2]:.1f} mm deep, tilt {tilt:.1f} deg, yaw {yaw:.2f} deg")
    prev_top = (f"'{files['prev-tip']}' with lines lc rgb '#999999' dt 3 title 'tip, before', " if previous else "")
    prev_side = (f"'{files['prev-side']}' with lines lc rgb '#999999' dt 3 title 'peg, before', " if previous else "")
    script = f"""
set terminal pngcairo size 1200,520 font ',10'
set output '{png}'
set multiplot layout 1,2 title "{title}"
set size ratio -1
set xrange [{-r:.1f}:{r:.1f}]; set yrange [{-r:.1f}:{r:.1f}]
set xlabel 'x in the hole frame (mm)'; set ylabel 'y (mm)'
set title 'top view'
set key bottom right font ',9'
plot '{files['hole']}' with lines lw 2 lc rgb 'black' title 'hole', \\
     '{files['estimate']}' with lines lc rgb '#cc0000' dt 2 title 'vision estimate', \\
     {prev_top}'{files['top']}' with lines lc rgb '#6699cc' dt 2 title 'peg, top end', \\
     '{files['tip']}' with filledcurves lc rgb '#3366cc' fs transparent solid 0.35 title 'peg tip', \\
     '{files['target']}' with points pt 7 ps 1.5 lc rgb '#cc0000' title 'target point'
set size ratio -1
set xrange [{-W:.1f}:{W:.1f}]; set yrange [{D + 8:.1f}:{-data['length'] - 5:.1f}]
set xlabel 'along the target point''s direction (mm)'; set ylabel 'depth below the top face (mm)'
set title 'side view, cut through the hole''s centre'
plot '{files['block-left']}' with filledcurves lc rgb '#bbbbbb' notitle, \\
     '{files['block-right']}' with filledcurves lc rgb '#bbbbbb' notitle, \\
     '{files['bottom']}' with filledcurves lc rgb '#bbbbbb' title 'block', \\
     {prev_side}'{files['peg-side']}' with filledcurves lc rgb '#3366cc' fs transparent solid 0.35 title 'peg', \\
     '{files['target-side']}' with points pt 7 ps 1.5 lc rgb '#cc0000' title 'target point'
unset multiplot
"""
    subprocess.run(["gnuplot"], input=script, text=True, check=True)
    return f"{stage['name']} {stage['reason']}: tip {stage['p'][2]:.1f} mm deep, tilt {tilt:.2f} deg, yaw {yaw:.2f} deg"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--armmon", default=os.path.join(ROOT, "build", "armmon"))
    p.add_argument("--peg", default="triangle")
    p.add_argument("--seed", default="2")
    p.add_argument("--timing", default="paper")
    p.add_argument("--out", default=os.path.join(ROOT, "docs", "figures"))
    p.add_argument("--contact", help="the block's collision model (default: the cell's)")
    p.add_argument("--prefix", default="strategy-stage")
    p.add_argument("--data")
    args = p.parse_args()
    if args.data:
        with open(args.data) as f:
            text = f.read()
    else:
        cmd = [args.armmon, "run", "--peg", args.peg, "--seed", args.seed, "--timing", args.timing]
        cmd += ["--contact", args.contact] if args.contact else []
        cmd += [os.path.join(ROOT, "scheme", "examples", "strategy-stages.scm"), args.peg]
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # Exit 1: a stage failed (the script says which on stderr); the stages up to it are still drawn.
        if proc.returncode not in (0, 1) or "stage " not in proc.stdout:
            raise SystemExit(f"strategy_figures: {' '.join(cmd)} failed:\n{proc.stderr}")
        text = proc.stdout
    data = parse(text)
    data["peg"] = args.peg
    os.makedirs(args.out, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        previous = None
        for stage in data["stages"]:
            png = os.path.join(args.out, f"{args.prefix}-{stage['name']}.png")
            print(draw(data, stage, previous, png, tmp), "->", png)
            previous = stage
    return 0


if __name__ == "__main__":
    sys.exit(main())

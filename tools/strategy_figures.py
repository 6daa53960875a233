#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Drawings of the strategies' stages for docs/strategy.md, made from the simulation's ground truth.

    tools/strategy_figures.py [--armmon build/armmon] [--strategy oriented|search|bayonet] [--peg triangle]
                              [--seed 2] [--timing paper] [--contact hull|exact] [--vision-error MM,DEG]
                              [--bayonet SPEC] [--campaign-world] [--prefix strategy-stage] [--out docs/figures]
                              [--data FILE [--trace TRACE]]

Runs scheme/examples/strategy-stages.scm (which prints the peg's true pose in the hole frame after each stage)
and draws, for each stage, a top view (the hole's outline, the vision system's estimate of it, the peg's tip
and the target point) and a side view cut through the hole's centre along the target point's direction (the
block with its chamfer, the peg's silhouette), with gnuplot, as docs/figures/PREFIX-NAME.png (a non-convex peg
needs --contact exact: docs/nonconvex.md's drawings are --peg l-shape --seed 3 --contact exact --prefix
strategy-nonconvex-stage).
--data reads a saved output of the script instead of running it (and, for the search, --trace its trace).

--strategy search runs scheme/examples/search-stages.scm (oriented-insert with the plan's search first, at
--vision-error, default four times the paper's: 25.4,5; the world's error and the strategy's assumed one the same)
with a trace, and draws the search as the target point's true path over the top face (from the trace's tool
positions) with the vision estimate, the true hole and where the hole was found, beside the target point's depth
and the sensed force along z over the search; the other stages as above. docs/strategy.md's: --strategy search
--peg round --seed 7 --timing ideal --prefix strategy-search-stage.
--strategy bayonet runs scheme/examples/bayonet-stages.scm (--contact exact --bayonet SPEC, default `default`) and
draws, after each of the pins' stages, a top view (the bore with its slots' entries, their turns hidden under the
top face dashed, the vision estimate's entries, the peg's tip and pins) and the bore's wall unrolled at the pins'
mid radius (the L-slots, the pins against them), with the sensor's sample that ended the stage in the title.
docs/strategy.md's: --strategy bayonet --seed 2 --timing paper --campaign-world --prefix strategy-bayonet-stage (the
campaigns' world, where seed 2's pins land on the top face, so every pin stage runs).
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
                                  "p": nums[1:4], "R": [nums[4:7], nums[7:10], nums[10:13]],
                                  "wrench": nums[13:19] if len(nums) >= 19 else None})
        elif f[0] == "hole":  # the true hole frame in W, rows of [R | t]
            nums = list(map(float, f[1:]))
            out["hole"] = [nums[0:4], nums[4:8], nums[8:12]]
        elif f[0] == "found":
            out["found"] = (float(f[1]), float(f[2]))
        elif f[0] == "bayonet":
            nums = list(map(float, f[2:]))
            out["bayonet"] = dict(zip(("pin_d", "pin_length", "height", "slot", "foot", "turn"), nums), pins=int(f[1]))
        elif f[0] == "peg":
            out["radius"], out["length"] = float(f[1]), float(f[2])
            out["clearance"], out["depth"], out["chamfer"] = float(f[4]), float(f[6]), float(f[8])
        elif f[0] == "result":
            out["result"] = (f[1], f[2])
    for key in (("bayonet", "estimate") if "bayonet" in out else ("outline", "target", "estimate")):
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


BAYONET_STAGES = ("seat-pins", "find-entry", "push-to-foot", "turn-to-stop", "confirm-lock")


def read_trace(path, columns=("time_s", "tool_x_mm", "tool_y_mm", "tool_z_mm", "fz_N"), who="strategy_figures"):
    """A trace's rows (the values of COLUMNS, default time, tool x y z in W, sensed fz) and its `# stage t=T NAME`
    marks. tools/thread_figure.py reads its own columns with it."""
    rows, marks, at = [], [], None
    with open(path) as f:
        for line in f:
            if line.startswith("# stage t="):
                t, name = line[len("# stage t="):].split(None, 1)
                marks.append((float(t), name.strip()))
            elif line.startswith("#"):
                continue
            elif at is None:
                header = line.strip().split(",")
                at = [header.index(k) for k in columns]
            else:
                v = line.split(",")
                rows.append(tuple(float(v[i]) for i in at))
    if at is None:
        raise SystemExit(f"{who}: {path} is not a trace")
    return {"rows": rows, "marks": marks}


def yaw_of(stage):
    R = stage["R"]
    return math.degrees(math.atan2(R[1][0] - R[0][1], R[0][0] + R[1][1]))


def draw_search(data, stage, previous, path, png, tmp):
    """The search: the target point's true path over the top face (the trace's tool positions, in the true hole
    frame, moved by the target point's offset at the search's end: the tool's orientation is held while it
    searches), the hole, the vision estimate and where the hole was found; beside it the target point's depth and
    the sensed force on z over the search."""
    outline, L = data["outline"], data["length"]
    start = next((t for t, name in path["marks"] if name == "search"), previous["t"] if previous else 0)
    H = data["hole"]
    R = [row[:3] for row in H]
    t0 = [row[3] for row in H]
    tx, ty = data["target"]
    off = [stage["R"][i][0] * tx + stage["R"][i][1] * ty for i in range(3)]
    pts = []
    for t, x, y, z, fz in path["rows"]:
        if start <= t <= stage["t"]:
            d = (x - t0[0], y - t0[1], z - t0[2])
            q = [R[0][i] * d[0] + R[1][i] * d[1] + R[2][i] * d[2] + off[i] for i in range(3)]
            pts.append((t - start, q[0], q[1], q[2], fz))
    if not pts:
        raise SystemExit("strategy_figures: the trace has no rows in the search")
    ex, ey, eyaw = data["estimate"]
    c, s = math.cos(math.radians(eyaw)), math.sin(math.radians(eyaw))
    estimate = [(ex + c * x - s * y, ey + s * x + c * y) for x, y in outline]
    hole = grown(outline, data["clearance"])
    tip = [apply(stage, x, y, 0)[:2] for x, y in outline]
    files = {}

    def put(name, text):
        files[name] = os.path.join(tmp, f"search-{name}.dat")
        with open(files[name], "w") as f:
            f.write(text)

    step = max(1, len(pts) // 4000)
    put("hole", closed(hole))
    put("estimate", closed(estimate))
    put("tip", closed(tip))
    put("path", "".join(f"{p[1]:.4f} {p[2]:.4f}\n" for p in pts[::step]))
    # Where the target point dipped deeper than half the hole's chamfer: over the chamfer's slope (the search's
    # signals; the descent from each then decides).
    put("dips", "".join(f"{p[1]:.4f} {p[2]:.4f}\n" for p in pts if p[3] > data["chamfer"] / 2) or "nan nan\n")
    put("begin", f"{pts[0][1]:.4f} {pts[0][2]:.4f}\n")
    put("found", f"{pts[-1][1]:.4f} {pts[-1][2]:.4f}\n")
    put("trace", "".join(f"{p[0]:.4f} {p[3]:.4f} {p[4]:.4f}\n" for p in pts[::step]))
    xs = [p[0] for p in hole + estimate + tip] + [p[1] for p in pts]
    ys = [p[1] for p in hole + estimate + tip] + [p[2] for p in pts]
    cx, cy = (min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2
    r = max(max(xs) - min(xs), max(ys) - min(ys)) / 2 + 6
    way = sum(math.hypot(b[1] - a[1], b[2] - a[2]) for a, b in zip(pts, pts[1:]))
    reach = max(math.hypot(p[1] - pts[0][1], p[2] - pts[0][2]) for p in pts)
    title = (f"{data['peg']}: {after(data, stage['name'])} ({stage['reason']} stop, {pts[-1][0]:.1f} s of search, "
             f"t = {stage['t']:.1f} s): {way:.0f} mm of way, {reach:.1f} mm from where it began; "
             f"estimate {math.hypot(ex, ey):.1f} mm and {eyaw:.1f} deg off")
    script = f"""
set terminal pngcairo size 1200,520 font ',10'
set output '{png}'
set multiplot layout 1,2 title "{title}"
set size ratio -1
set xrange [{cx - r:.1f}:{cx + r:.1f}]; set yrange [{cy - r:.1f}:{cy + r:.1f}]
set xlabel 'x in the true hole frame (mm)'; set ylabel 'y (mm)'
set title 'top view: the target point''s path'
set key bottom right font ',9'
plot '{files['hole']}' with lines lw 2 lc rgb 'black' title 'hole (truth)', \\
     '{files['estimate']}' with lines lc rgb '#cc0000' dt 2 title 'vision estimate', \\
     '{files['path']}' with lines lc rgb '#3366cc' title 'target point''s path', \\
     '{files['tip']}' with filledcurves lc rgb '#3366cc' fs transparent solid 0.25 title 'peg tip, at the end', \\
     '{files['dips']}' with points pt 7 ps 0.4 lc rgb '#cc6600' title 'deeper than half the chamfer', \\
     '{files['begin']}' with points pt 9 ps 1.8 lc rgb '#228822' title 'search begins', \\
     '{files['found']}' with points pt 7 ps 1.5 lc rgb '#cc0000' title 'found: where the descent after the drop left it'
set size noratio
set autoscale xy
set xlabel 'time since the search began (s)'; set ylabel 'target point''s depth below the top face (mm)'
set y2label 'sensed force on z (N)'; set y2tics; set ytics nomirror
set yrange [*:*] reverse
set title 'over the search'
set key top left font ',9'
plot '{files['trace']}' using 1:2 with lines lc rgb '#3366cc' title 'target point''s depth (truth)', \\
     '{files['trace']}' using 1:3 axes x1y2 with lines lc rgb '#cc6600' title 'f_z (sensor)'
unset multiplot
"""
    subprocess.run(["gnuplot"], input=script, text=True, check=True)
    return (f"search {stage['reason']}: {way:.0f} mm of way, reach {reach:.1f} mm, found at "
            f"({pts[-1][1]:.1f}, {pts[-1][2]:.1f}), the target point {pts[-1][3]:.1f} mm deep")


def draw_bayonet(data, stage, previous, png, tmp):
    """A bayonet stage: the top view (bore, slots' entries, their turns dashed, the estimate's entries, the tip and
    pins) and the bore's wall unrolled at the pins' mid radius (the L-slots, the pins against them)."""
    b, r, c = data["bayonet"], data["radius"], data["clearance"]
    n, w, foot, turn, pd, pl, h = b["pins"], b["slot"], b["foot"], b["turn"], b["pin_d"], b["pin_length"], b["height"]
    bore = r + c
    reach = r + pl
    outer = reach + 2 * c + (pd / 2) ** 2 / (2 * reach)  # the slots' outer radius (docs/contact.md, Bayonets)
    inner = math.sqrt(bore ** 2 - (w / 2) ** 2)
    rot = lambda a, x, y: (x * math.cos(math.radians(a)) - y * math.sin(math.radians(a)),
                           x * math.sin(math.radians(a)) + y * math.cos(math.radians(a)))
    ex, ey, eyaw = data["estimate"]
    files = {}

    def put(name, text):
        files[name] = os.path.join(tmp, f"{stage['name']}-{name}.dat")
        with open(files[name], "w") as f:
            f.write(text)

    def polyline(points):
        return "".join(f"{x:.4f} {y:.4f}\n" for x, y in points) + "\n"

    circle = lambda rad: [(rad * math.cos(2 * math.pi * i / 180), rad * math.sin(2 * math.pi * i / 180)) for i in range(181)]
    entries, turns, est = "", "", ""
    for k in range(n):
        a = 360.0 * k / n
        entry = [rot(a, inner, -w / 2), rot(a, outer, -w / 2), rot(a, outer, w / 2), rot(a, inner, w / 2)]
        entries += polyline(entry)
        est += polyline([(ex + u * math.cos(math.radians(eyaw)) - v * math.sin(math.radians(eyaw)),
                          ey + u * math.sin(math.radians(eyaw)) + v * math.cos(math.radians(eyaw))) for u, v in entry])
        arc = [rot(a + turn * i / 30, outer, 0) for i in range(31)]
        turns += polyline([rot(a, outer, w / 2)] + arc + [rot(a + turn, outer, w / 2), rot(a + turn, inner, w / 2)])
    put("bore", polyline(circle(bore)))
    put("entries", entries)
    put("turns", turns)
    put("estimate", est + polyline([(ex + x, ey + y) for x, y in circle(bore)]))
    put("tip", closed([apply(stage, x, y, 0)[:2] for x, y in circle(r)[:-1]]))

    def pins_top(st):
        text = ""
        for j in range(n):
            a = 360.0 * j / n
            corners = [rot(a, r, -pd / 2), rot(a, r + pl, -pd / 2), rot(a, r + pl, pd / 2), rot(a, r, pd / 2)]
            text += closed([apply(st, x, y, -h)[:2] for x, y in corners]) + "\n"
        return text
    put("pins", pins_top(stage))
    # The wall unrolled at the pins' mid radius: s = rdev x angle, so a slot's and a pin's widths are true there.
    rdev, lo, hi = r + pl / 2, -20.0, 340.0
    arc = lambda deg: rdev * math.radians(deg)
    put("block", closed([(arc(lo), 0), (arc(hi), 0), (arc(hi), foot + 5), (arc(lo), foot + 5)]))
    slots = ""
    for k in range(n):
        s0, se = arc(360.0 * k / n), arc(360.0 * k / n + turn)
        slots += closed([(s0 - w / 2, -0.01), (s0 + w / 2, -0.01), (s0 + w / 2, foot - w), (se + w / 2, foot - w),
                         (se + w / 2, foot), (s0 - w / 2, foot)]) + "\n"
    put("slots", slots)

    def pins_side(st):
        text = ""
        for j in range(n):
            x, y, z = apply(st, *rot(360.0 * j / n, rdev, 0), -h)
            a = math.degrees(math.atan2(y, x))
            while a < lo:
                a += 360
            while a >= hi:
                a -= 360
            text += f"{arc(a):.4f} {z:.4f} {pd / 2:.4f}\n"
        return text
    put("pins-side", pins_side(stage))
    if previous:
        put("prev-pins", pins_top(previous))
        put("prev-pins-side", pins_side(previous))
    wr = stage["wrench"] or [0] * 6
    z, yaw = stage["p"][2], yaw_of(stage)
    title = (f"{data['peg']} peg with bayonet: after {stage['name']} ({stage['reason']}, t = {stage['t']:.1f} s): "
             f"tip {z:.1f} mm deep, yaw {yaw:.1f} deg; its last command ended on "
             f"f = ({wr[0]:.1f}, {wr[1]:.1f}, {wr[2]:.1f}) N, t_z = {wr[5]:.0f} N mm")
    R = outer + 8
    prev_top = (f"'{files['prev-pins']}' with lines lc rgb '#999999' dt 3 title 'pins, before', " if previous else "")
    prev_side = (f"'{files['prev-pins-side']}' with circles lc rgb '#999999' dt 3 title 'pins, before', "
                 if previous else "")
    script = f"""
set terminal pngcairo size 1500,560 font ',10'
set output '{png}'
set multiplot title "{title}"
set origin 0,0; set size 0.34,0.92
set size ratio -1
set xrange [{-R:.1f}:{R:.1f}]; set yrange [{-R:.1f}:{R:.1f}]
set xlabel 'x in the true hole frame (mm)'; set ylabel 'y (mm)'
set title 'top view (slot k at 120 k deg; turns under the face dashed)'
set key bottom right font ',8'
plot '{files['bore']}' with lines lw 2 lc rgb 'black' title 'bore and entries', \\
     '{files['entries']}' with lines lw 2 lc rgb 'black' notitle, \\
     '{files['turns']}' with lines lc rgb '#555555' dt 2 title 'turns', \\
     '{files['estimate']}' with lines lc rgb '#cc0000' dt 2 title 'vision estimate', \\
     '{files['tip']}' with filledcurves lc rgb '#3366cc' fs transparent solid 0.25 title 'peg tip', \\
     {prev_top}'{files['pins']}' with filledcurves lc rgb '#1a3d80' fs solid 0.8 title 'pins'
set origin 0.34,0.08; set size 0.66,0.8
set size ratio -1
set xrange [{arc(lo):.1f}:{arc(hi):.1f}]; set yrange [{foot + 5:.1f}:{-8:.1f}]
set xlabel 'round the bore, at the pins'' mid radius ({rdev:.1f} mm) from slot 0 (mm)'
set ylabel 'depth below the top face (mm)'
set title 'the bore''s wall unrolled: the L-slots (white) and the pins'
set key outside bottom center horizontal font ',8'
plot '{files['block']}' with filledcurves lc rgb '#bbbbbb' title 'block', \\
     '{files['slots']}' with filledcurves lc rgb 'white' title 'slots', \\
     '{files['slots']}' with lines lc rgb 'black' notitle, \\
     {prev_side}'{files['pins-side']}' with circles fs solid 0.8 lc rgb '#1a3d80' title 'pins'
unset multiplot
"""
    subprocess.run(["gnuplot"], input=script, text=True, check=True)
    return (f"{stage['name']} {stage['reason']}: tip {z:.1f} mm deep, yaw {yaw:.1f} deg, fz {wr[2]:.1f} N, "
            f"tz {wr[5]:.0f} N mm")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--armmon", default=os.path.join(ROOT, "build", "armmon"))
    p.add_argument("--strategy", choices=("oriented", "search", "bayonet"), default="oriented")
    p.add_argument("--peg", help="the peg (default: triangle; the search's round; the bayonet's is round)")
    p.add_argument("--vision-error", default="25.4,5", help="the search's world and assumed error, MM,DEG")
    p.add_argument("--bayonet", default="default", help="the bayonet's spec (armmon run --bayonet)")
    p.add_argument("--trace", help="with --data: the search run's trace")
    p.add_argument("--campaign-world", action="store_true",
                   help="the campaigns' world (docs/results.md): --vision-model gaussian --perturb nominal "
                        "--start home --block drawn")
    p.add_argument("--seed", default="2")
    p.add_argument("--timing", default="paper")
    p.add_argument("--out", default=os.path.join(ROOT, "docs", "figures"))
    p.add_argument("--contact", help="the block's collision model (default: the cell's)")
    p.add_argument("--prefix", default="strategy-stage")
    p.add_argument("--data")
    args = p.parse_args()
    if args.peg is None:
        args.peg = {"oriented": "triangle", "search": "round", "bayonet": "round"}[args.strategy]
    examples = os.path.join(ROOT, "scheme", "examples")
    with tempfile.TemporaryDirectory() as tmp:
        trace = args.trace
        if args.data:
            with open(args.data) as f:
                text = f.read()
        else:
            cmd = [args.armmon, "run", "--peg", args.peg, "--seed", args.seed, "--timing", args.timing]
            cmd += ["--contact", args.contact] if args.contact else []
            if args.campaign_world:
                cmd += ["--vision-model", "gaussian", "--perturb", "nominal", "--start", "home", "--block", "drawn"]
            if args.strategy == "oriented":
                cmd += [os.path.join(examples, "strategy-stages.scm"), args.peg]
            elif args.strategy == "search":
                trace = os.path.join(tmp, "search.csv")
                mm, deg = args.vision_error.split(",")
                cmd += ["--vision-error", args.vision_error, "--trace", trace,
                        os.path.join(examples, "search-stages.scm"), mm, deg]
            else:
                cmd += [] if args.contact else ["--contact", "exact"]
                cmd += ["--bayonet", args.bayonet, os.path.join(examples, "bayonet-stages.scm")]
            proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                  env=dict(os.environ, GUILE_AUTO_COMPILE="0"))
            # Exit 1: a stage failed (the script says which on stderr); the stages up to it are still drawn.
            if proc.returncode not in (0, 1) or "stage " not in proc.stdout:
                raise SystemExit(f"strategy_figures: {' '.join(cmd)} failed:\n{proc.stderr}")
            text = proc.stdout
        data = parse(text)
        data["peg"] = args.peg
        os.makedirs(args.out, exist_ok=True)
        previous = None
        if args.strategy == "search" and not trace:
            raise SystemExit("strategy_figures: --strategy search --data FILE needs --trace TRACE too")
        path = read_trace(trace) if args.strategy == "search" else None
        for stage in data["stages"]:
            if args.strategy == "bayonet" and stage["name"] not in BAYONET_STAGES:
                previous = stage
                continue
            png = os.path.join(args.out, f"{args.prefix}-{stage['name']}.png")
            if args.strategy == "bayonet":
                line = draw_bayonet(data, stage, previous, png, tmp)
            elif stage["name"] == "search":
                line = draw_search(data, stage, previous, path, png, tmp)
            else:
                line = draw(data, stage, previous, png, tmp)
            print(line, "->", png)
            previous = stage
        if "result" in data:
            print("result: truth", data["result"][0], "strategy", data["result"][1])
    return 0


if __name__ == "__main__":
    sys.exit(main())

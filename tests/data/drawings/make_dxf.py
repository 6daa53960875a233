#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Writes the DXF drawings tests/sim/test_drawing_dxf.cc reads, with a packaged CAD library (Debian's
python3-ezdxf), so the project's own reader (sim/drawing/dxf_reader.cc) is tested against files it did not write.
The files are committed; run this with Debian's Python to remake them (/usr/bin/python3 tests/data/drawings/make_dxf.py). Sizes in the drawing's
units; the comments give each file's shape."""
import math
import os
import sys

import ezdxf

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLES = os.path.join(HERE, "..", "..", "..", "scheme", "examples", "parts")


def new(units):
    doc = ezdxf.new("R2010", units=units)  # ezdxf's default units are metres (6): every file states its own
    return doc, doc.modelspace()


def save(doc, name, folder=HERE):
    doc.saveas(os.path.join(folder, name))


def hexagon(d):
    return [(d / 2 * math.cos(k * math.pi / 3), d / 2 * math.sin(k * math.pi / 3)) for k in range(6)]


def main():
    # A regular hexagon, circumscribed diameter 50 mm, as a closed LWPOLYLINE.
    doc, msp = new(4)
    msp.add_lwpolyline(hexagon(50), close=True)
    save(doc, "hexagon-lwpolyline.dxf")

    # The same hexagon, 2 in across, as an old-style (2-D) POLYLINE with VERTEX entities, clockwise, in inches.
    doc, msp = new(1)
    msp.add_polyline2d(list(reversed(hexagon(2))), close=True)
    save(doc, "hexagon-polyline-inch.dxf")

    # A rounded rectangle 50 x 30 mm, corner radius 5, as a closed LWPOLYLINE whose bulges are the corners
    # (bulge tan(90 deg / 4) on the segment that turns a corner).
    doc, msp = new(4)
    b = math.tan(math.pi / 8)
    w, h, r = 25, 15, 5
    pts = [(-w + r, -h, 0, 0, 0), (w - r, -h, 0, 0, b), (w, -h + r, 0, 0, 0), (w, h - r, 0, 0, b),
           (w - r, h, 0, 0, 0), (-w + r, h, 0, 0, b), (-w, h - r, 0, 0, 0), (-w, -h + r, 0, 0, b)]
    msp.add_lwpolyline(pts, format="xyseb", close=True)
    save(doc, "rounded-rectangle-bulges.dxf")

    # A D 40 mm wide and 50 tall (sim::DShape{40 mm, 50 mm}): three LINEs and an ARC, in no particular order
    # or direction, chained by their ends.
    doc, msp = new(4)
    msp.add_line((20, 0), (20, 30))
    msp.add_arc((0, 30), 20, 0, 180)
    msp.add_line((20, 0), (-20, 0))
    msp.add_line((-20, 30), (-20, 0))
    save(doc, "d-lines-arc.dxf")

    # A quarter disc of radius 20 mm drawn with its extrusion along -z (the arc's OCS x is the world's -x): an
    # ARC about (10, 0) from 0 to 90 degrees in its OCS, which is about (-10, 0) from (-30, 0) to (-10, 20) in the
    # world, closed by two LINEs in world coordinates (they meet the arc only if the mirror is applied).
    doc, msp = new(4)
    msp.add_arc((10, 0), 20, 0, 90, dxfattribs={"extrusion": (0, 0, -1)})
    msp.add_line((-10, 20), (-10, 0))
    msp.add_line((-10, 0), (-30, 0))
    save(doc, "quarter-disc-mirrored.dxf")

    # A circle of diameter 25 mm.
    doc, msp = new(4)
    msp.add_circle((3, 4), 12.5)
    save(doc, "circle.dxf")

    # A 40 mm square in metres (ezdxf's default units).
    doc, msp = new(6)
    msp.add_lwpolyline([(0, 0), (0.04, 0), (0.04, 0.04), (0, 0.04)], close=True)
    save(doc, "square-metres.dxf")

    # Bad input: an open polyline only; a bow tie (self-intersecting); an L (non-convex); two closed outlines.
    doc, msp = new(4)
    msp.add_lwpolyline([(0, 0), (40, 0), (40, 40), (0, 40)], close=False)
    save(doc, "open-polyline.dxf")
    doc, msp = new(4)
    msp.add_lwpolyline([(0, 0), (40, 40), (40, 0), (0, 40)], close=True)
    save(doc, "bow-tie.dxf")
    doc, msp = new(4)
    msp.add_lwpolyline([(0, 0), (40, 0), (40, 15), (15, 15), (15, 50), (0, 50)], close=True)
    save(doc, "l-shape.dxf")
    doc, msp = new(4)
    msp.add_lwpolyline(hexagon(50), close=True)
    msp.add_circle((100, 0), 10)
    save(doc, "two-outlines.dxf")
    # The worked example's part (scheme/examples/drawn-peg.scm): the library's D (a half disc of diameter 40 mm on
    # a 40 x 30 mm rectangle) as one closed LWPOLYLINE whose top edge is a bulge of 1 (a half circle).
    doc, msp = new(4)
    msp.add_lwpolyline([(-20, 0, 0, 0, 0), (20, 0, 0, 0, 0), (20, 30, 0, 0, 1), (-20, 30, 0, 0, 0)], format="xyseb",
                       close=True)
    save(doc, "d-part.dxf", EXAMPLES)
    print("wrote the drawings in", HERE, "with ezdxf", ezdxf.__version__)
    return 0


if __name__ == "__main__":
    sys.exit(main())

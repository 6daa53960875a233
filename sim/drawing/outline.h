// SPDX-License-Identifier: Apache-2.0
// A closed outline read from a drawing, flattened to chords, made into the polygon a Section is built from:
// repeated and straight-through points dropped, turned counter-clockwise, checked simple and within the vertex
// cap. Convexity is Section::make's to judge (sim/shape.h).
#pragma once

#include <string>
#include <vector>

#include "sim/drawing/flatten.h"
#include "sim/shape.h"

namespace armmon::sim::drawing {

/// One closed outline in metres, section frame (x, y; +z toward the viewer), its points in order without the
/// closing repeat, and where the drawing has it ("path 1 (id \"hex\"), subpath 1, line 4").
struct Outline {
  std::vector<Point> points;
  std::string place;
};

/// The outline as a Polygon spec: points within 1e-9 of its size of the one before dropped, points on the line
/// through their neighbours (to 1e-9 of its size: a straight edge drawn in pieces) dropped, clockwise turned
/// counter-clockwise. Throws ShapeError "<where>: <problem>" (where = "file: place") for fewer than 3 points,
/// zero area, more than kMaxPolygonVertices points (saying how many the tolerance gave), or edges that cross or
/// touch (naming the two edges and the point, m).
sim::Polygon outline_polygon(const Outline& outline, const std::string& where, double tolerance);

}  // namespace armmon::sim::drawing

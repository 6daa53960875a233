// SPDX-License-Identifier: Apache-2.0
// Curves to chords at a stated tolerance: circular and elliptical arcs, quadratic and cubic Beziers. Every
// function appends the curve's interior points to `out` (not its start, which the caller has, nor its end, which
// the caller appends exactly); each chord lies within `tolerance` of the curve. Any consistent length unit.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace armmon::sim::drawing {

using Point = Eigen::Vector2d;

/// A cap on the chords of one curve, far above the section's vertex cap (sim/shape.h): a tolerance too fine for a
/// drawing stops here and the outline's count reports it, instead of filling memory.
inline constexpr int kMaxChordsPerCurve = 100000;
/// A cap on the points of one drawing's outlines before they are cleaned: a file of many curves at a fine
/// tolerance is refused at this count rather than filling memory (the section takes 512).
inline constexpr std::size_t kMaxFlattenedPoints = 1000000;

/// Chords for an arc of `radius` turning through |sweep| rad, each chord's sagitta at most tolerance: the
/// smallest n with radius * (1 - cos(sweep / 2n)) <= tolerance, at least 1 (capped at kMaxChordsPerCurve).
int arc_chords(double radius, double sweep, double tolerance);

/// An ellipse's arc: centre, semi-axes rx (along the rotated x) and ry, the x axis turned by `rotation` rad,
/// from parameter `start` through `sweep` rad (positive counter-clockwise). Equal parameter steps, their number
/// from arc_chords on the larger semi-axis (an ellipse is a circle under a map that shrinks no distance more
/// than that: the bound holds). rx = ry is a circular arc.
void flatten_ellipse_arc(const Point& centre, double rx, double ry, double rotation, double start, double sweep,
                         double tolerance, std::vector<Point>* out);

/// A quadratic Bezier p0 (start), p1 (control), p2 (end), and a cubic p0..p3, in equal parameter steps whose
/// number is Wang's bound: n = ceil(sqrt(d (d - 1) M / (8 tolerance))) for degree d, M the largest second
/// difference |p(i) - 2 p(i+1) + p(i+2)| of the control points, keeps the chords within tolerance of the curve.
void flatten_quadratic(const Point& p0, const Point& p1, const Point& p2, double tolerance, std::vector<Point>* out);
void flatten_cubic(const Point& p0, const Point& p1, const Point& p2, const Point& p3, double tolerance,
                   std::vector<Point>* out);

}  // namespace armmon::sim::drawing

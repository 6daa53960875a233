// SPDX-License-Identifier: Apache-2.0
// The closed outlines of an SVG file's <path> elements, in metres. svgpp (Boost licence, Debian's libsvgpp-dev)
// parses the path data and transform lists; its bundled rapidxml_ns the XML. Units: the root <svg>'s width and
// height with a unit (mm, cm, in, pt, pc, px, Q) and a viewBox fix the user unit; with no width (or a unitless
// one) a user unit is taken as 1 mm; a width with a unit but no viewBox makes the user unit a CSS px (1/96 in),
// as SVG says. SVG's y axis points down the page: y is negated, so the section is the drawing as seen on the page
// with +z toward the viewer. docs/drawing.md says the rest.
#pragma once

#include <string>
#include <vector>

#include "sim/drawing/outline.h"

namespace armmon::sim::drawing {

/// What an SVG file holds: its closed subpaths, flattened (every chord within tolerance m of its curve after the
/// transforms and the unit), the open ones counted, and the unit as read.
struct SvgOutlines {
  std::vector<Outline> closed;
  int open_subpaths = 0;
  std::string units;  ///< "1 user unit = 1 mm (no width given: assumed)", ...
};

/// Reads the SVG text `text` (named `file` in messages). A subpath is closed by Z or by ending where it began.
/// Elements under <defs>, <clipPath>, <mask>, <marker>, <pattern> and <symbol> are skipped; <use> and the basic
/// shapes (<rect>, <polygon>, ...) are not read (convert them to paths). Throws ShapeError "file: place: problem"
/// for XML or path-data errors, unknown or non-uniform units, a degenerate transform.
SvgOutlines read_svg(const std::string& text, const std::string& file, double tolerance);

}  // namespace armmon::sim::drawing

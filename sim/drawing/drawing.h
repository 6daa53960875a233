// SPDX-License-Identifier: Apache-2.0
// A peg's section from a drawing file: an SVG path (svg_path.h) or a DXF polyline (dxf_reader.h), chosen by the
// file's extension, flattened at a chord tolerance (flatten.h) into the one closed outline a section is
// (outline.h), validated by Section::make. SI units; docs/drawing.md.
#pragma once

#include <string>

#include "sim/cell.h"
#include "sim/shape.h"

namespace armmon::sim::drawing {

/// Chords of the drawing's curves lie within this of the curve (m): a hundredth of the paper's 0.25 mm clearance.
inline constexpr double kDefaultChordTolerance = 0.01e-3;

/// A drawn section: its polygon (m, counter-clockwise, at most kMaxPolygonVertices vertices, accepted by
/// Section::make) and where it came from.
struct Drawing {
  sim::Polygon polygon;
  std::string file;   ///< as given
  std::string place;  ///< the outline's element or entity, with its line
  std::string units;  ///< what one drawing unit was taken to be, and why
  double tolerance = kDefaultChordTolerance;
};

/// Reads `path` (.svg or .dxf, any case). The drawing must hold exactly one closed outline (open paths and
/// pieces are ignored). Every error is one ShapeError line starting "path: " and naming the place: a file that
/// cannot be read, an unknown extension, no closed outline, more than one, a self-intersecting outline, too many
/// vertices at this tolerance, unknown units, and whatever Section::make says (e.g. non-convex). tolerance > 0, m.
Drawing read_drawing(const std::string& path, double tolerance = kDefaultChordTolerance);
/// The same from text already read; `format` is "svg" or "dxf".
Drawing parse_drawing(const std::string& text, const std::string& file, const std::string& format,
                      double tolerance = kDefaultChordTolerance);

/// Throws ShapeError "file: the section is too small for the cell: ..." unless the cell (its peg's tip chamfer
/// and length, the clearance, the contact margin) can be built round the drawn section: the checks the cell makes
/// when it builds the peg and the hole (sim/collision_geometry.h), made when the file is read.
void check_fits_cell(const Drawing& drawing, const CellSettings& cell);

}  // namespace armmon::sim::drawing

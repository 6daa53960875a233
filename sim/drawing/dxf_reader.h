// SPDX-License-Identifier: Apache-2.0
// The closed outlines of an ASCII DXF file's ENTITIES section, in metres: LWPOLYLINE and POLYLINE (their bulges
// are arcs), LINE, ARC and CIRCLE. LINEs, ARCs and open polylines whose ends meet (within 1 um) are chained into
// outlines. The project's own reader: Debian's libdxflib is GPL-2, which armmon's Apache-2.0 does not take
// (docs/drawing.md, docs/licences.md). Units: the header's $INSUNITS; 0 (unitless) or none is taken as mm.
#pragma once

#include <string>
#include <vector>

#include "sim/drawing/outline.h"

namespace armmon::sim::drawing {

/// What a DXF file holds: its closed outlines (chords within tolerance m of their arcs), the pieces left open
/// (unchained lines, arcs, open polylines), and the unit as read.
struct DxfOutlines {
  std::vector<Outline> closed;
  int open_pieces = 0;
  std::string units;  ///< "$INSUNITS 4: mm", ...
};

/// Reads DXF text (named `file` in messages). Entities in other sections (BLOCKS) and other kinds (INSERT, SPLINE,
/// TEXT, ...) are not read. Places name the entity and its line: "LWPOLYLINE (handle 2F) at line 120". Throws
/// ShapeError "file: place: problem" for a binary DXF, a malformed group, unknown $INSUNITS, an entity off the XY
/// plane (an extrusion other than +-z), a polygon mesh or polyface. Z coordinates are dropped (the outline is the
/// drawing projected on its XY plane).
DxfOutlines read_dxf(const std::string& text, const std::string& file, double tolerance);

}  // namespace armmon::sim::drawing

// SPDX-License-Identifier: Apache-2.0
#include "sim/drawing/drawing.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "sim/collision_geometry.h"
#include "sim/drawing/dxf_reader.h"
#include "sim/drawing/svg_path.h"

namespace armmon::sim::drawing {
namespace {

constexpr std::streamoff kMaxFileBytes = 16 << 20;  // a drawing of one outline is far smaller

std::string lower_extension(const std::string& path) {
  const std::size_t dot = path.rfind('.');
  const std::size_t slash = path.rfind('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

Drawing parse_drawing(const std::string& text, const std::string& file, const std::string& format, double tolerance) {
  if (!(tolerance > 0) || !(tolerance < 1e300))
    throw ShapeError(file + ": the chord tolerance must be positive (got " + number(tolerance) + " m)");
  std::vector<Outline> closed;
  int open = 0;
  std::string units;
  std::string kind;
  if (format == "svg") {
    SvgOutlines svg = read_svg(text, file, tolerance);
    closed = std::move(svg.closed);
    open = svg.open_subpaths;
    units = svg.units;
    kind = "closed path";
  } else if (format == "dxf") {
    DxfOutlines dxf = read_dxf(text, file, tolerance);
    closed = std::move(dxf.closed);
    open = dxf.open_pieces;
    units = dxf.units;
    kind = "closed polyline (or lines and arcs that close)";
  } else {
    throw ShapeError(file + ": not a drawing this reads (expected a .svg or .dxf file)");
  }
  if (closed.empty())
    throw ShapeError(file + ": no " + kind + " in the drawing" +
                     (open > 0 ? " (" + std::to_string(open) + " open one" + (open > 1 ? "s" : "") + ")" : "") +
                     "; a peg's section is one closed outline");
  if (closed.size() > 1)
    throw ShapeError(file + ": " + std::to_string(closed.size()) + " closed outlines (" + closed[0].place + "; " +
                     closed[1].place + (closed.size() > 2 ? "; ..." : "") + "); a peg's section is one closed outline");
  Drawing d;
  d.file = file;
  d.place = closed[0].place;
  d.units = units;
  d.tolerance = tolerance;
  const std::string where = file + ": " + d.place;
  d.polygon = outline_polygon(closed[0], where, tolerance);
  try {
    (void)Section::make(d.polygon);
  } catch (const ShapeError& e) {
    throw ShapeError(where + ": " + e.what());
  }
  return d;
}

Drawing read_drawing(const std::string& path, double tolerance) {
  const std::string ext = lower_extension(path);
  if (ext != "svg" && ext != "dxf") throw ShapeError(path + ": not a drawing this reads (expected a .svg or .dxf file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ShapeError(path + ": cannot open it (" + std::strerror(errno) + ")");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size > kMaxFileBytes) throw ShapeError(path + ": too large for a drawing of one outline (over 16 MiB)");
  in.seekg(0);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw ShapeError(path + ": cannot read it");
  return parse_drawing(text.str(), path, ext, tolerance);
}

void check_fits_cell(const Drawing& drawing, const CellSettings& cell) {
  try {
    const Section section = Section::make(drawing.polygon);
    validate(PegGeometry{section, cell.peg_length, cell.peg_tip_chamfer});
    if (cell.clearance >= section.inscribed_radius())
      throw ShapeError("the clearance (" + number(cell.clearance) + " m) must be below the section's inscribed radius (" +
                       number(section.inscribed_radius()) + " m)");
    if (cell.contact_margin > section.inscribed_radius() / 10)
      throw ShapeError("the contact margin (" + number(cell.contact_margin) +
                       " m) must be at most a tenth of the section's inscribed radius (" +
                       number(section.inscribed_radius()) + " m)");
  } catch (const ShapeError& e) {
    throw ShapeError(drawing.file + ": the section is too small for the cell: " + e.what());
  }
}

}  // namespace armmon::sim::drawing

// SPDX-License-Identifier: Apache-2.0
// A peg's section from a DXF drawing (sim/drawing/dxf_reader.h through drawing.h), read from files a packaged CAD
// library wrote: tests/data/drawings/*.dxf, made by tests/data/drawings/make_dxf.py with Debian's python3-ezdxf
// and committed. Each entity kind, bulges, units, the OCS mirror, and the bad drawings' one-line messages.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "sim/drawing/drawing.h"
#include "sim/drawing/flatten.h"
#include "sim/shape.h"

using namespace armmon::sim;
using namespace armmon::sim::drawing;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string file(const std::string& name) { return std::string(ARMMON_TEST_DATA_DIR) + "/drawings/" + name; }
Section section(const std::string& name) { return Section::make(read_drawing(file(name)).polygon); }
std::string message(const std::string& path) {
  try {
    read_drawing(path);
  } catch (const ShapeError& e) {
    return e.what();
  }
  return "(no error)";
}
std::string text_message(const std::string& text) {
  try {
    parse_drawing(text, "part.dxf", "dxf");
  } catch (const ShapeError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("DXF polylines: LWPOLYLINE, POLYLINE with VERTEXes, bulges, units", "[quick][drawing]") {
  const Drawing hex = read_drawing(file("hexagon-lwpolyline.dxf"));
  CHECK(hex.polygon.vertices.size() == 6);
  CHECK_THAT(hex.place, StartsWith("LWPOLYLINE (handle "));
  CHECK_THAT(hex.units, Contains("mm ($INSUNITS 4)"));
  const Section hexagon = Section::make(RegularPolygon{6, 0.050});
  CHECK(Section::make(hex.polygon).area() == Approx(hexagon.area()).epsilon(1e-9));

  // Drawn clockwise, in inches: re-oriented, scaled.
  const Drawing inch = read_drawing(file("hexagon-polyline-inch.dxf"));
  CHECK_THAT(inch.place, StartsWith("POLYLINE"));
  CHECK_THAT(inch.units, Contains("in ($INSUNITS 1)"));
  CHECK(Section::make(inch.polygon).circumradius() == Approx(0.0254).epsilon(1e-9));

  CHECK(section("square-metres.dxf").min_width() == Approx(0.040));

  // Bulges: each corner a quarter circle of radius 5 mm, flattened within 0.01 mm.
  const Drawing rounded = read_drawing(file("rounded-rectangle-bulges.dxf"));
  const double exact = 50e-3 * 30e-3 - (4 - kPi) * 25e-6;
  const Section r = Section::make(rounded.polygon);
  CHECK(r.area() < exact);  // chords inside, each cutting off under sagitta x chord
  CHECK(r.area() > exact - kDefaultChordTolerance * 2 * kPi * 5e-3);
  CHECK(r.min_width() == Approx(0.030).epsilon(1e-6));
  const int per_corner = arc_chords(5e-3, kPi / 2, kDefaultChordTolerance);
  CHECK(rounded.polygon.vertices.size() == static_cast<std::size_t>(4 * (per_corner + 1)));
  // A coarser tolerance: fewer chords.
  CHECK(read_drawing(file("rounded-rectangle-bulges.dxf"), 0.1e-3).polygon.vertices.size() < rounded.polygon.vertices.size());
}

TEST_CASE("DXF LINEs and ARCs chained into a D, a CIRCLE, an ARC mirrored by its extrusion", "[quick][drawing]") {
  const Drawing d = read_drawing(file("d-lines-arc.dxf"));
  CHECK_THAT(d.place, StartsWith("4 pieces chained from LINE"));
  const Section drawn = Section::make(d.polygon);
  const Section shape = Section::make(DShape{0.040, 0.050});
  CHECK(drawn.area() < shape.area());
  CHECK(drawn.area() > shape.area() - kDefaultChordTolerance * kPi * 20e-3);
  CHECK(drawn.min_width() == Approx(shape.min_width()).epsilon(1e-6));
  CHECK(drawn.circumradius() == Approx(shape.circumradius()).epsilon(1e-3));

  const Section circle = section("circle.dxf");
  CHECK(circle.area() < kPi * 0.0125 * 0.0125);
  CHECK(circle.area() > kPi * 0.0125 * 0.0125 - kDefaultChordTolerance * 2 * kPi * 0.0125);

  // The arc's OCS x is the world's -x (extrusion -z): mirrored, it meets the two LINEs (world coordinates) and
  // closes a quarter disc of radius 20 mm about (-10, 0) lying to the left of x = -10.
  const Drawing quarter = read_drawing(file("quarter-disc-mirrored.dxf"));
  CHECK_THAT(quarter.place, StartsWith("3 pieces chained from ARC"));
  const Section q = Section::make(quarter.polygon);
  CHECK(q.area() == Approx(kPi * 0.020 * 0.020 / 4).epsilon(2e-3));
  double rightmost = -1;
  for (const auto& v : quarter.polygon.vertices) rightmost = std::max(rightmost, v.x());
  CHECK(rightmost == Approx(-0.010));
}

TEST_CASE("bad DXF drawings: one line naming the file and the place", "[quick][drawing]") {
  CHECK_THAT(message(file("open-polyline.dxf")),
             Contains("open-polyline.dxf: no closed polyline (or lines and arcs that close) in the drawing (1 open one)"));
  CHECK_THAT(message(file("bow-tie.dxf")), Contains("bow-tie.dxf: LWPOLYLINE (handle") && Contains("the outline crosses itself"));
  CHECK_THAT(message(file("two-outlines.dxf")), Contains("two-outlines.dxf: 2 closed outlines (LWPOLYLINE"));
  // An L is simple but not convex: a section like any other (40 x 15 + 15 x 35 mm^2).
  CHECK(section("l-shape.dxf").area() == Approx(40e-3 * 15e-3 + 15e-3 * 35e-3).epsilon(1e-9));
  CHECK_FALSE(section("l-shape.dxf").convex());
  CHECK_THAT(message(file("no-such-part.dxf")), Contains("no-such-part.dxf: cannot open it"));

  const std::string header_units = "0\nSECTION\n2\nHEADER\n9\n$INSUNITS\n70\n99\n0\nENDSEC\n0\nEOF\n";
  CHECK(text_message(header_units) == "part.dxf: HEADER: unknown units: $INSUNITS 99 (known: 0 to 21)");
  CHECK(text_message("AutoCAD Binary DXF\r\n\x1a") == "part.dxf: a binary DXF (save it as ASCII DXF)");
  CHECK_THAT(text_message("0\nSECTION\n2\nENTITIES\n0\nLINE\n10\nabc\n"), StartsWith("part.dxf: line 7: start x (group 10): 'abc' is not a finite number"));
  CHECK_THAT(text_message("hello\nworld\n"), StartsWith("part.dxf: line 1: 'hello' is not a group code"));
  const std::string tilted = "0\nSECTION\n2\nENTITIES\n0\nCIRCLE\n10\n0\n20\n0\n40\n10\n210\n1\n230\n0\n0\nENDSEC\n0\nEOF\n";
  CHECK_THAT(text_message(tilted), StartsWith("part.dxf: CIRCLE at line 5: not drawn in the XY plane"));
  // No $INSUNITS: mm.
  const std::string square = "0\nSECTION\n2\nENTITIES\n0\nLWPOLYLINE\n90\n4\n70\n1\n10\n0\n20\n0\n10\n40\n20\n0\n10\n40\n20\n40\n10\n0\n20\n40\n0\nENDSEC\n0\nEOF\n";
  const Drawing plain = parse_drawing(square, "part.dxf", "dxf");
  CHECK_THAT(plain.units, Contains("assumed"));
  CHECK(Section::make(plain.polygon).min_width() == Approx(0.040));
}

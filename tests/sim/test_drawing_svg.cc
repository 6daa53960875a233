// SPDX-License-Identifier: Apache-2.0
// A peg's section from an SVG path (sim/drawing/svg_path.h through drawing.h): each command, the units, the
// transforms, the orientation, and every bad drawing's one-line message naming the file and the place.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "sim/drawing/drawing.h"
#include "sim/shape.h"

using namespace armmon::sim;
using namespace armmon::sim::drawing;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string svg(const std::string& body, const std::string& root = R"~(viewBox="-50 -50 100 100")~") {
  return "<?xml version=\"1.0\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" " + root + ">\n" + body + "\n</svg>\n";
}
Drawing read(const std::string& text, double tolerance = kDefaultChordTolerance) {
  return parse_drawing(text, "part.svg", "svg", tolerance);
}
Section section(const std::string& text) { return Section::make(read(text).polygon); }
std::string message(const std::string& text, double tolerance = kDefaultChordTolerance) {
  try {
    read(text, tolerance);
  } catch (const ShapeError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("an SVG hexagon is the library's hexagon, y up, counter-clockwise", "[quick][drawing]") {
  // Drawn clockwise on the page (y down): the section turns it counter-clockwise in its own frame (y up).
  std::string d = "M 25 0";
  for (int k = 1; k < 6; ++k) d += " L " + std::to_string(25 * std::cos(k * kPi / 3)) + " " + std::to_string(25 * std::sin(k * kPi / 3));
  const Drawing drawing = read(svg("<path id=\"hex\" d=\"" + d + " Z\"/>"));
  CHECK(drawing.polygon.vertices.size() == 6);
  CHECK_THAT(drawing.place, Contains("path 1 (id \"hex\"), subpath 1, line 3"));
  CHECK_THAT(drawing.units, Contains("1 mm"));
  const Section s = Section::make(drawing.polygon);
  const Section hexagon = Section::make(RegularPolygon{6, 0.050});
  CHECK(s.area() == Approx(hexagon.area()).epsilon(1e-5));
  CHECK(s.min_width() == Approx(hexagon.min_width()).epsilon(1e-5));
  CHECK(s.symmetry_angle() == Approx(kPi / 3).epsilon(1e-6));
  // The page's +y is the section's -y: a point drawn low on the page (y = +20) is at y = -20.
  const Drawing tri = read(svg(R"~(<path d="M 0 0 L 30 0 L 0 20 Z"/>)~"));
  double lowest = 0;
  for (const auto& v : tri.polygon.vertices) lowest = std::min(lowest, v.y());
  CHECK(lowest == Approx(-0.020));
}

TEST_CASE("SVG curves: relative commands, arcs, quadratic and cubic Beziers", "[quick][drawing]") {
  // A rounded rectangle 50 x 30 mm, corner radius 5, with relative lines and arcs.
  const Section rounded = section(svg(R"~(<path d="m -20 -15 h 40 a 5 5 0 0 1 5 5 v 20 a 5 5 0 0 1 -5 5 h -40 a 5 5 0 0 1 -5 -5 v -20 a 5 5 0 0 1 5 -5 z"/>)~"));
  const double exact = 50e-3 * 30e-3 - (4 - kPi) * 25e-6;
  // Chords lie inside the arcs, each cutting off less than sagitta x chord: at most tolerance x arc length in all.
  CHECK(rounded.area() < exact);
  CHECK(rounded.area() > exact - kDefaultChordTolerance * 2 * kPi * 5e-3);
  CHECK(rounded.min_width() == Approx(0.030).epsilon(1e-6));

  // A D: a flat side and a half circle (sim::DShape{40 mm, 40 mm / 2 + 30 mm}).
  const Section d = section(svg(R"~(<path d="M -20 0 L 20 0 L 20 -30 A 20 20 0 0 0 -20 -30 Z"/>)~"));
  const Section shape = Section::make(DShape{0.040, 0.050});
  CHECK(d.area() < shape.area());
  CHECK(d.area() > shape.area() - kDefaultChordTolerance * kPi * 20e-3);
  CHECK(d.circumradius() == Approx(shape.circumradius()).epsilon(1e-3));

  // An ellipse 50 x 30 as four cubics (the usual kappa = 0.5523): close to the ellipse, within its error.
  const double k = 0.5523;
  const std::string e = "M 25 0 C 25 " + std::to_string(15 * k) + " " + std::to_string(25 * k) + " 15 0 15 C " +
                        std::to_string(-25 * k) + " 15 -25 " + std::to_string(15 * k) + " -25 0 C -25 " +
                        std::to_string(-15 * k) + " " + std::to_string(-25 * k) + " -15 0 -15 C " + std::to_string(25 * k) +
                        " -15 25 " + std::to_string(-15 * k) + " 25 0 Z";
  const Drawing ellipse = read(svg("<path d=\"" + e + "\"/>"));
  CHECK(ellipse.polygon.vertices.size() > 40);
  CHECK(ellipse.polygon.vertices.size() <= 512);
  CHECK(Section::make(ellipse.polygon).area() == Approx(Section::make(Ellipse{0.050, 0.030}).area()).epsilon(1e-3));
  // The same with the shorthand S (each control point reflected from the one before): the same vertices.
  const std::string e_short = "M 25 0 C 25 " + std::to_string(15 * k) + " " + std::to_string(25 * k) + " 15 0 15 S -25 " +
                              std::to_string(15 * k) + " -25 0 S " + std::to_string(-25 * k) + " -15 0 -15 S 25 " +
                              std::to_string(-15 * k) + " 25 0 Z";
  const Drawing ellipse_short = read(svg("<path d=\"" + e_short + "\"/>"));
  REQUIRE(ellipse_short.polygon.vertices.size() == ellipse.polygon.vertices.size());
  for (std::size_t i = 0; i < ellipse.polygon.vertices.size(); ++i)
    CHECK((ellipse_short.polygon.vertices[i] - ellipse.polygon.vertices[i]).norm() < 1e-9);
  // A coarser tolerance, fewer vertices.
  CHECK(read(svg("<path d=\"" + e + "\"/>"), 0.1e-3).polygon.vertices.size() < ellipse.polygon.vertices.size());

  // A lens of two quadratics.
  const Section lens = section(svg(R"~(<path d="M -20 0 Q 0 -15 20 0 Q 0 15 -20 0 Z"/>)~"));
  // Quadratics with the shorthand T: a rounded diamond, the same as with every control point written out.
  const Drawing t_short = read(svg(R"~(<path d="M 0 -10 Q 10 -10 10 0 T 0 10 T -10 0 T 0 -10 Z"/>)~"));
  const Drawing t_long = read(svg(R"~(<path d="M 0 -10 Q 10 -10 10 0 Q 10 10 0 10 Q -10 10 -10 0 Q -10 -10 0 -10 Z"/>)~"));
  REQUIRE(t_short.polygon.vertices.size() == t_long.polygon.vertices.size());
  CHECK(Section::make(t_short.polygon).area() == Approx(Section::make(t_long.polygon).area()).epsilon(1e-12));
  const double lens_area = 2 * (2.0 / 3) * 0.040 * 0.0075;  // each half: 2/3 of chord x height
  CHECK(lens.area() < lens_area);
  CHECK(lens.area() > lens_area - kDefaultChordTolerance * 2 * 0.045);  // each arc under 45 mm long
}

TEST_CASE("SVG units: the root's width over its viewBox, mm by default", "[quick][drawing]") {
  const std::string square = R"~(<path d="M 0 0 H 40 V 40 H 0 Z"/>)~";
  CHECK(section(svg(square, "")).min_width() == Approx(0.040));  // no width: user units are mm
  CHECK(section(svg(square, R"~(width="80mm" height="80mm" viewBox="0 0 160 160")~")).min_width() == Approx(0.020));
  CHECK(section(svg(square, R"~(width="4in" height="4in" viewBox="0 0 4 4")~")).min_width() == Approx(40 * 0.0254));
  CHECK(section(svg(square, R"~(width="10cm" viewBox="0 0 100 100")~")).min_width() == Approx(0.040));
  CHECK(section(svg(square, R"~(width="100" viewBox="0 0 100 100")~")).min_width() == Approx(0.040));  // unitless: mm
  CHECK(section(svg(square, R"~(width="400px")~")).min_width() == Approx(40 * 0.0254 / 96));  // px without a viewBox
  CHECK_THAT(read(svg(square, R"~(width="4in" viewBox="0 0 4 4")~")).units, Contains("25.4 mm"));
  CHECK_THAT(message(svg(square, R"~(width="50em" viewBox="0 0 4 4")~")),
             StartsWith("part.svg: <svg> line 2: unknown units: width=\"50em\""));
  CHECK_THAT(message(svg(square, R"~(width="50%" viewBox="0 0 4 4")~")), Contains("unknown units"));
  CHECK_THAT(message(svg(square, R"~(width="40mm" height="20mm" viewBox="0 0 40 40")~")), Contains("non-uniform units"));
}

TEST_CASE("SVG transforms reach the outline and its tolerance", "[quick][drawing]") {
  const Section s = section(svg(R"~(<g transform="translate(5 5) scale(2)"><path transform="rotate(30)" d="M 0 0 H 20 V 20 H 0 Z"/></g>)~"));
  CHECK(s.min_width() == Approx(0.040));
  CHECK(s.area() == Approx(0.0016));
  // Mirrored (scale(-1 1)) drawings come out counter-clockwise all the same.
  CHECK(section(svg(R"~(<path transform="scale(-1 1)" d="M 0 0 L 30 0 L 0 20 Z"/>)~")).area() == Approx(0.0003));
  // A circle of radius 5 scaled by 4: chords within the tolerance of the 20 mm circle, so as many as it needs.
  const Drawing small = read(svg(R"~(<path transform="scale(4)" d="M 5 0 A 5 5 0 0 1 -5 0 A 5 5 0 0 1 5 0 Z"/>)~"));
  const Drawing big = read(svg(R"~(<path d="M 20 0 A 20 20 0 0 1 -20 0 A 20 20 0 0 1 20 0 Z"/>)~"));
  CHECK(small.polygon.vertices.size() == big.polygon.vertices.size());
  // Paths inside <defs> are not drawn.
  CHECK(read(svg(R"~(<defs><path d="M 0 0 H 9 V 9 Z"/></defs><path d="M 0 0 H 40 V 40 H 0 Z"/>)~")).polygon.vertices.size() == 4);
}

TEST_CASE("bad SVG drawings: one line naming the file and the place", "[quick][drawing]") {
  CHECK(message(svg(R"~(<path d="M 0 0 L 40 0 L 40 40 L 0 40"/>)~")) ==
        "part.svg: no closed path in the drawing (1 open one); a peg's section is one closed outline");
  CHECK_THAT(message(svg("")), StartsWith("part.svg: no closed path"));
  CHECK_THAT(message(svg(R"~(<path id="bow" d="M 0 0 L 40 40 L 40 0 L 0 40 Z"/>)~")),
             StartsWith("part.svg: path 1 (id \"bow\"), subpath 1, line 3: the outline crosses itself"));
  CHECK_THAT(message(svg(R"~(<path d="M 0 0 H 40 V 40 H 0 Z M 50 0 H 60 V 10 H 50 Z"/>)~")),
             StartsWith("part.svg: 2 closed outlines (path 1, subpath 1, line 3; path 1, subpath 2, line 3)"));
  CHECK_THAT(message(svg(R"~(<path d="M 0 0 L 40 0 X 3"/>)~")), StartsWith("part.svg: path 1, line 3: bad path data"));
  CHECK_THAT(message("<svg><path d='M 0 0'></svg>"), StartsWith("part.svg: line 1: not XML"));
  CHECK_THAT(message("<html/>"), StartsWith("part.svg: not an SVG file"));
  CHECK_THAT(message(svg(R"~(<path transform="scale(0 1)" d="M 0 0 H 40 V 40 H 0 Z"/>)~")), Contains("degenerate"));
  // A circle at a tolerance far too fine for the vertex cap.
  CHECK_THAT(message(svg(R"~(<path d="M 20 0 A 20 20 0 0 1 -20 0 A 20 20 0 0 1 20 0 Z"/>)~"), 1e-9),
             Contains("more than a section takes (512)"));
  CHECK_THAT(message(svg(R"~(<path d="M 0 0 H 40 V 40 H 0 Z"/>)~"), 0), Contains("tolerance must be positive"));
  // Far too fine: refused at the cap on flattened points, before memory fills (12 arcs of 30 degrees, each
  // capped at kMaxChordsPerCurve chords).
  std::string twelve = "M 20 0";
  for (int k = 1; k <= 12; ++k)
    twelve += " A 20 20 0 0 1 " + std::to_string(20 * std::cos(k * kPi / 6)) + " " + std::to_string(20 * std::sin(k * kPi / 6));
  CHECK_THAT(message(svg("<path d=\"" + twelve + " Z\"/>"), 1e-15),
             StartsWith("part.svg: path 1, line 3: over 1000000 points at this tolerance"));
  // An L is a simple outline, not convex: a section like any other (40 x 15 + 15 x 35 mm^2).
  const Section l = section(svg(R"~(<path id="L" d="M 0 0 H 40 V -15 H 15 V -50 H 0 Z"/>)~"));
  CHECK(l.area() == Approx(40e-3 * 15e-3 + 15e-3 * 35e-3).epsilon(1e-9));
  CHECK_FALSE(l.convex());
}

TEST_CASE("a drawn section too small for the cell, a file that is not there", "[quick][drawing]") {
  const Drawing tiny = read(svg(R"~(<path d="M 0 0 H 2 V 2 H 0 Z"/>)~"));  // 2 mm square: under the 1.5 mm tip chamfer
  CHECK_THAT([&] {
    try {
      check_fits_cell(tiny, CellSettings{});
    } catch (const ShapeError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  }(), StartsWith("part.svg: the section is too small for the cell: peg.tip_chamfer"));
  CHECK_NOTHROW(check_fits_cell(read(svg(R"~(<path d="M 0 0 H 40 V 40 H 0 Z"/>)~")), CellSettings{}));
  CHECK_THROWS_WITH(read_drawing("/nonexistent/part.svg"), StartsWith("/nonexistent/part.svg: cannot open it (No such file"));
  CHECK_THROWS_WITH(read_drawing("part.step"), StartsWith("part.step: not a drawing this reads"));
}

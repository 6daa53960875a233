// SPDX-License-Identifier: Apache-2.0
#include "daemon/control/shape_syntax.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <utility>

#include "daemon/control/units.h"

namespace armmon::daemon {
namespace {

struct LibraryPeg {
  const char* name;
  const char* description;  // mm
};

// The named pegs: sizes in mm, chosen so the target point can be placed surely over the hole despite a 6.35 mm
// vision error: about 40 to 60 mm across (the largest caliper width) and no narrower than 25 mm (the smallest),
// checked by tests/sim/test_target_point.cc. The round peg is the exception: the paper's round-peg demonstration
// (and the cell's default) uses 25 mm, and it needs no target point.
//   name         across  narrowest  target point
//   round         25.0     25.0     none needed (any point)
//   square        56.6     40.0     a 90 deg corner
//   rectangle     55.9     25.0     a 90 deg corner (2:1)
//   triangle      57.0     28.9     the 30.5 deg apex (isosceles, base 30, height 55: the paper's figure 2)
//   equilateral   43.3     37.5     a 60 deg corner
//   pentagon      47.6     45.2     a 108 deg corner
//   hexagon       50.0     43.3     a 120 deg corner
//   ellipse       50.0     30.0     an end of the major axis (radius of curvature 9 mm)
//   d             56.1     40.0     a 90 deg corner of the flat side (a half disc of diameter 40 on a 40 x 30 rectangle)
// The non-convex pegs (docs/nonconvex.md; their narrowest is their convex hull's; every arm at least 14 mm wide and
// the star's notches 11 mm out, so the 1.5 mm tip chamfer and the gripper's jaws fit):
//   l-shape       56.6     39.6     the 90 deg outer corner (40 x 40, arms 16 wide)
//   t-shape       58.8     48.0     a 90 deg foot of the stem (bar 50 x 16 on a stem 18 wide, 48 tall in all)
//   cross         52.5     46.7     an arm's 90 deg corner (arms 16 wide, 50 from tip to tip)
//   star          56.0     39.6     a 42.1 deg point (four points at 28 mm, the notches at 11 mm)
//   u-shape       59.5     40.0     a 90 deg outer corner (44 x 40, arms and base 14 thick, a 16 mm slot)
constexpr LibraryPeg kLibrary[] = {
    {"round", "(circle 25)"},
    {"square", "(rectangle 40 40)"},
    {"rectangle", "(rectangle 50 25)"},
    {"triangle", "(polygon (0 0) (30 0) (15 55))"},
    {"equilateral", "(regular 3 50)"},
    {"pentagon", "(regular 5 50)"},
    {"hexagon", "(regular 6 50)"},
    {"ellipse", "(ellipse 50 30)"},
    {"d", "(d 40 50)"},
    {"l-shape", "(polygon (0 0) (40 0) (40 16) (16 16) (16 40) (0 40))"},
    {"t-shape", "(polygon (-9 0) (9 0) (9 32) (25 32) (25 48) (-25 48) (-25 32) (-9 32))"},
    {"cross", "(polygon (8 -8) (25 -8) (25 8) (8 8) (8 25) (-8 25) (-8 8) (-25 8) (-25 -8) (-8 -8) (-8 -25) (8 -25))"},
    {"star", "(polygon (28 0) (7.7782 7.7782) (0 28) (-7.7782 7.7782) (-28 0) (-7.7782 -7.7782) (0 -28) (7.7782 -7.7782))"},
    {"u-shape", "(polygon (-22 0) (22 0) (22 40) (8 40) (8 14) (-8 14) (-8 40) (-22 40))"},
};

class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {}

  sim::ShapeSpec parse() {
    expect('(');
    const std::string head = symbol();
    sim::ShapeSpec spec;
    if (head == "circle") {
      spec = sim::Circle{mm(number("circle: diameter"))};
    } else if (head == "ellipse") {
      const double a = number("ellipse: major axis");
      spec = sim::Ellipse{mm(a), mm(number("ellipse: minor axis"))};
    } else if (head == "rectangle") {
      const double w = number("rectangle: width");
      spec = sim::Rectangle{mm(w), mm(number("rectangle: height"))};
    } else if (head == "regular") {
      const double n = number("regular: number of sides");
      if (n != std::floor(n)) fail("regular: the number of sides must be a whole number");
      spec = sim::RegularPolygon{static_cast<int>(n), mm(number("regular: circumscribed diameter"))};
    } else if (head == "d") {
      const double w = number("d: width");
      spec = sim::DShape{mm(w), mm(number("d: height"))};
    } else if (head == "polygon") {
      sim::Polygon polygon;
      while (peek() == '(') {
        expect('(');
        const std::string where = "polygon: vertex " + std::to_string(polygon.vertices.size() + 1);
        const double x = number(where + " x");
        const double y = number(where + " y");
        expect(')');
        polygon.vertices.emplace_back(mm(x), mm(y));
      }
      spec = std::move(polygon);
    } else {
      fail("unknown shape '" + head + "' (expected circle, ellipse, rectangle, regular, polygon or d)");
    }
    expect(')');
    if (peek() != '\0') fail("unexpected text after the shape");
    return spec;
  }

 private:
  static double mm(double v) { return from_mm(v); }

  [[noreturn]] void fail(const std::string& what) const {
    throw sim::ShapeError("shape: " + what + " at character " + std::to_string(pos_ + 1) + " of \"" +
                          std::string(text_) + "\"");
  }
  char peek() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    return pos_ < text_.size() ? text_[pos_] : '\0';
  }
  void expect(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++pos_;
  }
  std::string symbol() {
    peek();
    const std::size_t start = pos_;
    while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '-')) ++pos_;
    if (start == pos_) fail("expected a shape name");
    return std::string(text_.substr(start, pos_ - start));
  }
  double number(const std::string& what) {
    peek();
    // strtod on the token alone (up to a space or a parenthesis): linear in the text, however long.
    std::size_t stop = pos_;
    while (stop < text_.size() && !std::isspace(static_cast<unsigned char>(text_[stop])) && text_[stop] != '(' &&
           text_[stop] != ')')
      ++stop;
    const std::string token(text_.substr(pos_, stop - pos_));
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str()) fail(what + ": expected a number");
    if (!std::isfinite(v)) fail(what + ": must be finite");
    pos_ += static_cast<std::size_t>(end - token.c_str());
    return v;
  }

  std::string_view text_;
  std::size_t pos_ = 0;
};

}  // namespace

sim::ShapeSpec parse_shape(std::string_view text) {
  for (const auto& peg : kLibrary) {
    if (text == peg.name) return Parser(peg.description).parse();
  }
  std::size_t first = 0;
  while (first < text.size() && std::isspace(static_cast<unsigned char>(text[first]))) ++first;
  if (first == text.size() || text[first] != '(') {
    std::string names;
    for (const auto& peg : kLibrary) names += std::string(names.empty() ? "" : ", ") + peg.name;
    throw sim::ShapeError("shape: unknown peg '" + std::string(text) + "' (library: " + names +
                          "; or an expression such as (circle 25))");
  }
  return Parser(text).parse();
}

std::string describe_shape(const sim::ShapeSpec& spec) {
  std::ostringstream out;
  out.precision(10);
  struct Visitor {
    std::ostringstream& out;
    void operator()(const sim::Circle& c) const { out << "(circle " << to_mm(c.diameter) << ")"; }
    void operator()(const sim::Ellipse& e) const { out << "(ellipse " << to_mm(e.major) << ' ' << to_mm(e.minor) << ")"; }
    void operator()(const sim::Rectangle& r) const { out << "(rectangle " << to_mm(r.width) << ' ' << to_mm(r.height) << ")"; }
    void operator()(const sim::RegularPolygon& r) const {
      out << "(regular " << r.sides << ' ' << to_mm(r.circumscribed_diameter) << ")";
    }
    void operator()(const sim::DShape& d) const { out << "(d " << to_mm(d.width) << ' ' << to_mm(d.height) << ")"; }
    void operator()(const sim::Polygon& p) const {
      out << "(polygon";
      for (const auto& v : p.vertices) out << " (" << to_mm(v.x()) << ' ' << to_mm(v.y()) << ")";
      out << ")";
    }
  };
  std::visit(Visitor{out}, spec);
  return out.str();
}

std::vector<std::string> peg_library_names() {
  std::vector<std::string> names;
  for (const auto& peg : kLibrary) names.emplace_back(peg.name);
  return names;
}

}  // namespace armmon::daemon

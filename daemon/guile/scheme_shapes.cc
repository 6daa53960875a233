// SPDX-License-Identifier: Apache-2.0
// Peg cross-sections for scripts: the target point (paper, section V) and a section's properties, in the paper's
// units (mm, degrees). A shape is a library name (a symbol or a string: 'triangle, "d"), a shape expression as a
// Scheme list ('(polygon (0 0) (50 0) (25 40)), vertices as lists or vectors, any real numbers), or the same
// expression as a string; (peg-from-file FILE) makes such an expression from a drawing. The list is written out in the text syntax of daemon/control/shape_syntax.h and parsed there,
// so scripts, --peg and traces share one syntax and one set of messages. Every bad shape raises `bad-shape`.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "daemon/control/shape_syntax.h"
#include "daemon/control/units.h"
#include "daemon/guile/scheme_support.h"
#include "sim/drawing/drawing.h"
#include "sim/shape.h"
#include "sim/target_point.h"

namespace armmon::daemon {
namespace {

constexpr int kMaxNesting = 4;  // (polygon (x y) ...) nests twice
constexpr std::size_t kMaxText = 40000;  // characters: a polygon of 512 vertices in full precision needs ~26000

[[noreturn]] void bad_shape(const std::string& problem) {
  throw SchemeError("bad-shape", "argument 1 (shape): " + problem +
                                     "; expected a library name such as 'triangle or a shape such as '(circle 25)");
}

std::string printed(SCM value) {
  char* text = scm_to_utf8_string(scm_object_to_string(value, SCM_UNDEFINED));
  std::string out(text);
  free(text);
  return out;
}

// Appends the text syntax of one element of a shape expression: symbols, reals, and lists or vectors of them.
void write_element(SCM value, int depth, std::string* out) {
  if (depth > kMaxNesting) bad_shape("nested too deeply");
  if (out->size() > kMaxText) bad_shape("too long (a polygon has at most " + std::to_string(sim::kMaxPolygonVertices) + " vertices)");
  if (scm_is_symbol(value)) {
    char* name = scm_to_utf8_string(scm_symbol_to_string(value));
    *out += name;
    free(name);
  } else if (scm_is_real(value)) {
    const double v = scm_to_double(value);
    if (!std::isfinite(v)) bad_shape("the number " + printed(value) + " is not finite");
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", v);
    *out += text;
  } else if (scm_is_null(value) || scm_is_pair(value)) {
    if (scm_is_false(scm_list_p(value))) bad_shape("not a proper list: " + printed(value));
    *out += '(';
    bool first = true;
    for (SCM rest = value; scm_is_pair(rest); rest = scm_cdr(rest), first = false) {
      if (!first) *out += ' ';
      write_element(scm_car(rest), depth + 1, out);
    }
    *out += ')';
  } else if (scm_is_vector(value)) {
    *out += '(';
    const std::size_t n = scm_c_vector_length(value);
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0) *out += ' ';
      write_element(scm_c_vector_ref(value, i), depth + 1, out);
    }
    *out += ')';
  } else {
    bad_shape("unexpected " + printed(value) + " in the shape expression");
  }
}

// The shape argument as text for parse_shape: a library name or an expression, in mm.
std::string shape_text(SCM shape) {
  if (scm_is_string(shape)) {
    if (scm_c_string_length(shape) > kMaxText) bad_shape("too long (a polygon has at most " + std::to_string(sim::kMaxPolygonVertices) + " vertices)");
    return string_arg(shape, 1, "shape");
  }
  if (scm_is_symbol(shape)) {
    std::string name;
    write_element(shape, 0, &name);
    return name;
  }
  if (scm_is_pair(shape)) {
    std::string text;
    write_element(shape, 0, &text);
    return text;
  }
  bad_shape("got " + printed(shape));
}

sim::Section section_arg(SCM shape) { return sim::Section::make(parse_shape(shape_text(shape))); }

SCM vector2_mm(const Eigen::Vector2d& v) {
  return scm_vector(scm_list_2(scm_from_double(to_mm(v.x())), scm_from_double(to_mm(v.y()))));
}
SCM vector2(const Eigen::Vector2d& v) { return scm_vector(scm_list_2(scm_from_double(v.x()), scm_from_double(v.y()))); }

}  // namespace

ARMMON_DEFINE(scm_armmon_target_point, "target-point", kSandbox, 1, 0, 0, (SCM shape), "SHAPE",
              "the point of the peg's cross-section SHAPE that the oriented insertion leads with (the paper's "
              "target point), and why. SHAPE is a library name, 'round 'square 'rectangle 'triangle "
              "'equilateral 'pentagon 'hexagon 'ellipse 'd 'l-shape 't-shape 'cross 'star 'u-shape (a symbol or a "
              "string), or a shape in mm, '(circle D) '(ellipse A B) '(rectangle W H) '(regular N D) '(d W H) "
              "'(polygon (X Y) ...) (counter-clockwise, convex or not). The rules: a "
              "circle needs no orientation (its +x point); otherwise the smallest radius of curvature, a corner "
              "counting as 0 (so a corner beats a curve, and an ellipse takes an end of its major axis); among "
              "corners the smallest interior angle (for a non-convex polygon only the corners of its convex "
              "hull); ties to the point farthest from the centroid, then the "
              "first counter-clockwise from +x. Returns an alist, in the section's centroid frame: point (#(x "
              "y) mm), direction (unit #(dx dy) from the centroid toward the point), interior-angle (deg; 180 "
              "at a smooth point), radius-of-curvature (mm; 0 at a corner), reason (a sentence), "
              "needs-orientation (#f for a circle), candidates (points that tied; 0 for a circle), "
              "symmetric-tie (the polar angle chose among equals), vertex (index in shape-info's outline, from "
              "0; #f at a smooth point). A bad shape, a self-intersecting or degenerate polygon, or a shape with no "
              "usable target point raises `bad-shape` saying why.") {
  const sim::Section section = section_arg(shape);
  const sim::TargetPoint t = sim::target_point(section);
  return alist({{"point", vector2_mm(t.point)},
                {"direction", vector2(t.direction)},
                {"interior-angle", scm_from_double(to_deg(t.interior_angle))},
                {"radius-of-curvature", scm_from_double(to_mm(t.radius_of_curvature))},
                {"reason", scm_from_utf8_string(t.reason.c_str())},
                {"needs-orientation", scm_from_bool(t.needs_orientation)},
                {"candidates", scm_from_int(t.candidates)},
                {"symmetric-tie", scm_from_bool(t.symmetric_tie)},
                {"vertex", t.vertex >= 0 ? scm_from_int(t.vertex) : SCM_BOOL_F}});
}

ARMMON_DEFINE(scm_armmon_shape_info, "shape-info", kSandbox, 1, 0, 0, (SCM shape), "SHAPE",
              "the peg cross-section SHAPE (as for target-point) as the cell builds it, in mm and degrees: an "
              "alist with description (the shape's text), area (mm^2), circumradius (largest distance from the "
              "centroid to the boundary), inscribed-radius, min-width (the narrowest slot it passes), symmetry "
              "(smallest rotation onto itself, deg: 0 for a circle, 360 for none), smooth? (no corners), "
              "centroid (#(x y): where the centroid lies in the description's coordinates), and outline (a list "
              "of #(x y) counter-clockwise in the centroid frame: a polygon's vertices, curves sampled with 64 "
              "points per turn). A bad shape raises `bad-shape`.") {
  const sim::Section section = section_arg(shape);
  SCM outline = SCM_EOL;
  const auto points = section.outline(64);
  for (auto it = points.rbegin(); it != points.rend(); ++it) outline = scm_cons(vector2_mm(*it), outline);
  return alist({{"description", scm_from_utf8_string(describe_shape(section.spec()).c_str())},
                {"area", scm_from_double(to_mm2(section.area()))},
                {"circumradius", scm_from_double(to_mm(section.circumradius()))},
                {"inscribed-radius", scm_from_double(to_mm(section.inscribed_radius()))},
                {"min-width", scm_from_double(to_mm(section.min_width()))},
                {"symmetry", scm_from_double(to_deg(section.symmetry_angle()))},
                {"smooth?", scm_from_bool(section.smooth())},
                {"centroid", vector2_mm(section.centroid_offset())},
                {"outline", outline}});
}

ARMMON_DEFINE(scm_armmon_peg_from_file, "peg-from-file", kLocal, 1, 1, 0, (SCM file, SCM tolerance),
              "FILE [TOLERANCE]",
              "the peg cross-section drawn in FILE, an SVG path or a DXF polyline (chosen by the extension, .svg "
              "or .dxf), as a shape expression '(polygon (X Y) ...) in mm that target-point, shape-info and the "
              "strategy take like any other. Curves (arcs, bulges, Beziers) are flattened to chords within "
              "TOLERANCE mm of them (default 0.01); the drawing holds one closed outline, counter-clockwise or "
              "not, of at most 512 vertices at that tolerance. Units: SVG's width over its viewBox, DXF's "
              "$INSUNITS, mm when the file does not say; an SVG's y axis points down the page, so the section is "
              "the drawing as seen (docs/drawing.md). Reads a file, so it is not offered to sandboxed clients: "
              "they give the expression. A drawing that cannot be a section (no closed outline, several, one "
              "that crosses itself or is non-convex, unknown units, too small for the default cell's tip chamfer "
              "and clearance, a file that is not there) raises `bad-shape` in one line naming the file and the "
              "place.") {
  const std::string path = string_arg(file, 1, "file");
  const double tol = SCM_UNBNDP(tolerance) ? sim::drawing::kDefaultChordTolerance
                                           : from_mm(positive_arg(tolerance, 2, "tolerance in mm"));
  const sim::drawing::Drawing drawing = sim::drawing::read_drawing(path, tol);
  sim::drawing::check_fits_cell(drawing, sim::CellSettings{});
  SCM vertices = SCM_EOL;
  const auto& v = drawing.polygon.vertices;
  for (auto it = v.rbegin(); it != v.rend(); ++it)
    vertices = scm_cons(scm_list_2(scm_from_double(to_mm(it->x())), scm_from_double(to_mm(it->y()))), vertices);
  return scm_cons(scm_from_utf8_symbol("polygon"), vertices);
}

}  // namespace armmon::daemon

// SPDX-License-Identifier: Apache-2.0
#include "sim/drawing/svg_path.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include <boost/array.hpp>
#include <boost/range/iterator_range.hpp>
#include <rapidxml_ns/rapidxml_ns.hpp>
#include <svgpp/parser/path_data.hpp>
#include <svgpp/parser/transform_list.hpp>

namespace armmon::sim::drawing {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMetresPerInch = 0.0254;

using Node = rapidxml_ns::xml_node<char>;
using Range = boost::iterator_range<const char*>;

// The affine map x' = a x + c y + e, y' = b x + d y + f (SVG's matrix(a b c d e f)).
struct Affine {
  std::array<double, 6> m{1, 0, 0, 1, 0, 0};
  Point apply(const Point& p) const { return {m[0] * p.x() + m[2] * p.y() + m[4], m[1] * p.x() + m[3] * p.y() + m[5]}; }
  Affine then_local(const Affine& local) const {  // this * local: local's coordinates into this one's
    const auto& a = m;
    const auto& b = local.m;
    return Affine{{a[0] * b[0] + a[2] * b[1], a[1] * b[0] + a[3] * b[1], a[0] * b[2] + a[2] * b[3],
                   a[1] * b[2] + a[3] * b[3], a[0] * b[4] + a[2] * b[5] + a[4], a[1] * b[4] + a[3] * b[5] + a[5]}};
  }
  // The largest stretch of the linear part (its largest singular value): a chord within t of its curve before the
  // map is within t * stretch after it.
  double stretch() const {
    const double a = m[0], b = m[1], c = m[2], d = m[3];
    const double s = a * a + b * b + c * c + d * d, det = a * d - b * c;
    return std::sqrt((s + std::sqrt(std::max(0.0, s * s - 4 * det * det))) / 2);
  }
  double det() const { return m[0] * m[3] - m[1] * m[2]; }
};

std::string text_of(const char* p, std::size_t n) { return std::string(p, n); }

std::string local_name(const Node* node) { return text_of(node->local_name(), node->local_name_size()); }

const rapidxml_ns::xml_attribute<char>* attribute(const Node* node, const char* name) {
  for (auto* a = node->first_attribute(); a; a = a->next_attribute()) {
    if (text_of(a->local_name(), a->local_name_size()) == name) return a;
  }
  return nullptr;
}

// The transform list's matrices, joined (svgpp's default policy: one matrix event).
struct TransformContext {
  Affine affine;
  void transform_matrix(const boost::array<double, 6>& m) {
    affine = affine.then_local(Affine{{m[0], m[1], m[2], m[3], m[4], m[5]}});
  }
};

// Collects a <path>'s subpaths as flattened points in the path's own coordinates (svgpp gives absolute ones).
struct PathContext {
  double tolerance;  // in the path's coordinates
  struct Subpath {
    std::vector<Point> points;
    bool closed = false;
  };
  std::vector<Subpath> subpaths;
  Point current{0, 0}, start{0, 0};
  bool open = false;  // a subpath takes the drawing commands
  std::size_t total = 0, counted = 0;  // points so far (the cap), and those of the current subpath counted

  void begin_if_needed() {
    if (!open) {
      subpaths.push_back({{current}, false});
      counted = 0;
      start = current;
      open = true;
    }
  }
  void end_point(const Point& p) {
    subpaths.back().points.push_back(p);
    current = p;
    total += subpaths.back().points.size() - counted;
    counted = subpaths.back().points.size();
    if (total > kMaxFlattenedPoints) throw std::length_error("over " + std::to_string(kMaxFlattenedPoints) +
                                                             " points at this tolerance (a section takes 512)");
  }
  template <class Tag>
  void path_move_to(double x, double y, Tag) {
    open = false;
    current = {x, y};
    begin_if_needed();
  }
  template <class Tag>
  void path_line_to(double x, double y, Tag) {
    begin_if_needed();
    end_point({x, y});
  }
  template <class Tag>
  void path_quadratic_bezier_to(double x1, double y1, double x, double y, Tag) {
    begin_if_needed();
    flatten_quadratic(current, {x1, y1}, {x, y}, tolerance, &subpaths.back().points);
    end_point({x, y});
  }
  template <class Tag>
  void path_cubic_bezier_to(double x1, double y1, double x2, double y2, double x, double y, Tag) {
    begin_if_needed();
    flatten_cubic(current, {x1, y1}, {x2, y2}, {x, y}, tolerance, &subpaths.back().points);
    end_point({x, y});
  }
  // SVG's arc from its end points to its centre (SVG 1.1, appendix F.6.5).
  template <class Tag>
  void path_elliptical_arc_to(double rx, double ry, double rotation_deg, bool large_arc, bool sweep, double x,
                              double y, Tag) {
    begin_if_needed();
    const Point p0 = current, p1{x, y};
    rx = std::abs(rx);
    ry = std::abs(ry);
    if (rx == 0 || ry == 0 || p0 == p1) {  // a straight line (or nothing), as SVG says
      end_point(p1);
      return;
    }
    const double phi = rotation_deg * kPi / 180, c = std::cos(phi), s = std::sin(phi);
    const Point h = (p0 - p1) / 2;
    const double x1 = c * h.x() + s * h.y(), y1 = -s * h.x() + c * h.y();
    const double lambda = x1 * x1 / (rx * rx) + y1 * y1 / (ry * ry);
    if (lambda > 1) {
      rx *= std::sqrt(lambda);
      ry *= std::sqrt(lambda);
    }
    const double num = rx * rx * ry * ry - rx * rx * y1 * y1 - ry * ry * x1 * x1;
    const double den = rx * rx * y1 * y1 + ry * ry * x1 * x1;
    const double coef = (large_arc != sweep ? 1 : -1) * std::sqrt(std::max(0.0, num / den));
    const double cx1 = coef * rx * y1 / ry, cy1 = -coef * ry * x1 / rx;
    const Point centre{c * cx1 - s * cy1 + (p0.x() + p1.x()) / 2, s * cx1 + c * cy1 + (p0.y() + p1.y()) / 2};
    const double theta = std::atan2((y1 - cy1) / ry, (x1 - cx1) / rx);
    double dtheta = std::atan2((-y1 - cy1) / ry, (-x1 - cx1) / rx) - theta;
    if (sweep && dtheta < 0) dtheta += 2 * kPi;
    if (!sweep && dtheta > 0) dtheta -= 2 * kPi;
    flatten_ellipse_arc(centre, rx, ry, phi, theta, dtheta, tolerance, &subpaths.back().points);
    end_point(p1);
  }
  void path_close_subpath() {
    if (open) {
      subpaths.back().closed = true;
      current = start;
      open = false;
    }
  }
  void path_exit() {}
};

// A length with a unit, in metres; unitless lengths are taken as mm (docs/drawing.md). False for a unit we do not
// know (%, em, ex, ...). `unitless` says there was none.
bool length_metres(const std::string& text, double* metres, bool* unitless) {
  const char* begin = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (end == begin || !std::isfinite(v)) return false;
  std::string unit(end);
  unit.erase(std::remove_if(unit.begin(), unit.end(), [](char ch) { return std::isspace(static_cast<unsigned char>(ch)); }),
             unit.end());
  *unitless = unit.empty();
  double scale = 0;
  if (unit.empty() || unit == "mm") scale = 1e-3;
  else if (unit == "cm") scale = 1e-2;
  else if (unit == "in") scale = kMetresPerInch;
  else if (unit == "pt") scale = kMetresPerInch / 72;
  else if (unit == "pc") scale = kMetresPerInch / 6;
  else if (unit == "px") scale = kMetresPerInch / 96;
  else if (unit == "Q") scale = 0.25e-3;
  else return false;
  *metres = v * scale;
  return true;
}

class SvgReader {
 public:
  SvgReader(const std::string& text, std::string file, double tolerance)
      : text_(text), file_(std::move(file)), tolerance_(tolerance), buffer_(text.begin(), text.end()) {
    buffer_.push_back('\0');
  }

  SvgOutlines read() {
    rapidxml_ns::xml_document<char> doc;
    try {
      doc.parse<0>(buffer_.data());
    } catch (const rapidxml_ns::parse_error& e) {
      fail(line_of(e.where<char>()), std::string("not XML: ") + e.what());
    }
    const Node* root = doc.first_node();
    while (root && root->type() != rapidxml_ns::node_element) root = root->next_sibling();
    if (!root || local_name(root) != "svg") fail("", "not an SVG file (its root element is not <svg>)");
    const double unit = user_unit(root);
    Affine page;  // user units to metres, y up
    page.m = {unit, 0, 0, -unit, 0, 0};
    walk(root, page, 0);
    return std::move(result_);
  }

 private:
  [[noreturn]] void fail(const std::string& place, const std::string& problem) const {
    throw ShapeError(file_ + ": " + (place.empty() ? "" : place + ": ") + problem);
  }
  std::string line_of(const char* p) const {
    if (!p || p < buffer_.data() || p > buffer_.data() + text_.size()) return "";
    const auto offset = static_cast<std::size_t>(p - buffer_.data());
    return "line " + std::to_string(1 + std::count(text_.begin(), text_.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
  }

  // Metres per user unit, from the root's width, height and viewBox.
  double user_unit(const Node* root) {
    const auto* width = attribute(root, "width");
    const auto* height = attribute(root, "height");
    const auto* view_box = attribute(root, "viewBox");
    const std::string where = "<svg> " + line_of(root->name());
    auto length = [&](const rapidxml_ns::xml_attribute<char>* a, const char* name, bool* unitless) {
      double m = 0;
      const std::string value = text_of(a->value(), a->value_size());
      if (!length_metres(value, &m, unitless) || !(m > 0))
        fail(where, std::string("unknown units: ") + name + "=\"" + value +
                        "\" (expected a positive length in mm, cm, in, pt, pc, px or Q, or a plain number: mm)");
      return m;
    };
    if (!width) {
      result_.units = "1 user unit = 1 mm (no width given: assumed)";
      return 1e-3;
    }
    bool unitless = false, unitless_h = false;
    const double w = length(width, "width", &unitless);
    const double h = height ? length(height, "height", &unitless_h) : 0;
    if (!view_box) {
      if (unitless) {
        result_.units = "1 user unit = 1 mm (a width without a unit: assumed)";
        return 1e-3;
      }
      result_.units = "1 user unit = 1 px = 1/96 in (a width with a unit and no viewBox, as SVG says)";
      return kMetresPerInch / 96;
    }
    std::string box = text_of(view_box->value(), view_box->value_size());
    std::replace(box.begin(), box.end(), ',', ' ');
    std::istringstream in(box);
    double bx = 0, by = 0, bw = 0, bh = 0;
    if (!(in >> bx >> by >> bw >> bh) || !(bw > 0) || !(bh > 0))
      fail(where, "viewBox=\"" + text_of(view_box->value(), view_box->value_size()) + "\" is not four numbers with a positive width and height");
    const double unit = w / bw;
    if (height && std::abs(h / bh - unit) > 1e-6 * unit)
      fail(where, "non-uniform units: width / viewBox width = " + std::to_string(unit * 1e3) + " mm but height / viewBox height = " +
                      std::to_string(h / bh * 1e3) + " mm per user unit");
    std::ostringstream says;
    says.precision(6);
    says << "1 user unit = " << unit * 1e3 << " mm (width " << text_of(width->value(), width->value_size())
         << (unitless ? ", a plain number: mm" : "") << " over a viewBox " << bw << " wide)";
    result_.units = says.str();
    return unit;
  }

  Affine transform_of(const Node* node, const Affine& parent) const {
    const auto* t = attribute(node, "transform");
    if (!t) return parent;
    TransformContext context;
    try {
      svgpp::value_parser<svgpp::tag::type::transform_list>::parse(svgpp::tag::attribute::transform(), context,
                                                                  Range(t->value(), t->value() + t->value_size()),
                                                                  svgpp::tag::source::attribute());
    } catch (const std::exception& e) {
      fail("<" + local_name(node) + "> " + line_of(node->name()), std::string("bad transform: ") + e.what());
    }
    return parent.then_local(context.affine);
  }

  void walk(const Node* node, const Affine& parent, int depth) {
    if (depth > 64) fail("<" + local_name(node) + "> " + line_of(node->name()), "nested too deeply");
    for (const Node* child = node->first_node(); child; child = child->next_sibling()) {
      if (child->type() != rapidxml_ns::node_element) continue;
      const std::string name = local_name(child);
      if (name == "defs" || name == "clipPath" || name == "mask" || name == "marker" || name == "pattern" ||
          name == "symbol" || name == "metadata" || name == "title" || name == "desc" || name == "style")
        continue;
      const Affine here = transform_of(child, parent);
      if (name == "path") path(child, here);
      else if (name == "svg") fail("<svg> " + line_of(child->name()), "a nested <svg> is not read (flatten it into one)");
      else walk(child, here, depth + 1);
    }
  }

  void path(const Node* node, const Affine& to_metres) {
    ++paths_;
    std::string place = "path " + std::to_string(paths_);
    if (const auto* id = attribute(node, "id")) place += " (id \"" + text_of(id->value(), id->value_size()) + "\")";
    const std::string line = line_of(node->name());
    const auto* d = attribute(node, "d");
    if (!d) return;
    const double det = to_metres.det();
    if (!(std::abs(det) > 0) || !std::isfinite(det)) fail(place + ", " + line, "its transform is degenerate (it flattens the path)");
    PathContext context;
    context.tolerance = tolerance_ / to_metres.stretch();
    context.total = points_;
    try {
      svgpp::value_parser<svgpp::tag::type::path_data>::parse(svgpp::tag::attribute::d(), context,
                                                             Range(d->value(), d->value() + d->value_size()),
                                                             svgpp::tag::source::attribute());
    } catch (const std::length_error& e) {  // the cap on points
      fail(place + ", " + line, e.what());
    } catch (const std::exception& e) {
      fail(place + ", " + line, std::string("bad path data: ") + e.what());
    }
    points_ = context.total;
    int index = 0;
    for (auto& sub : context.subpaths) {
      ++index;
      if (sub.points.size() < 2) continue;  // a lone moveto
      const bool closed = sub.closed || (sub.points.back() - sub.points.front()).norm() <= context.tolerance;
      if (!closed) {
        ++result_.open_subpaths;
        continue;
      }
      Outline outline;
      outline.place = place + ", subpath " + std::to_string(index) + ", " + line;
      for (const Point& p : sub.points) outline.points.push_back(to_metres.apply(p));
      result_.closed.push_back(std::move(outline));
    }
  }

  const std::string& text_;
  std::string file_;
  double tolerance_;
  std::vector<char> buffer_;
  SvgOutlines result_;
  int paths_ = 0;
  std::size_t points_ = 0;  // flattened points of every path so far (the cap)
};

}  // namespace

SvgOutlines read_svg(const std::string& text, const std::string& file, double tolerance) {
  return SvgReader(text, file, tolerance).read();
}

}  // namespace armmon::sim::drawing

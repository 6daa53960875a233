// SPDX-License-Identifier: Apache-2.0
#include "sim/drawing/dxf_reader.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace armmon::sim::drawing {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kJoin = 1e-6;  // m: ends of pieces this close meet

struct Group {
  int code;
  std::string value;
  int line;  // of the code, from 1
};

// Metres per unit of $INSUNITS 1..21 (AutoCAD's table; 0 is unitless).
double insunits_metres(int code) {
  static const double table[] = {0,       0.0254, 0.3048,  1609.344,       1e-3,     1e-2,      1,   1e3,
                                 2.54e-8, 2.54e-5, 0.9144, 1e-10,          1e-9,     1e-6,      0.1, 10,
                                 100,     1e9,     1.495978707e11, 9.4607304725808e15, 3.0856775814914e16, 1200.0 / 3937};
  return code >= 1 && code <= 21 ? table[code] : 0;
}
const char* insunits_name(int code) {
  static const char* names[] = {"unitless", "in", "ft", "mi", "mm", "cm", "m", "km", "microinch", "mil", "yd",
                                "angstrom", "nm", "um", "dm", "dam", "hm", "Gm", "AU", "light year", "parsec",
                                "US survey ft"};
  return code >= 0 && code <= 21 ? names[code] : "?";
}

struct Entity {
  std::string type;
  int line = 0;
  std::vector<Group> groups;
  std::string place() const {
    std::string handle;
    for (const Group& g : groups)
      if (g.code == 5) handle = g.value;
    return type + (handle.empty() ? "" : " (handle " + handle + ")") + " at line " + std::to_string(line);
  }
};

struct Piece {  // drawing units, XY
  std::vector<Point> points;
  bool closed = false;
  std::string place;
};

class DxfReader {
 public:
  DxfReader(const std::string& text, std::string file, double tolerance)
      : text_(text), file_(std::move(file)), tolerance_m_(tolerance) {}

  DxfOutlines read() {
    if (text_.rfind("AutoCAD Binary DXF", 0) == 0) fail("", "a binary DXF (save it as ASCII DXF)");
    split();
    std::vector<Entity> entities;
    int insunits = -1;
    for (std::size_t i = 0; i < groups_.size(); ++i) {
      if (groups_[i].code != 0 || groups_[i].value != "SECTION") continue;
      if (i + 1 >= groups_.size() || groups_[i + 1].code != 2) fail(at(groups_[i]), "a SECTION without its name");
      const std::string name = groups_[i + 1].value;
      std::size_t j = i + 2;
      for (; j < groups_.size() && !(groups_[j].code == 0 && groups_[j].value == "ENDSEC"); ++j) {
        if (name == "HEADER" && groups_[j].code == 9 && groups_[j].value == "$INSUNITS") {
          if (j + 1 >= groups_.size() || groups_[j + 1].code != 70) fail(at(groups_[j]), "$INSUNITS without its value");
          insunits = static_cast<int>(integer(groups_[j + 1], "$INSUNITS"));
        }
        if (name == "ENTITIES" && groups_[j].code == 0) {
          entities.push_back({groups_[j].value, groups_[j].line, {}});
        } else if (name == "ENTITIES" && !entities.empty()) {
          entities.back().groups.push_back(groups_[j]);
        }
      }
      i = j;
    }
    set_units(insunits);
    for (std::size_t i = 0; i < entities.size(); ++i) {
      const Entity& e = entities[i];
      if (e.type == "LINE") line(e);
      else if (e.type == "ARC") arc(e, false);
      else if (e.type == "CIRCLE") arc(e, true);
      else if (e.type == "LWPOLYLINE") lwpolyline(e);
      else if (e.type == "POLYLINE") i = polyline(entities, i);
    }
    chain();
    return std::move(result_);
  }

 private:
  [[noreturn]] void fail(const std::string& place, const std::string& problem) const {
    throw ShapeError(file_ + ": " + (place.empty() ? "" : place + ": ") + problem);
  }
  static std::string at(const Group& g) { return "line " + std::to_string(g.line); }

  // The text as (code, value) pairs, each on two lines.
  void split() {
    std::istringstream in(text_);
    std::string code_line, value_line;
    int line = 0;
    while (std::getline(in, code_line)) {
      ++line;
      const std::string code = trimmed(code_line);
      if (code.empty() && in.peek() == EOF) break;
      if (!std::getline(in, value_line)) fail("line " + std::to_string(line), "a group code without its value");
      char* end = nullptr;
      const long c = std::strtol(code.c_str(), &end, 10);
      if (code.empty() || *end != '\0')
        fail("line " + std::to_string(line), "'" + code.substr(0, 40) + "' is not a group code (is this an ASCII DXF?)");
      groups_.push_back({static_cast<int>(c), trimmed(value_line), line});
      ++line;
    }
    if (groups_.empty()) fail("", "empty: not a DXF file");
  }
  static std::string trimmed(const std::string& s) {
    std::size_t a = 0, b = s.size();
    while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
    while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
    return s.substr(a, b - a);
  }
  double number(const Group& g, const std::string& what) const {
    char* end = nullptr;
    const double v = std::strtod(g.value.c_str(), &end);
    if (g.value.empty() || *end != '\0' || !std::isfinite(v))
      fail(at(g), what + " (group " + std::to_string(g.code) + "): '" + g.value.substr(0, 40) + "' is not a finite number");
    return v;
  }
  long integer(const Group& g, const std::string& what) const {
    char* end = nullptr;
    const long v = std::strtol(g.value.c_str(), &end, 10);
    if (g.value.empty() || *end != '\0')
      fail(at(g), what + " (group " + std::to_string(g.code) + "): '" + g.value.substr(0, 40) + "' is not an integer");
    return v;
  }

  void set_units(int insunits) {
    if (insunits <= 0) {
      unit_ = 1e-3;
      result_.units = insunits < 0 ? "mm (no $INSUNITS: assumed)" : "mm ($INSUNITS 0, unitless: assumed)";
    } else {
      unit_ = insunits_metres(insunits);
      if (!(unit_ > 0)) fail("HEADER", "unknown units: $INSUNITS " + std::to_string(insunits) + " (known: 0 to 21)");
      result_.units = std::string(insunits_name(insunits)) + " ($INSUNITS " + std::to_string(insunits) + ")";
    }
    tolerance_ = tolerance_m_ / unit_;
  }

  // +1, or -1 when the entity's extrusion is -z (its OCS x axis is the world's -x); throws when it leaves the plane.
  double mirror(const Entity& e) const {
    double ex = 0, ey = 0, ez = 1;
    for (const Group& g : e.groups) {
      if (g.code == 210) ex = number(g, "extrusion x");
      if (g.code == 220) ey = number(g, "extrusion y");
      if (g.code == 230) ez = number(g, "extrusion z");
    }
    if (std::abs(ex) > 1e-9 || std::abs(ey) > 1e-9 || ez == 0)
      fail(e.place(), "not drawn in the XY plane (extrusion " + std::to_string(ex) + ", " + std::to_string(ey) + ", " +
                          std::to_string(ez) + ")");
    return ez < 0 ? -1 : 1;
  }
  double value(const Entity& e, int code, const std::string& what, bool required = true, double otherwise = 0) const {
    for (const Group& g : e.groups)
      if (g.code == code) return number(g, what);
    if (required) fail(e.place(), "no " + what + " (group " + std::to_string(code) + ")");
    return otherwise;
  }

  void add(Piece piece, double sign) {
    total_ += piece.points.size();
    if (total_ > kMaxFlattenedPoints)
      fail(piece.place, "over " + std::to_string(kMaxFlattenedPoints) + " points at this tolerance (a section takes 512)");
    for (Point& p : piece.points) p.x() *= sign;
    if (piece.points.size() >= 2) pieces_.push_back(std::move(piece));
  }

  void line(const Entity& e) {
    Piece p{{{value(e, 10, "start x"), value(e, 20, "start y")}, {value(e, 11, "end x"), value(e, 21, "end y")}}, false,
            e.place()};
    add(std::move(p), 1);  // LINE is in world coordinates
  }

  void arc(const Entity& e, bool full) {
    const double sign = mirror(e);
    const Point c{value(e, 10, "centre x"), value(e, 20, "centre y")};
    const double r = value(e, 40, "radius");
    if (!(r > 0)) fail(e.place(), "its radius must be positive");
    Piece p{{}, full, e.place()};
    if (full) {
      const int n = std::max(4, arc_chords(r, 2 * kPi, tolerance_));
      for (int k = 0; k < n; ++k) p.points.emplace_back(c.x() + r * std::cos(2 * kPi * k / n), c.y() + r * std::sin(2 * kPi * k / n));
    } else {
      const double a0 = value(e, 50, "start angle") * kPi / 180, a1 = value(e, 51, "end angle") * kPi / 180;
      double sweep = std::fmod(a1 - a0, 2 * kPi);
      if (sweep <= 0) sweep += 2 * kPi;  // counter-clockwise from start to end
      p.points.emplace_back(c.x() + r * std::cos(a0), c.y() + r * std::sin(a0));
      flatten_ellipse_arc(c, r, r, 0, a0, sweep, tolerance_, &p.points);
      p.points.emplace_back(c.x() + r * std::cos(a0 + sweep), c.y() + r * std::sin(a0 + sweep));
    }
    add(std::move(p), sign);
  }

  // A polyline's segment from a to b with bulge tan(included angle / 4), positive counter-clockwise: its interior
  // points, then b.
  void segment(const Point& a, const Point& b, double bulge, std::vector<Point>* out) const {
    if (bulge != 0 && (b - a).norm() > 0) {
      const double chord = (b - a).norm();
      const double angle = 4 * std::atan(bulge);
      const Point left = Point(-(b - a).y(), (b - a).x()) / chord;
      const Point centre = (a + b) / 2 + left * (chord / 2) * (1 - bulge * bulge) / (2 * bulge);
      const double r = (a - centre).norm();
      const double start = std::atan2(a.y() - centre.y(), a.x() - centre.x());
      flatten_ellipse_arc(centre, r, r, 0, start, angle, tolerance_, out);
    }
    out->push_back(b);
  }
  void vertices_piece(std::vector<std::pair<Point, double>> v, bool closed, const std::string& place, double sign) {
    if (v.empty()) return;
    Piece p{{v[0].first}, closed, place};
    for (std::size_t i = 0; i + 1 < v.size(); ++i) segment(v[i].first, v[i + 1].first, v[i].second, &p.points);
    if (closed && v.size() > 1) {
      segment(v.back().first, v.front().first, v.back().second, &p.points);
      p.points.pop_back();  // the first point again
    }
    add(std::move(p), sign);
  }

  void lwpolyline(const Entity& e) {
    const double sign = mirror(e);
    std::vector<std::pair<Point, double>> v;  // vertex, bulge to the next
    bool closed = false;
    for (const Group& g : e.groups) {
      if (g.code == 70) closed = integer(g, "flags") & 1;
      if (g.code == 10) v.push_back({{number(g, "vertex x"), 0}, 0});
      if (g.code == 20 && !v.empty()) v.back().first.y() = number(g, "vertex y");
      if (g.code == 42 && !v.empty()) v.back().second = number(g, "bulge");
    }
    vertices_piece(std::move(v), closed, e.place(), sign);
  }

  // POLYLINE at i, its VERTEXes, up to SEQEND; returns the index of the last entity it used.
  std::size_t polyline(const std::vector<Entity>& entities, std::size_t i) {
    const Entity& e = entities[i];
    long flags = 0;
    for (const Group& g : e.groups)
      if (g.code == 70) flags = integer(g, "flags");
    if (flags & (16 | 64)) fail(e.place(), "a polygon mesh or polyface, not an outline");
    const double sign = (flags & 8) ? 1 : mirror(e);  // a 3-D polyline's vertices are in world coordinates
    std::vector<std::pair<Point, double>> v;
    std::size_t j = i + 1;
    for (; j < entities.size() && entities[j].type == "VERTEX"; ++j) {
      const Entity& vertex = entities[j];
      long vflags = 0;
      for (const Group& g : vertex.groups)
        if (g.code == 70) vflags = integer(g, "vertex flags");
      if (vflags & 16) continue;  // a spline's control point: the fitted vertices (flag 8) are the curve
      v.push_back({{value(vertex, 10, "vertex x"), value(vertex, 20, "vertex y")}, value(vertex, 42, "bulge", false, 0)});
    }
    if (j >= entities.size() || entities[j].type != "SEQEND") fail(e.place(), "its vertices do not end with SEQEND");
    vertices_piece(std::move(v), flags & 1, e.place(), sign);
    return j;
  }

  // Closed pieces are outlines; open ones are joined end to end where they meet, a chain that comes back to its
  // start is one more.
  void chain() {
    const double join = kJoin / unit_;
    std::vector<const Piece*> open;
    for (const Piece& p : pieces_) {
      if (p.closed) result_.closed.push_back(outline(p.points, p.place));
      else open.push_back(&p);
    }
    std::vector<bool> used(open.size(), false);
    for (std::size_t s = 0; s < open.size(); ++s) {
      if (used[s]) continue;
      std::vector<Point> points = open[s]->points;
      std::vector<std::size_t> members{s};
      used[s] = true;
      bool closed = (points.back() - points.front()).norm() <= join && points.size() > 2;
      while (!closed) {
        bool extended = false;
        for (std::size_t k = 0; k < open.size() && !extended; ++k) {
          if (used[k]) continue;
          const auto& q = open[k]->points;
          const bool forward = (q.front() - points.back()).norm() <= join;
          const bool backward = !forward && (q.back() - points.back()).norm() <= join;
          if (!forward && !backward) continue;
          if (forward) points.insert(points.end(), q.begin() + 1, q.end());
          else points.insert(points.end(), q.rbegin() + 1, q.rend());
          used[k] = true;
          members.push_back(k);
          extended = true;
        }
        if (!extended) break;
        closed = (points.back() - points.front()).norm() <= join;
      }
      if (!closed) {
        for (std::size_t k : members) used[k] = false;
        used[s] = true;  // this seed leads nowhere closed; its partners may still close from another seed
        ++result_.open_pieces;
        continue;
      }
      points.pop_back();  // the start again
      std::string place = members.size() == 1 ? open[s]->place
                                              : std::to_string(members.size()) + " pieces chained from " + open[s]->place;
      result_.closed.push_back(outline(points, place));
    }
  }
  Outline outline(const std::vector<Point>& points, const std::string& place) const {
    Outline o{{}, place};
    for (const Point& p : points) o.points.push_back(p * unit_);
    return o;
  }

  const std::string& text_;
  std::string file_;
  double tolerance_m_;
  double tolerance_ = 0;  // drawing units
  double unit_ = 1e-3;    // m per drawing unit
  std::vector<Group> groups_;
  std::vector<Piece> pieces_;
  std::size_t total_ = 0;  // points of every piece so far (the cap)
  DxfOutlines result_;
};

}  // namespace

DxfOutlines read_dxf(const std::string& text, const std::string& file, double tolerance) {
  return DxfReader(text, file, tolerance).read();
}

}  // namespace armmon::sim::drawing

// SPDX-License-Identifier: Apache-2.0
#include "sim/contact/peg_hole_contact.h"

#include <algorithm>
#include <cmath>

namespace armmon::sim::contact {
namespace {

constexpr int kChunk = 16;
// Between two samples whose normals differ by more than ~14°, the chord crosses an edge: refine there.
constexpr double kEdgeCosine = 0.97;
// Normals within ~18° are one face of the patch (for the reduction's "one point per distinct normal").
constexpr double kSameNormalCosine = 0.95;
// m: what the temporal culling's bounds keep in hand against rounding (far below any distance that matters).
constexpr double kBoundSlack = 1e-12;
// m: an edge crossing's kink is bracketed to this (rounding, not physics: far below any distance that matters).
constexpr double kKinkBracket = 1e-9;

struct End {
  Vec3 at, normal;
  double phi;
};

// A chord that crosses a convex edge of the other body inside it is an edge pressing an edge: the two faces' plane
// distances, max(phi_a, phi_b) along the chord, meet at a kink, the chord's deepest point. Moving the other body by
// u changes that kink's depth by (lambda n_a + (1 - lambda) n_b) . u, the combination n_c of the faces' normals
// perpendicular to the chord (lambda from their slopes along it): n_c / |n_c| is the edges' common normal and
// depth / |n_c| their separation along it. Reporting instead the nearer face's normal at the kink (whichever face
// wins by rounding) gives a normal up to half the edge's angle off, which flips between the two faces from step
// to step; two such contacts on opposite sides of a peg (a leaning peg across both flanks of a rim) then read as a
// squeeze between nearly opposite walls, and the solver's impulses grow without resolving it (issue #11's round
// trial 7). Brackets the kink (regula falsi on the faces' planes, bisection when one end sticks), from ends a on
// the first face and b on the second; false when the crossing is not such a kink (a third face, a re-entrant
// edge, not penetrating): the caller keeps the point's own distance and normal then.
template <class Query>
bool edge_kink(End a, End b, const Query& query, int* queries, End* out) {
  const Vec3 chord = b.at - a.at;
  const double length = chord.norm();
  if (!(length > 0)) return false;
  const Vec3 d = chord / length;
  const Vec3 n_a = a.normal, n_b = b.normal;
  if (!(n_a.dot(d) < 0 && n_b.dot(d) > 0)) return false;  // a re-entrant edge: the ends are the deepest
  int stuck = 0;  // +: a kept its place that many times in a row, -: b
  for (int k = 0; k < 64 && (b.at - a.at).norm() > kKinkBracket; ++k) {
    const double span = (b.at - a.at).norm();
    const double da = a.normal.dot(d), db = b.normal.dot(d);
    double s = 0.5 * span;
    if (std::abs(stuck) < 2 && da < 0 && db > 0) {
      const double t = (b.phi - a.phi - db * span) / (da - db);
      if (t > 0 && t < span) s = t;
    }
    End x{a.at + s * d, Vec3::Zero(), 0};
    x.phi = query(x.at, &x.normal, nullptr);
    ++*queries;
    const double ca = x.normal.dot(n_a), cb = x.normal.dot(n_b);
    if (ca <= kEdgeCosine && cb <= kEdgeCosine) return false;  // a third face between
    if (ca >= cb) {
      a = x;
      stuck = stuck < 0 ? stuck - 1 : -1;
    } else {
      b = x;
      stuck = stuck > 0 ? stuck + 1 : 1;
    }
  }
  const double da = a.normal.dot(d), db = b.normal.dot(d);
  if (!(da < 0 && db > 0)) return false;
  const double depth = std::max(a.phi, b.phi);
  if (!(depth < 0)) return false;
  const double lambda = db / (db - da);
  const Vec3 n_c = lambda * a.normal + (1 - lambda) * b.normal;
  const double n = n_c.norm();
  if (!(n > 0)) return false;
  out->at = 0.5 * (a.at + b.at);
  out->normal = n_c / n;
  out->phi = depth / n;
  return true;
}

}  // namespace

PegHoleContact::PegHoleContact(std::shared_ptr<const HoleDistance> hole, const Section& peg_section,
                               double peg_length, double peg_tip_chamfer, const ContactSettings& settings)
    : PegHoleContact(std::move(hole), peg_section, peg_length, peg_tip_chamfer, PegPins{}, settings) {}

PegHoleContact::PegHoleContact(std::shared_ptr<const HoleDistance> hole, const Section& peg_section,
                               double peg_length, double peg_tip_chamfer, const PegPins& pins,
                               const ContactSettings& settings)
    : PegHoleContact(std::move(hole), peg_section, peg_length, peg_tip_chamfer, pins, PegThread{}, settings) {}

PegHoleContact::PegHoleContact(std::shared_ptr<const HoleDistance> hole, const Section& peg_section,
                               double peg_length, double peg_tip_chamfer, const PegPins& pins,
                               const PegThread& thread, const ContactSettings& settings)
    : hole_(std::move(hole)), peg_(peg_section, peg_length, peg_tip_chamfer, pins, thread), settings_(settings) {
  if (!(settings.sample_spacing > 0)) throw ShapeError("contact: sample_spacing must be positive");
  if (!(settings.threshold >= 0)) throw ShapeError("contact: threshold must not be negative");
  if (!(settings.straight_spacing >= settings.sample_spacing))
    throw ShapeError("contact: straight_spacing must be at least sample_spacing");
  PegSamples peg =
      thread.threaded()
          ? sample_threaded_peg(thread, settings.sample_spacing, settings.straight_spacing)
          : sample_peg(peg_section, peg_length, peg_tip_chamfer, settings.sample_spacing, settings.straight_spacing, pins);
  build_side(&peg_side_, peg.points_P, peg.chains);
  std::vector<Vec3> block;
  std::vector<Chain> block_chains;
  for (const EdgeChain& e : hole_->convex_edges(settings.sample_spacing, settings.straight_spacing)) {
    const int begin = static_cast<int>(block.size());
    block.insert(block.end(), e.points_K.begin(), e.points_K.end());
    block_chains.push_back({begin, static_cast<int>(block.size()), e.closed});
  }
  build_side(&block_side_, block, block_chains);
  extruded_ = dynamic_cast<const ExtrudedHole*>(hole_.get());
  if (extruded_) {
    peg_side_.split = Side::Split::kHole;
    peg_side_.split_chords = extruded_->outline().convex();
    peg_side_.height_ref = extruded_->depth();
  }
  if (peg_.plain()) {
    block_side_.split = Side::Split::kPeg;
    block_side_.split_chords = peg_.outline().convex();
    block_side_.height_ref = peg_.length();
  }
  const int np = static_cast<int>(peg_side_.points.size()), nb = static_cast<int>(block_side_.points.size());
  // Persistent ids: peg samples, then chords refined on the peg, then the block's samples, then its chords.
  peg_side_.id_base = 0;
  peg_side_.refine_base = np;
  block_side_.id_base = 2 * np;
  block_side_.refine_base = 2 * np + nb;
  candidates_.reserve(2 * static_cast<std::size_t>(np + nb) + 8);
  group_.reserve(candidates_.capacity());
  depth_.reserve(candidates_.capacity());
  chosen_before_.reserve(candidates_.capacity());
  position_.reserve(candidates_.capacity());
  members_.reserve(candidates_.capacity());
  remaining_.reserve(candidates_.capacity());
  id_chosen_.assign(2 * static_cast<std::size_t>(np + nb), 0);
}

void PegHoleContact::build_side(Side* side, const std::vector<Vec3>& points, const std::vector<Chain>& chains) {
  side->points = points;
  const std::size_t n = points.size();
  side->stamp.assign(n, 0);
  side->phi.assign(n, 0);
  side->normal.assign(n, Vec3::Zero());
  side->at.assign(n, Vec3::Zero());
  for (const Chain& c : chains) {
    const int count = c.end - c.begin;
    if (count <= 0) continue;
    const int links = c.closed && count > 1 ? count : count - 1;  // chords
    for (int start = 0; start < std::max(links, 1); start += kChunk) {
      Chunk chunk;
      chunk.first = static_cast<int>(side->order.size());
      const int last = std::min(start + kChunk, std::max(links, 0));  // point offsets start..last inclusive
      for (int k = start; k <= last; ++k) side->order.push_back(c.begin + k % count);
      chunk.count = static_cast<int>(side->order.size()) - chunk.first;
      Vec3 lo = points[side->order[chunk.first]], hi = lo;
      for (int k = 0; k < chunk.count; ++k) {
        lo = lo.cwiseMin(points[side->order[chunk.first + k]]);
        hi = hi.cwiseMax(points[side->order[chunk.first + k]]);
      }
      chunk.centre = (lo + hi) / 2;
      for (int k = 0; k < chunk.count; ++k)
        chunk.radius = std::max(chunk.radius, (points[side->order[chunk.first + k]] - chunk.centre).norm());
      side->chunks.push_back(chunk);
    }
  }
  side->link.assign(side->order.size(), 0);
  for (const Chunk& chunk : side->chunks)
    for (int k = 1; k < chunk.count; ++k)
      side->link[chunk.first + k] =
          (points[side->order[chunk.first + k]] - points[side->order[chunk.first + k - 1]]).norm();
  side->bound.assign(n, -INFINITY);
  side->chunk_bound.assign(side->chunks.size(), -INFINITY);
  if (n > 0) {
    Vec3 lo = points[0], hi = lo;
    for (const Vec3& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    side->centre = (lo + hi) / 2;
    for (const Vec3& p : points) {
      side->extent = std::max(side->extent, (p - side->centre).norm());
      side->extent_flat = std::max(side->extent_flat, (p - side->centre).head<2>().norm());
      side->extent_height = std::max(side->extent_height, std::abs(p.z() - side->centre.z()));
    }
  }
  side->flat.assign(n, 0);
  side->flat_normal.assign(n, Vec2::Zero());
  side->flat_bound.assign(n, -INFINITY);
  side->height_bound.assign(n, -INFINITY);
  side->chord_flat.assign(side->order.size(), -INFINITY);
  side->chunk_flat.assign(side->chunks.size(), -INFINITY);
  side->chunk_height.assign(side->chunks.size(), -INFINITY);
}

double PegHoleContact::split_lower(const Side& side, double flat_bound, double height_bound) {
  const double flat = flat_bound - side.travel_flat, height = height_bound - side.travel_height;
  switch (side.split) {
    case Side::Split::kPeg:
      return std::max(flat, height);
    case Side::Split::kHole:
      return std::min(flat, height);
    case Side::Split::kNone:
      break;
  }
  return -INFINITY;
}

template <class Query, class Emit>
void PegHoleContact::sweep(Side& side, const Eigen::Isometry3d& X_other_self, const Query& query, const Emit& emit) {
  const double reach = settings_.threshold;
  // How far any point of this side can have moved in the other body's frame since the last step: its bounding
  // sphere's centre's displacement plus the rotation's change (Frobenius norm, above the spectral) times its radius.
  if (side.moved_before) {
    const Vec3 shift = X_other_self * side.centre - side.last * side.centre;
    const Eigen::Matrix3d turn = X_other_self.linear() - side.last.linear();
    side.travel += shift.norm() + turn.norm() * side.extent;
    // The same split into the other's xy and z: the rows of the rotation's change, their columns acting on a
    // point's own xy (at most extent_flat from the centre) and z (extent_height) apart.
    side.travel_flat += shift.head<2>().norm() + turn.topLeftCorner<2, 2>().norm() * side.extent_flat +
                        turn.topRightCorner<2, 1>().norm() * side.extent_height;
    side.travel_height += std::abs(shift.z()) + turn.bottomLeftCorner<1, 2>().norm() * side.extent_flat +
                          std::abs(turn(2, 2)) * side.extent_height;
  }
  side.last = X_other_self;
  side.moved_before = true;
  if (!settings_.temporal_culling) {
    std::fill(side.bound.begin(), side.bound.end(), -INFINITY);
    std::fill(side.chunk_bound.begin(), side.chunk_bound.end(), -INFINITY);
    std::fill(side.flat_bound.begin(), side.flat_bound.end(), -INFINITY);
    std::fill(side.height_bound.begin(), side.height_bound.end(), -INFINITY);
    std::fill(side.chord_flat.begin(), side.chord_flat.end(), -INFINITY);
    std::fill(side.chunk_flat.begin(), side.chunk_flat.end(), -INFINITY);
    std::fill(side.chunk_height.begin(), side.chunk_height.end(), -INFINITY);
  }
  const double travel = side.travel;
  const bool split = side.split != Side::Split::kNone;
  // The height part of a split side's bound at a point of the other's frame (Side::Split).
  auto height = [&](const Vec3& at) {
    return side.split == Side::Split::kPeg ? std::max(at.z(), -side.height_ref - at.z()) : at.z() + side.height_ref;
  };
  // A lower bound on a point's distance this step (its distance if evaluated).
  auto lower = [&](int i) {
    if (side.stamp[i] == stamp_) return side.phi[i];
    const double b = side.bound[i] - travel;
    return split ? std::max(b, split_lower(side, side.flat_bound[i], side.height_bound[i])) : b;
  };
  auto evaluate = [&](int i) {
    side.stamp[i] = stamp_;
    side.at[i] = X_other_self * side.points[i];
    FlatPart flat;
    side.phi[i] = query(side.at[i], &side.normal[i], split ? &flat : nullptr);
    side.bound[i] = side.phi[i] + travel;
    if (split) {
      side.flat[i] = flat.value;
      side.flat_normal[i] = flat.normal;
      side.flat_bound[i] = flat.value + side.travel_flat;
      side.height_bound[i] = height(side.at[i]) + side.travel_height;
    }
    ++queries_;
    if (side.phi[i] < reach) emit(side.id_base + i, side.at[i], side.phi[i], side.normal[i]);
  };
  // kPeg on a convex peg: a chord's flat bound from its two ends, both evaluated this step. The outline's signed
  // distance is convex, so above both ends' tangent lines along the chord's xy.
  const bool tangents = side.split == Side::Split::kPeg && side.split_chords;
  auto bound_chord = [&](int entry, int h, int i) {
    const double fa = side.flat[h], fb = side.flat[i];
    const Vec2 ab = side.at[i].head<2>() - side.at[h].head<2>();
    const double length = ab.norm();
    double least = std::min(fa, fb);
    if (length > 0) {
      const Vec2 e = ab / length;
      const double sa = side.flat_normal[h].dot(e), sb = side.flat_normal[i].dot(e);
      // max(fa + sa t, fb - sb (length - t)) over t in [0, length]: least at an end or where the lines cross.
      least = std::min(std::max(fa, fb - sb * length), std::max(fa + sa * length, fb));
      if (sa != sb) {
        const double t = (fb - sb * length - fa) / (sa - sb);
        if (t > 0 && t < length) least = std::min(least, fa + sa * t);
      }
    }
    side.chord_flat[entry] = least + side.travel_flat;
  };
  // A chord's split bounds (flat, height; Side::Split), from its ends' and what the chord itself keeps: 1-Lipschitz,
  // no point of it lies below (a + b - L) / 2; kHole, the depth inside a convex outline is concave and the height
  // linear along the chord, so their least values are at the ends; kPeg, the tangent lines' bound.
  auto chord_split = [&](int entry, int h, int i, double* flat, double* height) {
    const double half = 0.5 * side.link[entry];
    if (side.split == Side::Split::kHole) {
      *flat = side.split_chords ? std::min(side.flat_bound[h], side.flat_bound[i])
                                : 0.5 * (side.flat_bound[h] + side.flat_bound[i]) - half;
      *height = std::min(side.height_bound[h], side.height_bound[i]);
      return;
    }
    *flat = 0.5 * (side.flat_bound[h] + side.flat_bound[i]) - half;
    if (tangents) *flat = std::max(*flat, side.chord_flat[entry]);
    *height = 0.5 * (side.height_bound[h] + side.height_bound[i]) - half;
  };
  if (settings_.verify_bounds) {
    // What the culling below may rely on, against the distances (the stamps are from earlier steps: lower() is
    // the bound). A bound may exceed the distance by rounding only.
    auto check = [&](double bound, double phi) {
      ++bound_checks_;
      if (bound > phi + kBoundSlack) ++bound_violations_;
    };
    for (std::size_t c = 0; c < side.chunks.size(); ++c) {
      const Chunk& chunk = side.chunks[c];
      const double chunk_split = split ? split_lower(side, side.chunk_flat[c], side.chunk_height[c]) : -INFINITY;
      check(side.chunk_bound[c] - travel - chunk.radius, query(X_other_self * chunk.centre, nullptr, nullptr) - chunk.radius);
      for (int k = 0; k < chunk.count; ++k) {
        const int i = side.order[chunk.first + k];
        const double phi_i = query(X_other_self * side.points[i], nullptr, nullptr);
        check(lower(i), phi_i);
        check(chunk_split, phi_i);
        if (k == 0) continue;
        const int h = side.order[chunk.first + k - 1];
        double flat = -INFINITY, height = -INFINITY;
        if (split) chord_split(chunk.first + k, h, i, &flat, &height);
        const double chord = std::max(0.5 * (lower(h) + lower(i) - side.link[chunk.first + k]), split_lower(side, flat, height));
        for (int j = 1; j < 16; ++j) {
          const Vec3 x = X_other_self * (side.points[h] + (side.points[i] - side.points[h]) * (j / 16.0));
          const double phi_x = query(x, nullptr, nullptr);
          check(chord, phi_x);
          check(chunk_split, phi_x);
        }
      }
    }
  }
  for (std::size_t c = 0; c < side.chunks.size(); ++c) {
    const Chunk& chunk = side.chunks[c];
    // 1-Lipschitz distances: a sphere whose centre is farther than its radius from the other body is clear. Known
    // clear from an earlier step's query and the travel since, it costs no query.
    if (side.chunk_bound[c] - travel > chunk.radius + reach + kBoundSlack) continue;
    // Every point and chord of the run known out of reach by its split bounds: nothing to do (chunk_flat's notes).
    if (split && split_lower(side, side.chunk_flat[c], side.chunk_height[c]) > reach + kBoundSlack) continue;
    ++queries_;
    const double centre_distance = query(X_other_self * chunk.centre, nullptr, nullptr);
    side.chunk_bound[c] = centre_distance + travel;
    if (centre_distance > chunk.radius + reach) continue;
    for (int k = 0; k < chunk.count; ++k) {
      const int i = side.order[chunk.first + k];
      // A point known to be out of reach is left unevaluated (it could not be reported).
      if (side.stamp[i] != stamp_ && lower(i) < reach + kBoundSlack) evaluate(i);
      if (k == 0) continue;
      // The chord from the previous point: where the normal turns, the planes of the two faces cross along it;
      // that crossing is the chord's deepest point against a convex edge (against a re-entrant one the ends are).
      // A crossing whose normal is a third one (a chord across both rims of a chamfer) splits the chord, twice at
      // most; the deepest crossing is kept. No point of a chord of length L between ends at distances a and b
      // lies nearer than (a + b - L) / 2 (1-Lipschitz): a chord clear by that bound is not refined.
      const int h = side.order[chunk.first + k - 1];
      const int entry = chunk.first + k;
      bool clear = lower(h) + lower(i) - side.link[entry] > 2 * (reach + kBoundSlack);
      if (!clear && split) {
        double flat, height;
        chord_split(entry, h, i, &flat, &height);
        clear = split_lower(side, flat, height) > reach + kBoundSlack;
      }
      if (clear) {
        if (tangents && side.stamp[h] == stamp_ && side.stamp[i] == stamp_) bound_chord(entry, h, i);
        continue;
      }
      if (side.stamp[h] != stamp_) evaluate(h);  // out of reach: never reported here, only its normal is wanted
      if (side.stamp[i] != stamp_) evaluate(i);
      if (tangents) bound_chord(entry, h, i);
      if (side.normal[h].dot(side.normal[i]) > kEdgeCosine) continue;
      if (std::min(side.phi[h], side.phi[i]) > reach + (side.at[i] - side.at[h]).norm()) continue;
      struct Piece {
        End a, b;
        int depth;
      };
      Piece stack[4];
      int top = 0;
      stack[top++] = {{side.at[h], side.normal[h], side.phi[h]}, {side.at[i], side.normal[i], side.phi[i]}, 0};
      End best{Vec3::Zero(), Vec3::Zero(), INFINITY};
      End best_a = best, best_b = best;  // the piece the deepest crossing came from
      while (top > 0) {
        const Piece piece = stack[--top];
        const Vec3 chord = piece.b.at - piece.a.at;
        const double length = chord.norm();
        if (!(length > 0)) continue;
        const Vec3 d = chord / length;
        const double da = piece.a.normal.dot(d), db = piece.b.normal.dot(d);
        if (std::abs(da - db) < 1e-9) continue;
        const double s = (piece.b.phi - piece.a.phi - db * length) / (da - db);
        if (!(s > 0 && s < length)) continue;
        End x{piece.a.at + s * d, Vec3::Zero(), 0};
        x.phi = query(x.at, &x.normal, nullptr);
        ++queries_;
        if (x.phi < best.phi) {
          best = x;
          best_a = piece.a;
          best_b = piece.b;
        }
        if (piece.depth < 2 && x.normal.dot(piece.a.normal) <= kEdgeCosine && x.normal.dot(piece.b.normal) <= kEdgeCosine &&
            top + 2 <= 4) {
          stack[top++] = {piece.a, x, piece.depth + 1};
          stack[top++] = {x, piece.b, piece.depth + 1};
        }
      }
      // Penetrating on one of its piece's two faces: an edge against an edge (edge_kink).
      if (best.phi < 0 && (best.normal.dot(best_a.normal) > kEdgeCosine || best.normal.dot(best_b.normal) > kEdgeCosine)) {
        End kink;
        if (edge_kink(best_a, best_b, query, &queries_, &kink)) best = kink;
      }
      if (best.phi < reach) emit(side.refine_base + h, best.at, best.phi, best.normal);
    }
    if (split) {
      // The run's split bounds: the least of its points' and chords'.
      double flat = INFINITY, height = INFINITY;
      for (int k = 0; k < chunk.count; ++k) {
        const int i = side.order[chunk.first + k];
        flat = std::min(flat, side.flat_bound[i]);
        height = std::min(height, side.height_bound[i]);
        if (k == 0) continue;
        double chord_flat, chord_height;
        chord_split(chunk.first + k, side.order[chunk.first + k - 1], i, &chord_flat, &chord_height);
        flat = std::min(flat, chord_flat);
        height = std::min(height, chord_height);
      }
      side.chunk_flat[c] = flat;
      side.chunk_height[c] = height;
    }
  }
}

int PegHoleContact::collide(const Eigen::Isometry3d& X_KP, ContactSet* out) {
  candidates_.clear();
  queries_ = 0;
  if (++stamp_ == 0) {  // wrapped: forget every stamp
    std::fill(peg_side_.stamp.begin(), peg_side_.stamp.end(), 0);
    std::fill(block_side_.stamp.begin(), block_side_.stamp.end(), 0);
    stamp_ = 1;
  }
  const HoleDistance& hole = *hole_;
  // The peg's samples in K against the block.
  const ExtrudedHole* extruded = extruded_;
  sweep(
      peg_side_, X_KP,
      [&](const Vec3& p_K, Vec3* n_K, FlatPart* flat) {
        if (!flat) return hole.distance(p_K, n_K);
        OutlineDistance d2;
        const double phi = extruded->distance(p_K, n_K, &d2);
        flat->value = -d2.distance;  // the depth inside the hole's outline
        return phi;
      },
      [&](int id, const Vec3& p_K, double phi, const Vec3& n_K) {
        ContactPoint c;
        c.id = id;
        c.on_peg_K = p_K;
        c.on_block_K = p_K - phi * n_K;
        c.normal_K = n_K;
        c.distance = phi;
        candidates_.push_back(c);
      });
  // The block's edges in P against the peg.
  const Eigen::Isometry3d X_PK = X_KP.inverse();
  const Eigen::Matrix3d& R_KP = X_KP.linear();
  sweep(
      block_side_, X_PK,
      [&](const Vec3& p_P, Vec3* n_P, FlatPart* flat) {
        if (!flat) return peg_.distance(p_P, n_P);
        OutlineDistance d2;
        const double phi = peg_.distance(p_P, n_P, &d2);
        flat->value = d2.distance;
        flat->normal = d2.normal;
        return phi;
      },
      [&](int id, const Vec3& p_P, double phi, const Vec3& n_P) {
        ContactPoint c;
        c.id = id;
        const Vec3 n_K = R_KP * n_P;
        c.on_block_K = X_KP * p_P;
        c.on_peg_K = c.on_block_K - phi * n_K;
        c.normal_K = -n_K;
        c.distance = phi;
        candidates_.push_back(c);
      });
  return reduce(out);
}

void PegHoleContact::remember_chosen(const std::array<int, kMaxContactPoints * kMaxManifolds>& ids, int count) {
  for (int k = 0; k < previous_count_; ++k) id_chosen_[previous_ids_[k]] = 0;
  previous_ids_ = ids;
  previous_count_ = count;
  for (int k = 0; k < previous_count_; ++k) id_chosen_[previous_ids_[k]] = 1;
}

int PegHoleContact::reduce(ContactSet* out) {
  const int n = static_cast<int>(candidates_.size());
  out->manifolds = 0;
  if (n == 0) {
    remember_chosen({}, 0);
    return 0;
  }
  const double keep = settings_.hysteresis;
  // Per candidate, once: chosen last step, its depth for the ordering, its position for the spread.
  chosen_before_.resize(n);
  depth_.resize(n);
  position_.resize(n);
  for (int i = 0; i < n; ++i) {
    chosen_before_[i] = id_chosen_[candidates_[i].id];
    depth_[i] = candidates_[i].distance - (chosen_before_[i] ? keep : 0);
    position_[i] = 0.5 * (candidates_[i].on_peg_K + candidates_[i].on_block_K);
  }
  auto depth = [&](int i) { return depth_[i]; };
  // Group by normal, deepest first: each group's first member (its deepest) stands for its normal. The candidates
  // not yet in a group, in index order (ties go to the lower index).
  group_.assign(n, -1);
  remaining_.resize(n);
  for (int i = 0; i < n; ++i) remaining_[i] = i;
  int left = n;
  std::array<int, kMaxManifolds> leader{};
  int groups = 0;
  while (left > 0) {
    int best = remaining_[0];
    for (int r = 1; r < left; ++r)
      if (depth(remaining_[r]) < depth(best)) best = remaining_[r];
    // Join the first group with this normal, else found one, else (all groups taken) join the nearest normal.
    int g = -1;
    double nearest = -2;
    int nearest_group = 0;
    for (int k = 0; k < groups && g < 0; ++k) {
      const double c = candidates_[leader[k]].normal_K.dot(candidates_[best].normal_K);
      if (c > kSameNormalCosine) g = k;
      if (c > nearest) {
        nearest = c;
        nearest_group = k;
      }
    }
    if (g < 0 && groups < kMaxManifolds) {
      g = groups++;
      leader[g] = best;
    }
    if (g < 0) g = nearest_group;
    group_[best] = g;
    // Everyone else with this group's normal joins now (the leader is the deepest of them); the rest stay.
    const Vec3& normal = candidates_[leader[g]].normal_K;
    int kept = 0;
    for (int r = 0; r < left; ++r) {
      const int i = remaining_[r];
      if (i == best) continue;
      if (normal.dot(candidates_[i].normal_K) > kSameNormalCosine) {
        group_[i] = g;
      } else {
        remaining_[kept++] = i;
      }
    }
    left = kept;
  }
  auto position = [&](int i) -> const Vec3& { return position_[i]; };
  int total = 0;
  int previous = 0;
  std::array<int, kMaxContactPoints * kMaxManifolds> chosen_ids{};
  // Each group's members in index order (a counting sort), so the spread passes below visit only their own.
  std::array<int, kMaxManifolds + 1> begin{};
  for (int i = 0; i < n; ++i) ++begin[group_[i] + 1];
  for (int g = 0; g < groups; ++g) begin[g + 1] += begin[g];
  members_.resize(n);
  {
    std::array<int, kMaxManifolds> fill{};
    for (int i = 0; i < n; ++i) members_[begin[group_[i]] + fill[group_[i]]++] = i;
  }
  for (int g = 0; g < groups; ++g) {
    std::array<int, kMaxContactPoints> chosen{};
    int count = 0;
    chosen[count++] = leader[g];
    auto taken = [&](int i) { return i == chosen[0] || (count > 1 && i == chosen[1]) || (count > 2 && i == chosen[2]); };
    // Spread over the patch: the farthest point, the largest triangle, the largest quadrilateral.
    while (count < kMaxContactPoints) {
      int best = -1;
      double best_score = 1e-12;  // m or m^2 / mm: a point that adds no span is not worth a constraint
      // What depends only on the points chosen so far, once per pass.
      const Vec3 a = position(chosen[0]);
      const Vec3 b = count >= 2 ? position(chosen[1]) : a, c = count >= 3 ? position(chosen[2]) : a;
      const Vec3 ab = b - a, normal = ab.cross(c - a), bc = c - b, ca = a - c;
      for (int m = begin[g]; m < begin[g + 1]; ++m) {
        const int i = members_[m];
        if (taken(i)) continue;
        const Vec3& p = position(i);
        double score = 0;
        if (count == 1) {
          score = (p - a).norm();
        } else if (count == 2) {
          score = ab.cross(p - a).norm() / 1e-3;
        } else {
          // The area this point adds outside the triangle: the largest triangle it makes with one of its sides.
          const Vec3 e0 = ab.cross(p - a), e1 = bc.cross(p - b), e2 = ca.cross(p - c);
          if (!(e0.dot(normal) >= 0 && e1.dot(normal) >= 0 && e2.dot(normal) >= 0)) {  // inside it adds nothing
            score = std::max(score, e0.norm() / 1e-3);
            score = std::max(score, e1.norm() / 1e-3);
            score = std::max(score, e2.norm() / 1e-3);
          }
        }
        if (chosen_before_[i]) score *= 1.25;
        if (score > best_score) {
          best_score = score;
          best = i;
        }
      }
      if (best < 0) break;
      chosen[count++] = best;
    }
    for (int k = 0; k < count; ++k) {
      out->points[g][k] = candidates_[chosen[k]];
      chosen_ids[previous++] = candidates_[chosen[k]].id;
    }
    out->count[g] = count;
    total += count;
  }
  out->manifolds = groups;
  remember_chosen(chosen_ids, previous);
  return total;
}

}  // namespace armmon::sim::contact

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
    x.phi = query(x.at, &x.normal);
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
    for (const Vec3& p : points) side->extent = std::max(side->extent, (p - side->centre).norm());
  }
}

template <class Query, class Emit>
void PegHoleContact::sweep(Side& side, const Eigen::Isometry3d& X_other_self, const Query& query, const Emit& emit) {
  const double reach = settings_.threshold;
  // How far any point of this side can have moved in the other body's frame since the last step: its bounding
  // sphere's centre's displacement plus the rotation's change (Frobenius norm, above the spectral) times its radius.
  if (side.moved_before) {
    side.travel += (X_other_self * side.centre - side.last * side.centre).norm() +
                   (X_other_self.linear() - side.last.linear()).norm() * side.extent;
  }
  side.last = X_other_self;
  side.moved_before = true;
  if (!settings_.temporal_culling) {
    std::fill(side.bound.begin(), side.bound.end(), -INFINITY);
    std::fill(side.chunk_bound.begin(), side.chunk_bound.end(), -INFINITY);
  }
  const double travel = side.travel;
  // A lower bound on a point's distance this step (its distance if evaluated).
  auto lower = [&](int i) { return side.stamp[i] == stamp_ ? side.phi[i] : side.bound[i] - travel; };
  auto evaluate = [&](int i) {
    side.stamp[i] = stamp_;
    side.at[i] = X_other_self * side.points[i];
    side.phi[i] = query(side.at[i], &side.normal[i]);
    side.bound[i] = side.phi[i] + travel;
    ++queries_;
    if (side.phi[i] < reach) emit(side.id_base + i, side.at[i], side.phi[i], side.normal[i]);
  };
  for (std::size_t c = 0; c < side.chunks.size(); ++c) {
    const Chunk& chunk = side.chunks[c];
    // 1-Lipschitz distances: a sphere whose centre is farther than its radius from the other body is clear. Known
    // clear from an earlier step's query and the travel since, it costs no query.
    if (side.chunk_bound[c] - travel > chunk.radius + reach + kBoundSlack) continue;
    ++queries_;
    const double centre_distance = query(X_other_self * chunk.centre, nullptr);
    side.chunk_bound[c] = centre_distance + travel;
    if (centre_distance > chunk.radius + reach) continue;
    for (int k = 0; k < chunk.count; ++k) {
      const int i = side.order[chunk.first + k];
      // A point known to be out of reach is left unevaluated (it could not be reported).
      if (side.stamp[i] != stamp_ && side.bound[i] - travel < reach + kBoundSlack) evaluate(i);
      if (k == 0) continue;
      // The chord from the previous point: where the normal turns, the planes of the two faces cross along it;
      // that crossing is the chord's deepest point against a convex edge (against a re-entrant one the ends are).
      // A crossing whose normal is a third one (a chord across both rims of a chamfer) splits the chord, twice at
      // most; the deepest crossing is kept. No point of a chord of length L between ends at distances a and b
      // lies nearer than (a + b - L) / 2 (1-Lipschitz): a chord clear by that bound is not refined.
      const int h = side.order[chunk.first + k - 1];
      if (lower(h) + lower(i) - side.link[chunk.first + k] > 2 * (reach + kBoundSlack)) continue;
      if (side.stamp[h] != stamp_) evaluate(h);  // out of reach: never reported here, only its normal is wanted
      if (side.stamp[i] != stamp_) evaluate(i);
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
        x.phi = query(x.at, &x.normal);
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
  sweep(
      peg_side_, X_KP, [&](const Vec3& p_K, Vec3* n_K) { return hole.distance(p_K, n_K); },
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
      block_side_, X_PK, [&](const Vec3& p_P, Vec3* n_P) { return peg_.distance(p_P, n_P); },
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

bool PegHoleContact::was_chosen(int id) const {
  for (int k = 0; k < previous_count_; ++k)
    if (previous_ids_[k] == id) return true;
  return false;
}

int PegHoleContact::reduce(ContactSet* out) {
  const int n = static_cast<int>(candidates_.size());
  out->manifolds = 0;
  if (n == 0) {
    previous_count_ = 0;
    return 0;
  }
  const double keep = settings_.hysteresis;
  // Per candidate, once: chosen last step, its depth for the ordering, its position for the spread.
  chosen_before_.resize(n);
  depth_.resize(n);
  position_.resize(n);
  for (int i = 0; i < n; ++i) {
    chosen_before_[i] = was_chosen(candidates_[i].id);
    depth_[i] = candidates_[i].distance - (chosen_before_[i] ? keep : 0);
    position_[i] = 0.5 * (candidates_[i].on_peg_K + candidates_[i].on_block_K);
  }
  auto depth = [&](int i) { return depth_[i]; };
  // Group by normal, deepest first: each group's first member (its deepest) stands for its normal.
  group_.assign(n, -1);
  std::array<int, kMaxManifolds> leader{};
  int groups = 0;
  for (;;) {
    int best = -1;
    for (int i = 0; i < n; ++i)
      if (group_[i] < 0 && (best < 0 || depth(i) < depth(best))) best = i;
    if (best < 0) break;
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
    // Everyone else with this group's normal joins now (the leader is the deepest of them).
    for (int i = 0; i < n; ++i)
      if (group_[i] < 0 && candidates_[leader[g]].normal_K.dot(candidates_[i].normal_K) > kSameNormalCosine) group_[i] = g;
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
    auto taken = [&](int i) {
      for (int k = 0; k < count; ++k)
        if (chosen[k] == i) return true;
      return false;
    };
    // Spread over the patch: the farthest point, the largest triangle, the largest quadrilateral.
    while (count < kMaxContactPoints) {
      int best = -1;
      double best_score = 1e-12;  // m or m^2 / mm: a point that adds no span is not worth a constraint
      // What depends only on the points chosen so far, once per pass.
      const Vec3 a = position(chosen[0]);
      const Vec3 b = count >= 2 ? position(chosen[1]) : a, c = count >= 3 ? position(chosen[2]) : a;
      const Vec3 ab = b - a, normal = ab.cross(c - a);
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
          const double s0 = (b - a).cross(p - a).dot(normal), s1 = (c - b).cross(p - b).dot(normal),
                       s2 = (a - c).cross(p - c).dot(normal);
          if (!(s0 >= 0 && s1 >= 0 && s2 >= 0)) {  // inside the triangle it adds nothing
            for (int k = 0; k < 3; ++k) {
              const Vec3 u = position(chosen[k]), v = position(chosen[(k + 1) % 3]);
              score = std::max(score, (v - u).cross(p - u).norm() / 1e-3);
            }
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
  previous_ids_ = chosen_ids;
  previous_count_ = previous;
  return total;
}

}  // namespace armmon::sim::contact

// SPDX-License-Identifier: Apache-2.0
// The narrow phase for a peg against a block with a hole, free of Bullet: the peg's edge chains tested against the
// block's exact distance, the block's convex edge chains against the peg's exact distance, the contacts reduced to
// a manifold's few points with persistent ids. SI units (m). Frames: K the block's, P the peg's (see
// sim/collision_geometry.h); contacts come out in K.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "sim/contact/extruded_hole.h"
#include "sim/contact/hole_distance.h"
#include "sim/contact/peg_distance.h"
#include "sim/contact/peg_samples.h"

namespace armmon::sim::contact {

struct ContactSettings {
  /// m: samples along every edge, of the peg and of the block, at most this far apart (see peg_samples.h).
  double sample_spacing = 1.0e-3;
  /// m: the same along straight edges, where only their crossings with the other body's edges lie between samples
  /// (found by the chord refinement, see peg_samples.h).
  double straight_spacing = 10.0e-3;
  /// m: points closer than this are reported (speculative, so the solver stops an approach before it
  /// penetrates); an absolute distance, no larger than the tightest clearance (design §4), per engine, not global.
  double threshold = 1.0e-5;
  /// m: the reduction keeps a point chosen last step while it is within this of its group's deepest (so a patch's
  /// points persist); the deepest penetration can be missed by at most this much for a step.
  double hysteresis = 1.0e-6;
  /// Skip a point or a run whose distance at an earlier step, less how far it can have moved since, keeps it out
  /// of reach (the distances are 1-Lipschitz): the same contacts with fewer queries. Off: every step starts afresh
  /// (tests compare the two).
  bool temporal_culling = true;
  /// Tests only: before each sweep, check every bound the culling may use this step against the distances it
  /// bounds (every point, 16 points along every chord), counting the checks and the bounds found above
  /// (bound_violations()). Costs a query per point and 16 per chord; off in the cell.
  bool verify_bounds = false;
};

/// One contact: the block's surface point, the peg's, the normal out of the block towards the peg.
struct ContactPoint {
  int id = 0;           ///< persistent: the same sample gives the same id from step to step
  Vec3 on_peg_K = Vec3::Zero();
  Vec3 on_block_K = Vec3::Zero();
  Vec3 normal_K = Vec3::UnitZ();  ///< unit, out of the block
  double distance = 0;            ///< m, negative when penetrating; on_peg = on_block + normal * distance
};

/// Bullet's persistent manifold holds four points; the engine fills one manifold per face the peg touches (a
/// group of contacts with one normal), up to kMaxManifolds: a peg wedged in a corner on the bottom touches three.
inline constexpr int kMaxContactPoints = 4;
inline constexpr int kMaxManifolds = 4;

/// The reduced contacts: manifold k holds points[k][0 .. count[k]).
struct ContactSet {
  std::array<std::array<ContactPoint, kMaxContactPoints>, kMaxManifolds> points;
  std::array<int, kMaxManifolds> count{};
  int manifolds = 0;
  int total() const {
    int n = 0;
    for (int k = 0; k < manifolds; ++k) n += count[k];
    return n;
  }
};

class PegHoleContact {
 public:
  /// The peg's section, length and 45° tip chamfer (m) as the peg's shape has them; the hole's distance.
  PegHoleContact(std::shared_ptr<const HoleDistance> hole, const Section& peg_section, double peg_length,
                 double peg_tip_chamfer, const ContactSettings& settings);
  /// The same with a bayonet's pins on the peg (peg_pins.h).
  PegHoleContact(std::shared_ptr<const HoleDistance> hole, const Section& peg_section, double peg_length,
                 double peg_tip_chamfer, const PegPins& pins, const ContactSettings& settings);
  /// The same with a screw thread on the peg (threaded_peg.h: its distance and samples replace the body's).
  PegHoleContact(std::shared_ptr<const HoleDistance> hole, const Section& peg_section, double peg_length,
                 double peg_tip_chamfer, const PegPins& pins, const PegThread& thread,
                 const ContactSettings& settings);

  /// The contacts for the peg at X_KP, grouped by normal (a candidate joins the first group, deepest first, whose
  /// normal is within ~18° of its own; beyond kMaxManifolds groups, the nearest) and each group reduced to at most
  /// kMaxContactPoints: its deepest point, then the points that span its patch most (farthest, then the largest
  /// triangle, then the largest quadrilateral). A point chosen last step is kept while it is within settings().hysteresis
  /// of its group's deepest and counts a quarter more in the spread, so a patch's points (and their warm-started
  /// impulses) persist instead of hopping between equally deep samples. Returns the number of points.
  /// Allocation-free; deterministic (ties go to the lower index).
  int collide(const Eigen::Isometry3d& X_KP, ContactSet* out);

  /// Unreduced candidates found by the last collide() (diagnostics, benchmarks).
  int candidates() const { return static_cast<int>(candidates_.size()); }
  /// Distance queries made by the last collide() (diagnostics, benchmarks).
  int queries() const { return queries_; }
  /// With settings().verify_bounds: the bounds checked and those found above the distance, over every collide().
  long bound_checks() const { return bound_checks_; }
  long bound_violations() const { return bound_violations_; }
  const PegDistance& peg() const { return peg_; }
  const HoleDistance& hole() const { return *hole_; }
  const ContactSettings& settings() const { return settings_; }
  int peg_samples() const { return static_cast<int>(peg_side_.points.size()); }
  int block_samples() const { return static_cast<int>(block_side_.points.size()); }
  PegHoleContact(const PegHoleContact&) = delete;
  PegHoleContact& operator=(const PegHoleContact&) = delete;

 private:
  // A run of at most kChunk + 1 consecutive points of one chain (overlapping the next run by one point, so every
  // chord lies inside some run's bounding sphere), culled as a whole when the sphere is clear of the other body.
  struct Chunk {
    int first = 0, count = 0;  // into the side's order
    Vec3 centre = Vec3::Zero();
    double radius = 0;
  };
  struct Side {
    std::vector<Vec3> points;  // in this side's own frame (P for the peg's samples, K for the block's)
    std::vector<int> order;    // chunks' point indices
    std::vector<Chunk> chunks;
    // Per point, this step: evaluated at stamp, distance, normal and position in the other body's frame.
    std::vector<std::uint32_t> stamp;
    std::vector<double> phi;
    std::vector<Vec3> normal, at;
    std::vector<double> link;  // per entry of order: the chord's length from the previous entry (own frame)
    // Temporal culling (distances are 1-Lipschitz): `travel` bounds how far any of this side's points has moved in
    // the other body's frame since the first step; a point's distance now is at least bound - travel, where bound
    // is its distance when last evaluated plus the travel then (likewise a chunk's centre, in Chunk::bound).
    std::vector<double> bound;
    std::vector<double> chunk_bound;
    Vec3 centre = Vec3::Zero();  // the side's bounding sphere, own frame
    double extent = 0;
    Eigen::Isometry3d last = Eigen::Isometry3d::Identity();
    bool moved_before = false;
    double travel = 0;
    int id_base = 0, refine_base = 0;
    // Split bounds, sharper where the other body is an extrusion along its z: a point's distance is bounded below
    // by a flat part, from the other's 2-D outline at its xy (moving with `travel_flat`, how far any point has moved
    // in the other's xy), and a height part, from its z (moving with `travel_height`); see split_lower(). kPeg: the
    // other is a plain peg, inside its outline's prism: distance >= max(outline distance, height above the tip or
    // below the back). kHole: the other is an extruded hole, its material outside the outline or under the bottom:
    // distance >= min(depth inside the outline, height above the bottom). A chord's from its ends' (1-Lipschitz;
    // sharper for a convex outline, whose signed distance is convex: sweep's chord_split).
    enum class Split { kNone, kPeg, kHole };
    Split split = Split::kNone;
    bool split_chords = false;
    double height_ref = 0;  // kPeg: the peg's length; kHole: the hole's depth
    std::vector<double> flat, flat_bound, height_bound;  // per point: this step's flat part; the bounds + travel
    std::vector<Vec2> flat_normal;                       // per point: this step's 2-D gradient of the flat part
    std::vector<double> chord_flat;  // per entry of order, kPeg on a convex peg: the chord's tangent bound + travel
    // Per chunk: the least of its points' and chords' split bounds, a bound for every one of them (the least of
    // each part bounds both the smaller and the larger of the two parts' combinations).
    std::vector<double> chunk_flat, chunk_height;
    double extent_flat = 0, extent_height = 0;  // the largest |xy| and |z| of a point from centre, own frame
    double travel_flat = 0, travel_height = 0;
  };
  // The flat part of a point's distance for a split side (Split's notes), from the query.
  struct FlatPart {
    double value = 0;
    Vec2 normal = Vec2::Zero();
  };
  static void build_side(Side* side, const std::vector<Vec3>& points, const std::vector<Chain>& chains);
  static double split_lower(const Side& side, double flat_bound, double height_bound);
  template <class Query, class Emit>
  void sweep(Side& side, const Eigen::Isometry3d& X_other_self, const Query& query, const Emit& emit);
  int reduce(ContactSet* out);
  // Last step's chosen ids, flagged in id_chosen_.
  void remember_chosen(const std::array<int, kMaxContactPoints * kMaxManifolds>& ids, int count);

  std::shared_ptr<const HoleDistance> hole_;
  const ExtrudedHole* extruded_ = nullptr;  // hole_ when it is an extrusion (the peg side's split bounds)
  PegDistance peg_;
  ContactSettings settings_;
  Side peg_side_, block_side_;
  std::vector<ContactPoint> candidates_;  // reserved at construction: no allocation per step
  std::array<int, kMaxContactPoints * kMaxManifolds> previous_ids_{};  // last step's points, for the hysteresis
  int previous_count_ = 0;
  std::vector<int> group_;  // per candidate: its normal group (reserved)
  std::vector<double> depth_;  // per candidate: its distance, less the hysteresis if chosen last step (reserved)
  std::vector<char> chosen_before_;  // per candidate: chosen last step (reserved)
  std::vector<Vec3> position_;  // per candidate: the midpoint of its two surface points (reserved)
  std::vector<int> members_;    // the candidates' indices by group, each group's in index order (reserved)
  std::vector<int> remaining_;  // the grouping's candidates not yet in a group, in index order (reserved)
  std::vector<char> id_chosen_;  // per persistent id: chosen last step (previous_ids_ as flags)
  std::uint32_t stamp_ = 0;
  int queries_ = 0;
  long bound_checks_ = 0, bound_violations_ = 0;
};

}  // namespace armmon::sim::contact

// SPDX-License-Identifier: Apache-2.0
#include "daemon/cli/fidelity_command.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>

#include "daemon/cli/command_line.h"
#include "sim/fidelity/sweeps.h"
#include "sim/fidelity/whitney.h"

namespace armmon::daemon {

const char* kFidelityUsage =
    "usage: armmon fidelity --sweep NAME [--contact NAME] [--quick] [--step MS] [--split-impulse on|off] [--out FILE]\n"
    "  Whitney's quasi-static peg-in-hole conditions against the contact model (docs/fidelity.md): descents of a\n"
    "  round peg on a compliant support in a bare Bullet world, one JSON record per point, each with the theory's\n"
    "  prediction beside what the simulation did. Deterministic: the same command writes the same records.\n"
    "  --sweep NAME    chamfer (crossing against the lateral error), two-point (the depth where two-point contact\n"
    "                  begins, against the tilt), wedge (wedging against the tilt, clearance and friction) or jam\n"
    "                  (a constant wrench on a peg in two-point contact against the jamming boundary)\n"
    "  --contact NAME  the block's collision model: hull, exact or both                  [both]\n"
    "  --quick         the quick subset only (the tests' points, far from the boundary)\n"
    "  --step MS       the physics step in ms, at most 2                                 [0.25]\n"
    "  --split-impulse on|off  Bullet's split impulse (the cell's: on); off, penetration feeds back into velocity,\n"
    "                  so a contact stores an elastic force (a squeeze can hold a wedge)          [on]\n"
    "  --out FILE      where the records go                                              [standard output]\n"
    "  A line per point on standard error: the prediction, what happened, and whether they agree.";

namespace {

using sim::fidelity::RigResult;
using sim::fidelity::SweepPoint;

// The theory's value (m) at the tilt measured when two-point contact began, in mm; 0 without two-point contact.
double at_tilt(const RigResult& r, double value) { return r.two_point ? value * 1e3 : 0; }

std::string record(const SweepPoint& p, sim::ContactBackend backend, const RigResult& r) {
  const double d = p.rig.peg_diameter, D = d + 2 * p.rig.clearance;
  const bool seen = sim::fidelity::observed(p, r);
  char text[2048];
  std::snprintf(
      text, sizeof text,
      "{\"sweep\": \"%s\", \"series\": \"%s\", \"contact\": \"%s\", \"d_mm\": %.6g, \"D_mm\": %.6g, "
      "\"clearance_ratio\": %.6g, \"hole_chamfer_mm\": %.6g, \"peg_chamfer_mm\": %.6g, \"friction\": %.6g, "
      "\"compliance_centre_mm\": %.6g, \"lateral_mm\": %.6g, \"tilt_rad\": %.6g, \"ratio\": %.6g, \"bound\": %.6g, "
      "\"separation_mm\": %.6g, \"predicted\": %s, \"observed\": %s, \"agrees\": %s, \"quick\": %s, "
      "\"step_ms\": %.6g, \"split_impulse\": %s, \"outcome\": \"%s\", \"final_depth_mm\": %.6g, \"max_depth_mm\": %.6g, \"final_tilt_rad\": %.6g, "
      "\"final_force_N\": %.6g, \"peak_force_N\": %.6g, \"two_point\": %s, \"two_point_depth_mm\": %.6g, \"two_point_tilt_rad\": %.6g, "
      "\"two_point_separation_mm\": %.6g, \"two_point_force_N\": %.6g, \"theory_separation_at_tilt_mm\": %.6g, "
      "\"theory_depth_at_tilt_mm\": %.6g, \"deepest_um\": %.6g, \"sim_s\": %.6g}",
      to_string(p.sweep), p.series.c_str(), sim::to_string(backend), d * 1e3, D * 1e3,
      sim::fidelity::clearance_ratio(d, D), p.rig.hole_chamfer * 1e3, p.rig.peg_tip_chamfer * 1e3, p.rig.friction,
      p.rig.compliance_centre * 1e3, p.start.lateral * 1e3, p.start.tilt, p.ratio,
      p.sweep == sim::fidelity::Sweep::wedge || p.sweep == sim::fidelity::Sweep::jam ? p.bound : p.bound * 1e3, p.separation * 1e3,
      p.predicted ? "true" : "false", seen ? "true" : "false", seen == p.predicted ? "true" : "false",
      p.quick ? "true" : "false", p.rig.physics_step * 1e3, p.rig.split_impulse ? "true" : "false", to_string(r.outcome), r.final_depth * 1e3, r.max_depth * 1e3, r.final_tilt,
      r.final_force, r.peak_force, r.two_point ? "true" : "false", r.two_point_depth * 1e3, r.two_point_tilt,
      r.two_point_separation * 1e3, r.two_point_force, at_tilt(r, sim::fidelity::two_point_separation(d, D, r.two_point_tilt)),
      at_tilt(r, sim::fidelity::two_point_tip_depth(d, D, p.rig.hole_chamfer, p.rig.peg_tip_chamfer, r.two_point_tilt)),
      r.deepest_penetration * 1e6, r.time);
  std::string out = text;
  if (p.sweep == sim::fidelity::Sweep::jam) {  // the applied wrench, normalised, and the boundary at its F_x / F_z
    char more[256];
    std::snprintf(more, sizeof more, ", \"fx_over_fz\": %.6g, \"m_over_rfz\": %.6g, \"moved_mm\": %.6g}", p.fx_over_fz,
                  p.m_over_rfz, (r.final_depth - r.start_depth) * 1e3);
    out.pop_back();
    out += more;
  }
  return out;
}

}  // namespace

int run_fidelity(const std::vector<std::string>& args) {
  std::string sweep_name, out_path;
  bool quick = false, split_impulse = true;
  double step_ms = sim::fidelity::RigSettings{}.physics_step * 1e3;
  std::vector<sim::ContactBackend> backends = {sim::ContactBackend::hull, sim::ContactBackend::exact};
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      auto value = [&]() -> std::string {
        if (i + 1 >= args.size()) throw std::invalid_argument(args[i] + " needs a value");
        return args[++i];
      };
      if (args[i] == "--sweep") {
        sweep_name = value();
      } else if (args[i] == "--contact") {
        const std::string name = value();
        if (!sim::parse_contact_backends(name, &backends))
          throw std::invalid_argument("--contact: expected hull, exact or both, got '" + name + "'");
      } else if (args[i] == "--step") {
        const std::string v = value();
        char* end = nullptr;
        step_ms = std::strtod(v.c_str(), &end);
        if (end == v.c_str() || *end != '\0' || !(step_ms > 0 && step_ms <= 2))
          throw std::invalid_argument("--step: expected a number of ms in (0, 2], got '" + v + "'");
      } else if (args[i] == "--split-impulse") {
        const std::string v = value();
        if (v != "on" && v != "off") throw std::invalid_argument("--split-impulse: expected on or off, got '" + v + "'");
        split_impulse = v == "on";
      } else if (args[i] == "--quick") {
        quick = true;
      } else if (args[i] == "--out") {
        out_path = value();
      } else {
        throw std::invalid_argument("unknown argument " + args[i] +
                                    did_you_mean(args[i], {"--sweep", "--contact", "--quick", "--step", "--split-impulse", "--out"}));
      }
    }
    sim::fidelity::Sweep probe;
    if (sweep_name.empty()) throw std::invalid_argument("--sweep is required: chamfer, two-point, wedge or jam");
    if (!sim::fidelity::parse_sweep(sweep_name, &probe))
      throw std::invalid_argument("--sweep: expected chamfer, two-point, wedge or jam, got '" + sweep_name + "'");
  } catch (const std::invalid_argument& e) {
    return usage_error("fidelity", e.what());
  }
  sim::fidelity::Sweep sweep;
  sim::fidelity::parse_sweep(sweep_name, &sweep);
  std::ofstream file;
  if (!out_path.empty()) {
    file.open(out_path);
    if (!file) {
      std::fprintf(stderr, "armmon fidelity: cannot write %s\n", out_path.c_str());
      return 1;
    }
  }
  std::ostream& out = out_path.empty() ? std::cout : file;
  int disagreements = 0;
  for (const sim::ContactBackend backend : backends) {
    for (SweepPoint p : sim::fidelity::sweep_points(sweep, quick)) {
      p.rig.contact = backend;
      p.rig.split_impulse = split_impulse;
      p.rig.physics_step = step_ms * 1e-3;
      const RigResult r = sim::fidelity::run_descent(p.rig, p.start);
      const bool seen = sim::fidelity::observed(p, r);
      disagreements += seen != p.predicted;
      out << record(p, backend, r) << '\n' << std::flush;
      std::fprintf(stderr, "%-9s %-5s %-18s lateral %6.3f mm tilt %.4f rad: predicted %-5s observed %-5s %s (%s, depth %.2f mm%s)\n",
                   to_string(sweep), sim::to_string(backend), p.series.c_str(), p.start.lateral * 1e3, p.start.tilt,
                   p.predicted ? "yes" : "no", seen ? "yes" : "no", seen == p.predicted ? "agrees" : "DISAGREES",
                   to_string(r.outcome), r.max_depth * 1e3,
                   r.two_point ? (", two-point at " + std::to_string(r.two_point_depth * 1e3) + " mm").c_str() : "");
    }
  }
  std::fprintf(stderr, "%d point%s where the simulation and the theory disagree\n", disagreements,
               disagreements == 1 ? "" : "s");
  return 0;
}

}  // namespace armmon::daemon

// SPDX-License-Identifier: Apache-2.0
#include "daemon/view/view_trace.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "daemon/control/shape_syntax.h"
#include "daemon/control/trace.h"
#include "daemon/view/view_scene.h"
#include "sim/puma_arm.h"
#include "sim/puma_kinematics.h"
#include "sim/shape.h"
#include "sim/spatial.h"

namespace armmon::daemon::view {
namespace {

constexpr std::size_t kColumns = 44;  // trace_columns(): the last six (joint torques) are not drawn
enum Column : std::size_t { kTime = 0, kFx = 2, kMoved = 9, kTool = 15, kDepth = 21, kContacts = 25, kNormal = 27, kInMotion = 36 };

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

struct Command {
  double t = 0, end = -1;
  std::string text, reason;
};

struct Stage {  // a `# stage t=T NAME` line: the strategy's stage from T on ("" for `-`: none)
  double t = 0;
  std::string name;
};

class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path) {}

  [[noreturn]] void fail(const std::string& what, std::size_t line = 0) const {
    throw TraceError(path_ + (line ? ":" + std::to_string(line) : "") + ": " + what);
  }

  double number(const std::string& key) const {
    const std::string& text = value(key);
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || !std::isfinite(v)) fail("the header's '" + key + "' is not a number: '" + text + "'");
    return v;
  }

  const std::string& value(const std::string& key) const {
    const auto it = header_.find(key);
    if (it == header_.end()) fail("the header has no '" + key + "' line (not a whole armmon trace?)");
    return it->second;
  }

  void read(std::vector<double>& rows, std::vector<Command>& commands, std::vector<Stage>& stages) {
    std::ifstream in(path_);
    if (!in) fail(std::string("cannot open it: ") + std::strerror(errno));
    std::string line;
    std::size_t n = 0;
    bool columns_seen = false;
    while (std::getline(in, line)) {
      ++n;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (n == 1 && line.rfind("# armmon ", 0) != 0) {
        fail("not an armmon trace (its first line should start '# armmon', as armmon --trace writes it)", 1);
      }
      if (line.empty()) continue;
      if (line[0] == '#') {
        if (line.rfind("# command t=", 0) == 0) {
          Command c;
          char* end = nullptr;
          c.t = std::strtod(line.c_str() + 12, &end);
          c.text = trim(end);
          commands.push_back(c);
        } else if (line.rfind("# stage t=", 0) == 0) {
          Stage st;
          char* end = nullptr;
          st.t = std::strtod(line.c_str() + 10, &end);
          st.name = trim(end);
          if (st.name == "-") st.name.clear();
          stages.push_back(st);
        } else if (line.rfind("# end ", 0) == 0) {
          std::istringstream words(line.substr(6));
          double t = 0;
          std::string outcome;
          words >> t >> outcome;
          if (!commands.empty() && commands.back().end < 0) {
            commands.back().end = t;
            commands.back().reason = outcome;
          }
        } else if (const auto eq = line.find(" = "); eq != std::string::npos) {
          header_[trim(line.substr(1, eq - 1))] = trim(line.substr(eq + 3));
        }
        continue;
      }
      if (!columns_seen) {
        if (line != trace_columns()) fail("the column row is not armmon's (" + line.substr(0, 40) + "...)", n);
        columns_seen = true;
        continue;
      }
      const char* p = line.c_str();
      std::size_t fields = 0;
      double row[kColumns];
      for (;;) {
        char* end = nullptr;
        const double v = std::strtod(p, &end);
        if (end == p || fields == kColumns) {
          fail("expected " + std::to_string(kColumns) + " comma-separated numbers, not '" + line.substr(0, 60) + "'", n);
        }
        row[fields++] = v;
        if (*end == '\0') break;
        if (*end != ',') fail("expected a comma after field " + std::to_string(fields) + ", not '" + line.substr(0, 60) + "'", n);
        p = end + 1;
      }
      if (fields != kColumns) {
        fail("expected " + std::to_string(kColumns) + " comma-separated numbers, got " + std::to_string(fields), n);
      }
      rows.insert(rows.end(), row, row + kColumns);
    }
    if (n == 0) fail("empty (not an armmon trace)");
    if (!columns_seen) fail("no column row (not a whole armmon trace?)");
    if (rows.empty()) fail("no rows: nothing to replay");
  }

 private:
  std::string path_;
  std::map<std::string, std::string> header_;
};

Pose pose_row_mm(const double* v) {  // x y z mm, rotation vector deg
  Vector6 o;
  for (int i = 0; i < 3; ++i) o[i] = v[i] * 1e-3;
  for (int i = 3; i < 6; ++i) o[i] = v[i] * M_PI / 180;
  return sim::pose_from_offset(o);
}

void put_list(std::string& out, const char* key, const std::vector<double>& v, bool first = false) {
  if (!first) out += ',';
  out += '"';
  out += key;
  out += "\":";
  put_numbers(out, v.data(), v.size());
}

}  // namespace

std::string replay_json(const std::string& path, std::size_t max_rows) {
  Reader reader(path);
  std::vector<double> rows;
  std::vector<Command> commands;
  std::vector<Stage> stages;
  reader.read(rows, commands, stages);

  SceneGeometry g;
  g.mode = "replay";
  const auto slash = path.find_last_of('/');
  g.title = slash == std::string::npos ? path : path.substr(slash + 1);
  g.timing = reader.value("timing");
  g.configuration = reader.value("arm_configuration");
  g.truth = true;  // a trace carries its truth columns: whoever has the file has the truth
  g.X_W0 = sim::PumaArmSettings{}.X_W0;
  g.gripper_length = reader.number("gripper_length_mm") * 1e-3;
  g.peg_length = reader.number("peg_length_mm") * 1e-3;
  g.peg_tip_chamfer = reader.number("peg_tip_chamfer_mm") * 1e-3;
  g.X_FT = Pose(Eigen::Translation3d(0, 0, g.gripper_length + g.peg_length));
  g.clearance = reader.number("clearance_mm") * 1e-3;
  g.hole_depth = reader.number("hole_depth_mm") * 1e-3;
  g.hole_chamfer = reader.number("hole_chamfer_mm") * 1e-3;
  try {
    g.hole_chamfer = reader.number("actual_hole_chamfer_mm") * 1e-3;
  } catch (const TraceError&) {
  }
  g.block_half_width = reader.number("block_half_width_mm") * 1e-3;
  g.block_height = reader.number("block_height_mm") * 1e-3;
  {
    std::istringstream top(reader.value("hole_top_W_mm"));
    double x = 0, y = 0, z = 0;
    if (!(top >> x >> y >> z)) reader.fail("the header's 'hole_top_W_mm' is not three numbers");
    g.X_WK = Pose(Eigen::Translation3d(x * 1e-3, y * 1e-3, z * 1e-3)) *
             Eigen::AngleAxisd(reader.number("hole_yaw_deg") * M_PI / 180, Eigen::Vector3d::UnitZ());
    g.nominal_top_z = z * 1e-3;
  }
  try {
    std::istringstream e(reader.value("vision_persistent_error"));
    double x = 0, y = 0, yaw = 0;
    std::string mm;
    if (e >> x >> mm >> y >> mm >> yaw) {
      g.X_WH_estimate = g.X_WK * Eigen::Translation3d(x * 1e-3, y * 1e-3, 0) *
                        Eigen::AngleAxisd(yaw * M_PI / 180, Eigen::Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
    }
  } catch (const TraceError&) {
  }
  try {
    set_outlines(g, sim::Section::make(parse_shape(reader.value("peg"))));
  } catch (const std::exception& e) {
    reader.fail(std::string("the header's peg: ") + e.what());
  }
  const auto config = sim::parse_configuration(g.configuration);
  if (!config) reader.fail("the header's arm_configuration is not three letters of l/r u/d n/f: " + g.configuration);

  const std::size_t n = rows.size() / kColumns;
  const std::size_t stride = n > max_rows ? (n + max_rows - 1) / max_rows : 1;
  std::vector<double> t, q, X, wrench, moved, depth, contacts, normal, in_motion;
  JointVector q_near = JointVector::Zero();
  bool have_q = false;
  const Pose X_W0_inv = g.X_W0.inverse(), X_TF = g.X_FT.inverse();
  for (std::size_t i = 0; i < n; ++i) {
    if (i % stride != 0 && i != n - 1) continue;
    const double* r = &rows[i * kColumns];
    const Pose X_WT = pose_row_mm(r + kTool);
    const sim::IkResult ik = have_q ? sim::puma_ik_near(X_W0_inv * X_WT * X_TF, *config, q_near)
                                    : sim::puma_ik(X_W0_inv * X_WT * X_TF, *config);
    if (ik.status != sim::IkStatus::unreachable) {
      q_near = ik.q;
      have_q = true;
    }
    t.push_back(r[kTime]);
    for (int j = 0; j < 6; ++j) q.push_back(q_near[j] * 180 / M_PI);
    for (int row = 0; row < 3; ++row) {
      for (int c = 0; c < 4; ++c) X.push_back(c == 3 ? X_WT(row, c) * 1e3 : X_WT(row, c));
    }
    wrench.insert(wrench.end(), r + kFx, r + kFx + 6);
    moved.insert(moved.end(), r + kMoved, r + kMoved + 6);
    depth.push_back(r[kDepth]);
    contacts.push_back(r[kContacts]);
    normal.insert(normal.end(), r + kNormal, r + kNormal + 3);
    in_motion.push_back(r[kInMotion]);
  }

  std::string out = "{\"type\":\"replay\",\"scene\":" + scene_json(g) + ",\"frames\":{";
  put_list(out, "t", t, true);
  put_list(out, "q", q);
  put_list(out, "X_WT", X);
  put_list(out, "wrench", wrench);
  put_list(out, "moved", moved);
  put_list(out, "depth", depth);
  put_list(out, "contacts", contacts);
  put_list(out, "normal", normal);
  put_list(out, "in_motion", in_motion);
  out += "},\"commands\":[";
  for (std::size_t i = 0; i < commands.size(); ++i) {
    if (i) out += ',';
    out += "{\"t\":";
    put_number(out, commands[i].t);
    out += ",\"end\":";
    put_number(out, commands[i].end);
    out += ",\"text\":";
    put_string(out, commands[i].text);
    out += ",\"reason\":";
    put_string(out, commands[i].reason);
    out += '}';
  }
  out += "],\"stages\":[";
  for (std::size_t i = 0; i < stages.size(); ++i) {
    if (i) out += ',';
    out += "{\"t\":";
    put_number(out, stages[i].t);
    out += ",\"name\":";
    put_string(out, stages[i].name);
    out += '}';
  }
  out += "]}";
  return out;
}

}  // namespace armmon::daemon::view

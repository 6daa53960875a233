// SPDX-License-Identifier: Apache-2.0
// Per-cycle traces to CSV in the paper's units (mm, degrees, N, N·mm, s). The header records the version, the
// seed and every setting, so a trace says how to reproduce itself. Records are kept in a buffer sized up front
// and written between commands, so the control cycle does no I/O and no allocation.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/control/completion.h"
#include "daemon/control/motion.h"
#include "daemon/control/val_controller.h"

namespace armmon::daemon {

struct RobotSettings;

struct TraceRecord {
  double time, sample_age;
  std::int64_t cycle;
  Vector6 sample_C, moved_C, tool_W, true_wrench_T;
  double depth, lateral, tilt, yaw;
  int contacts, in_motion, bottom;
  double penetration;
  Eigen::Vector3d normal_W;
  Vector6 joint_torques;  // N·m, the motors' in the last physics step (the servo arm's after saturation)
};

class TraceWriter {
 public:
  /// Opens path for writing (throws std::runtime_error naming it) and writes the header.
  TraceWriter(const std::string& path, const RobotSettings& settings, const sim::Cell& cell,
              const ValController& controller);
  ~TraceWriter();
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  /// One controller cycle. Allocation-free until the buffer is full (then it writes out first).
  void record(const sim::Cell& cell, const ValController& controller);
  /// Marks a command's start as a `# command t=T NAME key=value ...` comment line (the motion's describe(), in the
  /// paper's units), so plots can draw its thresholds. Called when the motion starts, outside the control cycle.
  void start_command(const sim::Cell& cell, const Motion& motion);
  /// Marks a command's end as a comment line, so plots can show it.
  void end_command(const Completion& completion);
  /// Marks a strategy's stage as a `# stage t=T NAME` comment line (`-`: none), so replays can show it.
  void stage(double time, std::string_view name);
  void flush();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* file_;
  std::vector<TraceRecord> buffer_;
};

/// The column names with units, comma separated, as in a trace's header row.
const char* trace_columns();
/// Every setting of the cell as `# key = value` lines.
std::string describe_settings(const RobotSettings& settings, const sim::Cell& cell, const ValController& controller);

}  // namespace armmon::daemon

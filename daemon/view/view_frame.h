// SPDX-License-Identifier: Apache-2.0
// One frame of the live view as JSON: poses and the wrench only (the geometry went once, view_scene.h), with the
// status line's words: the running command's text (its threshold, for the drawing), the stage, and the last
// completion's reason. Written on the io side from the observer's snapshot, never on the control thread.
#pragma once

#include <string>

#include "daemon/view/view_observer.h"

namespace armmon::daemon::view {

/// What the control loop says of its commands, asked off the cycle when ViewSample::command_generation moves.
struct CommandInfo {
  std::string command;  ///< the running motion's describe() ("mcomply gain=#(...) threshold=#(...) ..."), or ""
  std::string stage;    ///< its name (mcomply, moves, guarded-move, ...) or "idle"
  std::string reason;   ///< the last completion's outcome ("force", "reached", "protective-stop", ...), or ""
  std::string detail;   ///< and its sentence, if any
};

/// {"type":"frame", ...}; the truth's fields only with truth.
std::string frame_json(const ViewSample& s, const CommandInfo& info, bool truth);

}  // namespace armmon::daemon::view

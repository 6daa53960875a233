// SPDX-License-Identifier: Apache-2.0
#include "daemon/view/view_frame.h"

#include "daemon/view/view_scene.h"

namespace armmon::daemon::view {
namespace {

template <std::size_t N>
void put(std::string& out, const char* key, const std::array<double, N>& v) {
  out += ",\"";
  out += key;
  out += "\":";
  put_numbers(out, v.data(), N);
}

void put(std::string& out, const char* key, double v) {
  out += ",\"";
  out += key;
  out += "\":";
  put_number(out, v);
}

void put(std::string& out, const char* key, const std::string& v) {
  out += ",\"";
  out += key;
  out += "\":";
  put_string(out, v);
}

}  // namespace

std::string frame_json(const ViewSample& s, const CommandInfo& info, bool truth) {
  std::string out;
  out.reserve(1024);
  out += "{\"type\":\"frame\"";
  put(out, "t", s.time);
  put(out, "cycle", s.cycle);
  put(out, "in_motion", s.in_motion);
  put(out, "q", s.q_deg);
  put(out, "X_WT", s.X_WT);
  put(out, "X_WS", s.X_WS);
  put(out, "wrench", s.wrench_S);
  put(out, "moved", s.moved_C);
  put(out, "command", info.command);
  put(out, "stage", info.stage);
  put(out, "reason", info.reason);
  put(out, "detail", info.detail);
  if (truth) {
    put(out, "X_WT_peg", s.X_WT_peg);
    put(out, "depth", s.depth);
    put(out, "contacts", s.contacts);
    put(out, "normal", s.normal_W);
    put(out, "penetration", s.penetration);
  }
  out += '}';
  return out;
}

}  // namespace armmon::daemon::view

// SPDX-License-Identifier: Apache-2.0
#include "daemon/control/fault_injection.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace armmon::daemon {

namespace {
constexpr FaultInjection::Kind kKinds[] = {FaultInjection::Kind::dropout, FaultInjection::Kind::stuck,
                                           FaultInjection::Kind::spike, FaultInjection::Kind::nan,
                                           FaultInjection::Kind::overrun};
}  // namespace

const char* to_string(FaultInjection::Kind kind) noexcept {
  switch (kind) {
    case FaultInjection::Kind::none: return "none";
    case FaultInjection::Kind::dropout: return "dropout";
    case FaultInjection::Kind::stuck: return "stuck";
    case FaultInjection::Kind::spike: return "spike";
    case FaultInjection::Kind::nan: return "nan";
    case FaultInjection::Kind::overrun: return "overrun";
  }
  return "unknown";
}

FaultInjection parse_fault_injection(std::string_view text) {
  const std::string usage = "expected KIND@SECONDS, KIND one of dropout, stuck, spike, nan, overrun (e.g. dropout@1.5)";
  const auto at = text.find('@');
  if (at == std::string_view::npos) throw std::invalid_argument(usage + ", got '" + std::string(text) + "'");
  FaultInjection out;
  const std::string_view name = text.substr(0, at);
  bool known = false;
  for (FaultInjection::Kind k : kKinds) {
    if (name == to_string(k)) {
      out.kind = k;
      known = true;
    }
  }
  if (!known) throw std::invalid_argument(usage + ", got kind '" + std::string(name) + "'");
  const std::string seconds(text.substr(at + 1));
  char* end = nullptr;
  out.at = std::strtod(seconds.c_str(), &end);
  if (seconds.empty() || *end != '\0' || !std::isfinite(out.at) || out.at < 0) {
    throw std::invalid_argument(usage + ", got time '" + seconds + "' (seconds, finite and >= 0)");
  }
  return out;
}

sim::SensorFault sensor_fault(const FaultInjection& fault) noexcept {
  sim::SensorFault out;
  out.at = fault.at;
  switch (fault.kind) {
    case FaultInjection::Kind::dropout: out.kind = sim::SensorFaultKind::dropout; break;
    case FaultInjection::Kind::stuck: out.kind = sim::SensorFaultKind::stuck; break;
    case FaultInjection::Kind::spike: out.kind = sim::SensorFaultKind::spike; break;
    case FaultInjection::Kind::nan: out.kind = sim::SensorFaultKind::nan; break;
    case FaultInjection::Kind::overrun:
    case FaultInjection::Kind::none: out.kind = sim::SensorFaultKind::none; break;
  }
  return out;
}

std::string describe(const FaultInjection& fault) {
  if (fault.kind == FaultInjection::Kind::none) return "none";
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%g", fault.at);
  return std::string(to_string(fault.kind)) + "@" + seconds;
}

}  // namespace armmon::daemon

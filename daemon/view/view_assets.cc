// SPDX-License-Identifier: Apache-2.0
#include "daemon/view/view_assets.h"

namespace armmon::daemon::view {

const Asset* find_asset(std::string_view path) {
  if (path == "/") path = "/index.html";
  for (const Asset* a = kAssets; a->path; ++a) {
    if (path == a->path) return a;
  }
  return nullptr;
}

const char* content_type(std::string_view path) {
  auto ends = [&](std::string_view s) { return path.size() >= s.size() && path.substr(path.size() - s.size()) == s; };
  if (ends(".js")) return "text/javascript; charset=utf-8";
  if (ends(".json")) return "application/json";
  if (ends(".png")) return "image/png";
  return "text/html; charset=utf-8";
}

}  // namespace armmon::daemon::view

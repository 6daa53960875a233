// SPDX-License-Identifier: Apache-2.0
// The page's files, embedded at build time (CMakeLists.txt, embed.cmake): web/index.html, web/view.js and
// three.min.js (Debian's libjs-three), served as they are.
#pragma once

#include <cstddef>
#include <string_view>

namespace armmon::daemon::view {

struct Asset {
  const char* path;  ///< "/index.html", "/view.js", "/three.min.js"
  const char* data;
  std::size_t size;  ///< bytes
};

/// Every asset, ended by one whose path is null (generated).
extern const Asset kAssets[];

/// The asset served at path ("/" is /index.html), or nullptr.
const Asset* find_asset(std::string_view path);
/// Its Content-Type.
const char* content_type(std::string_view path);

}  // namespace armmon::daemon::view

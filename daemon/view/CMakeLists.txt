# SPDX-License-Identifier: Apache-2.0
# The browser's view (docs/view.md): an HTTP and WebSocket server on Boost.Beast (header-only, in Debian's
# libboost-dev) serving one page, the scene and its frames; trace replays. Knows control and sim, not Scheme.
# The page's files (web/) and three.js are embedded in the binary at build time, so the view works from the build
# tree, an install or a fresh clone alike.
file(GLOB ARMMON_VIEW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
set(ARMMON_THREE_JS /usr/share/javascript/three/three.min.js CACHE FILEPATH
    "three.js to embed in the view's page (Debian: apt-get install libjs-three)")
get_filename_component(ARMMON_THREE_DIR ${ARMMON_THREE_JS} DIRECTORY)
set(ARMMON_ORBIT_CONTROLS_JS ${ARMMON_THREE_DIR}/examples/js/controls/OrbitControls.js)
if(NOT EXISTS ${ARMMON_THREE_JS} OR NOT EXISTS ${ARMMON_ORBIT_CONTROLS_JS})
  message(FATAL_ERROR "the view needs three.js: ${ARMMON_THREE_JS} or its OrbitControls.js not found (Debian: apt-get install libjs-three; "
                      "or -DARMMON_THREE_JS=PATH)")
endif()
set(ARMMON_VIEW_WEB ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html ${CMAKE_CURRENT_SOURCE_DIR}/web/view.js
    ${ARMMON_ORBIT_CONTROLS_JS}
    ${ARMMON_THREE_JS})
set(ARMMON_VIEW_ASSETS ${CMAKE_CURRENT_BINARY_DIR}/generated/view_assets_data.cc)
add_custom_command(OUTPUT ${ARMMON_VIEW_ASSETS}
                   COMMAND ${CMAKE_COMMAND} -DOUT=${ARMMON_VIEW_ASSETS} "-DFILES=${ARMMON_VIEW_WEB}"
                           -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
                   DEPENDS ${ARMMON_VIEW_WEB} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake VERBATIM)
add_library(armmon_view OBJECT ${ARMMON_VIEW_SOURCES} ${ARMMON_VIEW_ASSETS})
add_library(armmon::view ALIAS armmon_view)
target_include_directories(armmon_view PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(armmon_view PUBLIC armmon::control)
find_package(Threads REQUIRED)
target_link_libraries(armmon_view PUBLIC Threads::Threads)
# The generated file is data, not code of ours: no warnings for it.
set_source_files_properties(${ARMMON_VIEW_ASSETS} PROPERTIES COMPILE_OPTIONS "-w")

# SPDX-License-Identifier: Apache-2.0
# The TCP server: sessions, the control token, telemetry, and each client's sandbox process (which runs Guile, so
# the server knows guile as well as control and protocol). Nothing of the command line.
file(GLOB ARMMON_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM ARMMON_SERVER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sandbox_worker.cc)
add_library(armmon_server OBJECT ${ARMMON_SERVER_SOURCES})
add_library(armmon::server ALIAS armmon_server)
target_include_directories(armmon_server PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(armmon_server PUBLIC armmon::guile armmon::control armmon::protocol PkgConfig::SECCOMP)
# The sandbox process's main, an OBJECT library of its own: the test build links a twin of it compiled with a
# deliberate hole in the allow-list (tests/wall), which armmon never contains.
add_library(armmon_sandbox_worker OBJECT sandbox_worker.cc)
add_library(armmon::sandbox_worker ALIAS armmon_sandbox_worker)
target_link_libraries(armmon_sandbox_worker PUBLIC armmon::server)

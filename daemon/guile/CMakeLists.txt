# SPDX-License-Identifier: Apache-2.0
# The Guile face: the primitive registry, the primitives (pose, robot, shapes), the bounded writer and the shell.
# Knows control; nothing of sockets or the command line.
file(GLOB ARMMON_GUILE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
# OBJECT: the primitives register themselves from static initialisers (see ../CMakeLists.txt).
add_library(armmon_guile OBJECT ${ARMMON_GUILE_SOURCES})
add_library(armmon::guile ALIAS armmon_guile)
target_include_directories(armmon_guile PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(armmon_guile PUBLIC armmon::control PkgConfig::GUILE)
target_compile_definitions(armmon_guile PRIVATE ARMMON_SCHEME_DIR="${ARMMON_SCHEME_DIR}"
                                                   ARMMON_SCHEME_COMPILED_DIR="${ARMMON_SCHEME_COMPILED_DIR}")

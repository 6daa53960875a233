# SPDX-License-Identifier: Apache-2.0
# The daemon in five rooms, each one library; no arrow runs up (design §1; checked by tools/check_layers.py):
#   control  the VAL II controller, the arm monitor (MCOMPLY), the control thread, traces; knows sim only
#   guile    the Scheme primitives and the shell; knows control
#   server   the TCP server, its sessions and sandbox processes; knows guile, control and protocol
#   view     the browser's 3-D view: HTTP and WebSocket, scene, frames, trace replays; knows control
#   cli      the command line: serve, the client, insert, bench, plot; knows all
#
# All five are OBJECT libraries, as the single library before them was: the Scheme primitives register themselves
# from static initialisers (daemon/guile, ARMMON_DEFINE) that a static archive would drop. An OBJECT library's
# objects reach only a target that links it directly (linked transitively it gives its usage requirements only),
# so an executable links every room it uses by name; a room left out fails the link, it never drops a primitive.
add_subdirectory(control)
add_subdirectory(guile)
add_subdirectory(server)
add_subdirectory(view)
add_subdirectory(cli)

add_executable(armmon cli/main.cc)
target_link_libraries(armmon PRIVATE armmon::cli armmon::sandbox_worker armmon::server armmon::view armmon::guile armmon::control)
set_target_properties(armmon PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The Scheme modules as Guile bytecode, compiled by armmon itself (they import (armmon primitives), which only it
# defines): run interpreted, the strategy cost a third of a trial's CPU. A target-level dependency on armmon, so a
# relink does not recompile them; any module's change recompiles all (one may use another's macros).
file(GLOB ARMMON_SCHEME_MODULES RELATIVE ${ARMMON_SCHEME_DIR} CONFIGURE_DEPENDS ${ARMMON_SCHEME_DIR}/armmon/*.scm)
set(ARMMON_SCHEME_OBJECTS)
set(ARMMON_SCHEME_SOURCES)
foreach(module ${ARMMON_SCHEME_MODULES})
  string(REGEX REPLACE "[.]scm$" ".go" object ${module})
  list(APPEND ARMMON_SCHEME_OBJECTS ${ARMMON_SCHEME_COMPILED_DIR}/${object})
  list(APPEND ARMMON_SCHEME_SOURCES ${ARMMON_SCHEME_DIR}/${module})
endforeach()
add_custom_command(OUTPUT ${ARMMON_SCHEME_OBJECTS}
                   COMMAND ${CMAKE_COMMAND} -E env --unset=ARMMON_SCHEME_DIR ARMMON_SCHEME_COMPILED_DIR=
                           GUILE_AUTO_COMPILE=0 ${CMAKE_BINARY_DIR}/armmon run ${CMAKE_SOURCE_DIR}/tools/compile-scheme.scm
                           ${ARMMON_SCHEME_DIR} ${ARMMON_SCHEME_COMPILED_DIR} ${ARMMON_SCHEME_MODULES}
                   DEPENDS ${ARMMON_SCHEME_SOURCES} ${CMAKE_SOURCE_DIR}/tools/compile-scheme.scm
                   COMMENT "Compiling the Scheme modules" VERBATIM)
add_custom_target(armmon_scheme_compiled ALL DEPENDS ${ARMMON_SCHEME_OBJECTS})
add_dependencies(armmon_scheme_compiled armmon)

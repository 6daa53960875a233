# SPDX-License-Identifier: Apache-2.0
# The command line: the serve command and its client, insert (campaigns), bench and plot. Knows every other room.
# main.cc is the armmon executable's own (../CMakeLists.txt).
file(GLOB ARMMON_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM ARMMON_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
add_library(armmon_cli OBJECT ${ARMMON_CLI_SOURCES})
add_library(armmon::cli ALIAS armmon_cli)
target_include_directories(armmon_cli PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(armmon_cli PUBLIC armmon::server armmon::view armmon::guile armmon::control armmon::protocol)
# The remote REPL's line editing: libedit (BSD licence, readline-compatible API; docs/licences.md).
pkg_check_modules(LIBEDIT REQUIRED IMPORTED_TARGET libedit)
target_link_libraries(armmon_cli PUBLIC PkgConfig::LIBEDIT)
target_compile_definitions(armmon_cli PRIVATE ARMMON_SCHEME_DIR="${ARMMON_SCHEME_DIR}")
target_compile_definitions(armmon_cli PRIVATE ARMMON_VERSION="${PROJECT_VERSION}")
# The commit the campaign files name (campaign_format.cc), refreshed at every build.
set(ARMMON_COMMIT_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/armmon_commit.h)
add_custom_target(armmon_commit_header
                  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${ARMMON_COMMIT_HEADER}
                          -P ${CMAKE_CURRENT_SOURCE_DIR}/commit.cmake
                  BYPRODUCTS ${ARMMON_COMMIT_HEADER} COMMENT "" VERBATIM)
add_dependencies(armmon_cli armmon_commit_header)
target_include_directories(armmon_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# The bench's MuJoCo rows (sim/CMakeLists.txt: optional).
if(ARMMON_HAVE_MUJOCO)
  target_link_libraries(armmon_cli PUBLIC armmon::mujoco)
endif()

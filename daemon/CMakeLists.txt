# The VAL II controller, the arm monitor, the control thread and the Guile bindings.
file(GLOB ARMMON_DAEMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM ARMMON_DAEMON_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
# OBJECT, not STATIC: the Scheme primitives register themselves from static initialisers that a static
# archive would drop.
add_library(armmon_daemon OBJECT ${ARMMON_DAEMON_SOURCES})
target_include_directories(armmon_daemon PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(armmon_daemon PUBLIC armmon_sim armmon_protocol PkgConfig::GUILE)
target_compile_definitions(armmon_daemon PUBLIC
  ARMMON_SCHEME_DIR="${ARMMON_SCHEME_DIR}" ARMMON_VERSION="${PROJECT_VERSION}")

add_executable(armmon main.cc)
target_link_libraries(armmon PRIVATE armmon_daemon)
set_target_properties(armmon PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

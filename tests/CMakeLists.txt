find_package(Catch2 2 REQUIRED)
include(Catch)

# Built once: Catch2's main takes ~24 s to compile.
add_library(armmon_catch_main OBJECT catch_main.cc)
target_link_libraries(armmon_catch_main PUBLIC Catch2::Catch2 PkgConfig::GUILE)

file(GLOB ARMMON_TEST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/daemon/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/protocol/*.cc)
add_executable(armmon_tests ${ARMMON_TEST_SOURCES} $<TARGET_OBJECTS:armmon_catch_main>)
target_link_libraries(armmon_tests PRIVATE armmon_daemon Catch2::Catch2)

# Every Catch2 test carries exactly one of the tags [quick] or [sim]; ctest -L quick runs the fast ones.
catch_discover_tests(armmon_tests TEST_SPEC "[quick]" TEST_PREFIX "quick/" PROPERTIES LABELS quick)
catch_discover_tests(armmon_tests TEST_SPEC "[sim]" TEST_PREFIX "sim/" PROPERTIES LABELS sim)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/CMakeLists.txt)
  add_subdirectory(e2e)
endif()

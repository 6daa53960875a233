# SPDX-License-Identifier: Apache-2.0
find_package(Catch2 2 REQUIRED)
include(Catch)

# Built once: Catch2's main takes ~24 s to compile.
add_library(armmon_catch_main OBJECT catch_main.cc)
target_link_libraries(armmon_catch_main PUBLIC Catch2::Catch2 PkgConfig::GUILE)

# One test binary; its sources mirror the libraries' folders (tests/control tests daemon/control, and so on).
file(GLOB ARMMON_TEST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/protocol/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/control/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/guile/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/server/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc)
add_executable(armmon_tests ${ARMMON_TEST_SOURCES} $<TARGET_OBJECTS:armmon_catch_main>)
# Each room by name: they are OBJECT libraries (daemon/CMakeLists.txt).
target_link_libraries(armmon_tests PRIVATE armmon::cli armmon::sandbox_worker armmon::server armmon::view armmon::guile
                      armmon::control Catch2::Catch2)
# The drawings the readers are tested on (tests/data/drawings: DXF files written by ezdxf, tests/sim/test_drawing_dxf.cc).
target_compile_definitions(armmon_tests PRIVATE ARMMON_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# armmon with a deliberate hole in the sandbox's allow-list, (%test-escape ...), for the second wall's test
# (tests/e2e/serve/test_wall.py): the worker's twin compiled with ARMMON_TEST_ESCAPE, and the hook itself.
add_library(armmon_sandbox_worker_escape OBJECT ${CMAKE_SOURCE_DIR}/daemon/server/sandbox_worker.cc
            ${CMAKE_CURRENT_SOURCE_DIR}/wall/sandbox_escape.cc)
target_compile_definitions(armmon_sandbox_worker_escape PRIVATE ARMMON_TEST_ESCAPE)
target_link_libraries(armmon_sandbox_worker_escape PUBLIC armmon::server)
add_executable(armmon_escape_test ${CMAKE_SOURCE_DIR}/daemon/cli/main.cc)
target_link_libraries(armmon_escape_test PRIVATE armmon::cli armmon_sandbox_worker_escape armmon::server armmon::view armmon::guile
                      armmon::control)
set_target_properties(armmon_escape_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Every Catch2 test carries exactly one of the tags [quick] or [sim]; ctest -L quick runs the fast ones.
# A test whose name ctest cut short (at a ';') matches nothing and would pass having run nothing: fail it instead.
catch_discover_tests(armmon_tests TEST_SPEC "[quick]" TEST_PREFIX "quick/"
                     PROPERTIES LABELS quick FAIL_REGULAR_EXPRESSION "No tests ran")
catch_discover_tests(armmon_tests TEST_SPEC "[sim]" TEST_PREFIX "sim/"
                     PROPERTIES LABELS sim FAIL_REGULAR_EXPRESSION "No tests ran")

# No include runs from a lower library to a higher one (tools/check_layers.py says the rule); and the check itself
# fails on a tree that breaks it.
add_test(NAME layers/no-upward-include COMMAND python3 ${CMAKE_SOURCE_DIR}/tools/check_layers.py ${CMAKE_SOURCE_DIR})
add_test(NAME layers/check-catches-upward-include COMMAND python3 ${CMAKE_SOURCE_DIR}/tools/check_layers.py --self-test)
set_tests_properties(layers/no-upward-include layers/check-catches-upward-include PROPERTIES LABELS quick
                     PASS_REGULAR_EXPRESSION "^ok")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/CMakeLists.txt)
  add_subdirectory(e2e)
endif()

# Every source file carries its SPDX licence line (docs/licences.md), and the check fails a file without one.
add_test(NAME licence/spdx COMMAND python3 ${CMAKE_SOURCE_DIR}/tools/spdx.py check ${CMAKE_SOURCE_DIR})
add_test(NAME licence/spdx-check-catches-a-missing-line COMMAND python3 ${CMAKE_SOURCE_DIR}/tools/spdx.py --self-test)
set_tests_properties(licence/spdx licence/spdx-check-catches-a-missing-line PROPERTIES LABELS quick
                     PASS_REGULAR_EXPRESSION "(^|\n)ok: ")

# docs/results.md is made from the per-trial campaign files kept in docs/data; the generator, run on those files at
# this commit, must give the committed page back (tools/campaigns.py --check).
if(EXISTS ${CMAKE_SOURCE_DIR}/docs/data)
  add_test(NAME results/regenerates-from-docs-data
           COMMAND python3 ${CMAKE_SOURCE_DIR}/tools/campaigns.py --report-only --out ${CMAKE_SOURCE_DIR}/docs/data
                   --docs ${CMAKE_SOURCE_DIR}/docs --armmon $<TARGET_FILE:armmon> --check ${CMAKE_SOURCE_DIR}/docs/results.md)
  set_tests_properties(results/regenerates-from-docs-data PROPERTIES LABELS quick PASS_REGULAR_EXPRESSION "(^|\n)ok: "
                       ENVIRONMENT GUILE_AUTO_COMPILE=0)
endif()

# docs/fidelity.md's tables are made from the fidelity sweeps' records in docs/data/fidelity (tools/fidelity.py); the
# generator, run on them, must give the committed page back; and the quick points, run afresh, must give the
# committed records back (the simulation is deterministic). The full sweeps run from the command only.
if(EXISTS ${CMAKE_SOURCE_DIR}/docs/data/fidelity)
  add_test(NAME fidelity/regenerates-from-docs-data
           COMMAND python3 ${CMAKE_SOURCE_DIR}/tools/fidelity.py --report-only --data ${CMAKE_SOURCE_DIR}/docs/data/fidelity
                   --check ${CMAKE_SOURCE_DIR}/docs/fidelity.md)
  add_test(NAME fidelity/quick-points-reproduce
           COMMAND python3 ${CMAKE_SOURCE_DIR}/tools/fidelity.py --rerun-quick --armmon $<TARGET_FILE:armmon>
                   --data ${CMAKE_SOURCE_DIR}/docs/data/fidelity)
  set_tests_properties(fidelity/regenerates-from-docs-data fidelity/quick-points-reproduce PROPERTIES LABELS quick
                       PASS_REGULAR_EXPRESSION "(^|\n)ok: ")
endif()

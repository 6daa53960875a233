# SPDX-License-Identifier: Apache-2.0
# The daemon's end-to-end tests (armmon serve): real sockets on ephemeral loopback ports, a client written in
# Python's standard library, the server killed at the end of each. Label: server. See docs/protocol.md.
find_program(ARMMON_PYTHON3 python3)
set(ARMMON_SERVE_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/serve)

if(ARMMON_PYTHON3)
  foreach(name protocol hostile control lifecycle scoring faults)
    add_test(NAME server/${name} COMMAND ${ARMMON_PYTHON3} ${ARMMON_SERVE_TESTS}/test_${name}.py ${ARMMON})
    set_tests_properties(server/${name} PROPERTIES LABELS server TIMEOUT 150 FAIL_REGULAR_EXPRESSION "FAIL"
                         ENVIRONMENT "GUILE_AUTO_COMPILE=0;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
  # The benchmark, cut short: it keeps working (the figures in docs/performance.md come from a full run by hand).
  add_test(NAME server/benchmark-smoke
           COMMAND ${ARMMON_PYTHON3} ${ARMMON_SERVE_TESTS}/bench_server.py ${ARMMON} --quick)
  set_tests_properties(server/benchmark-smoke PROPERTIES LABELS server TIMEOUT 150
                       ENVIRONMENT "GUILE_AUTO_COMPILE=0;PYTHONDONTWRITEBYTECODE=1")
  # The server tests start many processes and measure timing: never two at once.
  set_tests_properties(server/protocol server/hostile server/control server/lifecycle server/scoring server/faults
                       server/benchmark-smoke
                       PROPERTIES RESOURCE_LOCK armmon-server)
else()
  message(STATUS "server tests not added: python3 not found")
endif()

# The framer's fuzz target (libFuzzer, ASan, UBSan) for a short fixed run, where clang is installed
# (Debian: clang and libclang-rt-14-dev). tools/run-fuzz.sh RUNS runs it longer by hand.
find_program(ARMMON_CLANGXX clang++)
file(GLOB ARMMON_LIBFUZZER /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-*.a)
if(ARMMON_CLANGXX AND ARMMON_LIBFUZZER)
  add_test(NAME server/fuzz-framer COMMAND bash ${CMAKE_SOURCE_DIR}/tools/run-fuzz.sh 20000)
  set_tests_properties(server/fuzz-framer PROPERTIES LABELS server TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "Done 20000 runs")
else()
  message(STATUS "server/fuzz-framer not added: clang++ or libFuzzer (libclang-rt-14-dev) not found")
endif()

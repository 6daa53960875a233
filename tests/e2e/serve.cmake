# SPDX-License-Identifier: Apache-2.0
# The daemon's end-to-end tests (armmon serve): real sockets on ephemeral loopback ports, a client written in
# Python's standard library, the server killed at the end of each. Label: server. See docs/protocol.md.
find_program(ARMMON_PYTHON3 python3)
set(ARMMON_SERVE_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/serve)

if(ARMMON_PYTHON3)
  foreach(name protocol hostile control lifecycle scoring admission budgets starts faults)
    add_test(NAME server/${name} COMMAND ${ARMMON_PYTHON3} ${ARMMON_SERVE_TESTS}/test_${name}.py ${ARMMON})
    set_tests_properties(server/${name} PROPERTIES LABELS server TIMEOUT 150 FAIL_REGULAR_EXPRESSION "FAIL"
                         ENVIRONMENT "GUILE_AUTO_COMPILE=0;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
  # The second wall: a test build's deliberate hole in the allow-list, each escape refused by the kernel.
  add_test(NAME server/wall COMMAND ${ARMMON_PYTHON3} ${ARMMON_SERVE_TESTS}/test_wall.py ${ARMMON}
                                    $<TARGET_FILE:armmon_escape_test>)
  set_tests_properties(server/wall PROPERTIES LABELS server TIMEOUT 150 FAIL_REGULAR_EXPRESSION "FAIL"
                       ENVIRONMENT "GUILE_AUTO_COMPILE=0;PYTHONDONTWRITEBYTECODE=1")
  # The benchmark, cut short: it keeps working (the figures in docs/performance.md come from a full run by hand).
  add_test(NAME server/benchmark-smoke
           COMMAND ${ARMMON_PYTHON3} ${ARMMON_SERVE_TESTS}/bench_server.py ${ARMMON} --quick)
  set_tests_properties(server/benchmark-smoke PROPERTIES LABELS server TIMEOUT 150
                       ENVIRONMENT "GUILE_AUTO_COMPILE=0;PYTHONDONTWRITEBYTECODE=1")
  # The server tests start many processes, and their sandboxes run SCHED_IDLE: beside another test's physics on
  # two cores they would get next to no CPU. So they run alone.
  set_tests_properties(server/protocol server/hostile server/control server/lifecycle server/scoring
                       server/admission server/budgets server/faults
                       server/starts server/wall server/benchmark-smoke
                       PROPERTIES RUN_SERIAL TRUE)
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

# The browser's view (docs/view.md): raw WebSocket clients, and headless Chromium with WebGL on SwiftShader
# (Debian: chromium). The browser tests take tens of seconds on a loaded machine: slow.
find_program(ARMMON_CHROMIUM NAMES chromium chromium-headless-shell chromium-browser)
if(ARMMON_PYTHON3)
  set(ARMMON_VIEW_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/view)
  add_test(NAME view/socket COMMAND ${ARMMON_PYTHON3} ${ARMMON_VIEW_TESTS}/test_view_socket.py ${ARMMON})
  set_tests_properties(view/socket PROPERTIES LABELS "server;view" TIMEOUT 180 FAIL_REGULAR_EXPRESSION "FAIL"
                       ENVIRONMENT "GUILE_AUTO_COMPILE=0;PYTHONDONTWRITEBYTECODE=1" RESOURCE_LOCK armmon-server)
  if(ARMMON_CHROMIUM)
    add_test(NAME view/live-browser COMMAND ${ARMMON_PYTHON3} ${ARMMON_VIEW_TESTS}/test_view_live.py ${ARMMON})
    add_test(NAME view/replay-browser COMMAND ${ARMMON_PYTHON3} ${ARMMON_VIEW_TESTS}/test_view_replay.py ${ARMMON}
                                              ${CMAKE_SOURCE_DIR}/tests/data/view/press.csv)
    set_tests_properties(view/live-browser view/replay-browser PROPERTIES LABELS "server;view;slow" TIMEOUT 400
                         FAIL_REGULAR_EXPRESSION "FAIL" RESOURCE_LOCK armmon-server
                         ENVIRONMENT "GUILE_AUTO_COMPILE=0;PYTHONDONTWRITEBYTECODE=1")
  else()
    message(STATUS "view browser tests not added: chromium not found (Debian: apt-get install chromium)")
  endif()
endif()

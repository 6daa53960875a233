# SPDX-License-Identifier: Apache-2.0
# Per-trial campaign files, shards, merges and sweeps (docs/campaigns.md). Included from tests/e2e/CMakeLists.txt.
# tests/e2e/campaign_test.py holds the checks; each campaign is tiny (3 triangle trials under ideal timing).
set(CAMPAIGN_TEST ${CMAKE_CURRENT_SOURCE_DIR}/campaign_test.py)
foreach(case options:quick refusals:quick sweepfile:quick shards:sim parallel:sim)
  string(REPLACE ":" ";" parts ${case})
  list(GET parts 0 what)
  list(GET parts 1 label)
  add_test(NAME campaign/${what} COMMAND python3 ${CAMPAIGN_TEST} ${what} ${ARMMON}
           ${CMAKE_CURRENT_BINARY_DIR}/campaign-${what})
  set_tests_properties(campaign/${what} PROPERTIES LABELS ${label} PASS_REGULAR_EXPRESSION "(^|\n)ok\n"
                       FAIL_REGULAR_EXPRESSION "FAIL:" TIMEOUT 600)
endforeach()
# A real single-node Slurm (munged, slurmctld, slurmd started by the test as root): a sweep as a job array and its
# dependent merge job, checked against the local run. Skipped only when not root.
add_test(NAME campaign/slurm COMMAND python3 ${CAMPAIGN_TEST} slurm ${ARMMON} ${CMAKE_CURRENT_BINARY_DIR}/campaign-slurm)
set_tests_properties(campaign/slurm PROPERTIES LABELS "slurm;sim" PASS_REGULAR_EXPRESSION "(^|\n)ok\n"
                     FAIL_REGULAR_EXPRESSION "FAIL:" SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)

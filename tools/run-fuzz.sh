#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Builds the S-expression framer fuzzer with clang (libFuzzer + ASan + UBSan) in build-fuzz/ and runs it for a
# fixed number of inputs, deterministically (-seed=1), from a temporary copy of the committed seed corpus so a run
# never changes the tree.
#
#   tools/run-fuzz.sh [RUNS]      RUNS defaults to 20000
#   tools/run-fuzz.sh --minutes M the benchmark run: as many inputs as M minutes allow (one core); its last lines
#                                 (runs, coverage, corpus) are the figures docs/performance.md records
#
# protocol/fuzz is configured as a project of its own: the framer needs no library, so this neither depends on
# the rest of the tree building nor on Bullet or Guile being found by clang.
set -euo pipefail

runs="${1:-20000}"
limit=()
if [[ "${runs}" == "--minutes" ]]; then
  limit=(-max_total_time="$(( ${2:?--minutes M} * 60 ))")
  runs=-1
fi
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${root}/build-fuzz"

cmake -S "${root}/protocol/fuzz" -B "${build}" \
  -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DARMMON_FUZZ=ON >/dev/null
cmake --build "${build}" --target fuzz_sexp_framer -j "$(nproc)"

corpus="$(mktemp -d)"
trap 'rm -rf "${corpus}"' EXIT
cp "${root}"/protocol/fuzz/corpus/* "${corpus}/"

# Crash reproducers land in build-fuzz/, not in the current directory.
"${build}/fuzz_sexp_framer" -seed=1 -runs="${runs}" "${limit[@]}" -max_len=4096 -print_final_stats=1 \
  -artifact_prefix="${build}/" "${corpus}"

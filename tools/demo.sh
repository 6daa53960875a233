#!/usr/bin/env bash
# Installs, builds and runs the demo: the paper's round-peg insertion, with its trace plotted.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
mkdir -p out
./build/armmon run --trace out/round-peg.csv scheme/examples/round-peg.scm
./build/armmon plot out/round-peg.csv -o out/round-peg.png --title "The paper's round peg: MCOMPLY at 10 mm/s, 30 N threshold"

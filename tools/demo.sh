#!/usr/bin/env bash
# Installs, builds and runs the demo: the paper's round-peg insertion, with its trace plotted.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
mkdir -p out
./build/armmon run --trace out/round-peg.csv scheme/examples/round-peg.scm
./build/armmon plot out/round-peg.csv -o out/round-peg.png --title "The paper's round peg: MCOMPLY at 10 mm/s, 30 N threshold"
# And one of the paper's oriented insertions (section IV): a triangular peg under both timings, its stages drawn.
./build/armmon insert --peg triangle --trials 1
python3 tools/strategy_figures.py --armmon build/armmon --peg triangle --out out/strategy

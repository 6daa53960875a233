#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs what armmon needs on Debian 12 (as root, non-interactive) and builds it into build/.
set -euo pipefail
cd "$(dirname "$0")/.."
# clang and libclang-rt-14-dev build the framer's libFuzzer target (tools/run-fuzz.sh); parallel, slurm-wlm and munge
# run sweeps (docs/campaigns.md) and their tests (a single-node Slurm started by tests/e2e/campaign_test.py).
# libseccomp-dev: the sandbox processes' seccomp filter (daemon/server/sandbox_wall.h). libjs-three is embedded in
# the browser's view (docs/view.md); chromium renders its stills and runs its tests. libsvgpp-dev parses the SVG
# drawings of --peg-file (docs/drawing.md; header-only, Boost licence); python3-ezdxf wrote the DXF drawings the
# project's own DXF reader is tested on (tests/data/drawings/make_dxf.py remakes them). libmujoco-dev (optional in
# CMake) gives armmon bench its MuJoCo rows and their tests (docs/performance.md, "MuJoCo side by side").
packages=(cmake g++ make pkg-config libeigen3-dev libbullet-dev guile-3.0-dev libboost-dev libedit-dev libseccomp-dev catch2 gnuplot-nox python3
          clang libclang-rt-14-dev parallel slurm-wlm munge libjs-three chromium libsvgpp-dev python3-ezdxf
          libmujoco-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTRICT=ON >/dev/null
cmake --build build -j2

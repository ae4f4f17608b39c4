#!/usr/bin/env bash
# Set up, build and reproduce the paper at reduced statistics: every figure and the
# table of the paper's numbers beside ours, in out/reproduce/report/index.html
# (198 runs, about 70 s of CPU, so about 40 s on 2 idle cores; docs/reproduce.md gives
# the measured times; the workspace out/reproduce/workspace holds about 75 MB; finished
# runs are reused when repeated).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j"$(nproc 2>/dev/null || echo 2)" >/dev/null
./build/grains reproduce --quick --out out/reproduce "$@"
echo "report: out/reproduce/report/index.html; figures: out/reproduce/figures/"

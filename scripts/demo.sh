#!/usr/bin/env bash
# Set up, build and reproduce the paper at reduced statistics: every figure and the
# table of the paper's numbers beside ours, in out/reproduce/report/index.html
# (measured 2026-12-15: 899 s for its 198 runs on 2 cores shared with a CI run;
# finished runs are reused when repeated).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j"$(nproc 2>/dev/null || echo 2)" >/dev/null
./build/grains reproduce --quick --out out/reproduce "$@"
echo "report: out/reproduce/report/index.html; figures: out/reproduce/figures/"

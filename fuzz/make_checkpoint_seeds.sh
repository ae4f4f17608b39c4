#!/usr/bin/env bash
# Regenerate the checkpoint seeds (fuzz/corpus/checkpoint/) with a built grains, after a
# change of the checkpoint layout (docs/fuzzing.md): small runs (n = 20) stopped at their
# first progress tick, still equilibrating (a checkpoint in the measurement holds 2.5 MB
# of observers). Each carries its run identity and CRC-32; the harness writes the
# identity file, and resume (fuzz_steps) computes the CRC of a mutated input without
# comparing it.
#   bash fuzz/make_checkpoint_seeds.sh [path/to/grains]   (default build/grains)
set -euo pipefail
cd "$(dirname "$0")/.."
grains=$(realpath "${1:-build/grains}")
out=fuzz/corpus/checkpoint
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
seed() {
  local name=$1; shift
  rm -rf "$tmp/run"
  "$grains" run --quiet --out "$tmp/run" --set n=20 "$@" --stop-after-events 1 2>/dev/null || [ $? -eq 3 ]
  cp "$tmp/run/checkpoint-1.h5" "$out/$name.h5"
}
rm -f "$out"/*
seed periodic-none
seed circle-wall --set box=circle --set drive=wall
seed two-point-tc --set drive=two-point --set tc=0.001
seed poisson-circle --set box=circle --set drive=poisson --set wall=thermal --set dt=0.01 --set equilibrate=100000
# issue 26's materials: the engine's optional parts (material, spins) and the species fields
seed rough-viscoelastic --set beta=0.5 --set restitution_law=viscoelastic
seed mixture-uniform --set drive=uniform --set n2=8 --set mass2=2 --set size2=1.5 --set equilibrate=100000
# two checkpoints of one run (sequence 1 and 2), split at a line %%
rm -rf "$tmp/run"
"$grains" run --quiet --out "$tmp/run" --set n=20 --set drive=uniform --set equilibrate=100000 \
  --stop-after-events 1 2>/dev/null || [ $? -eq 3 ]
"$grains" resume --quiet "$tmp/run" --stop-after-events 1 2>/dev/null || [ $? -eq 3 ]
{ cat "$tmp/run/checkpoint-0.h5"; printf '\n%%%%\n'; cat "$tmp/run/checkpoint-1.h5"; } > "$out/two-files"
ls -l "$out"

#!/bin/bash
# Interleaved comparison of two builds of grains on whole runs, as a reproduction makes
# them: each run (a statepoint.json of a reproduction's workspace, i.e. its exact
# parameters; "command" and "replica" are skipped) is run with OLD, then NEW, ROUNDS
# times, pinned to one CPU; reported: the best and the median user CPU seconds of each
# and the ratios new/old. The samples (observers) and the outputs are part of the
# time, unlike bench_workload's engine-only cases.
#   usage: bench/compare_runs.sh OLD/grains NEW/grains ROUNDS STATEPOINT.json [MEASURE] ...
#   MEASURE (optional, after a statepoint) overrides its measure (a shorter run).
#   e.g. bench/compare_runs.sh /tmp/old/build/grains build/grains 3 \
#          ws/022d.../statepoint.json ws/212b.../statepoint.json 150
set -euo pipefail
if [ $# -lt 4 ]; then sed -n 2,12p "$0"; exit 2; fi
old=$1 new=$2 rounds=$3
shift 3
specs=()
while [ $# -gt 0 ]; do
  sp=$1 measure=""
  shift
  if [ $# -gt 0 ] && [[ $1 =~ ^[0-9.e+]+$ ]]; then measure=$1; shift; fi
  specs+=("$sp|$measure")
done
cpu=$(( $(nproc) - 1 ))
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
args_of() { # statepoint.json [measure] -> --set name=value ...
  python3 - "$1" "$2" <<'PY'
import json, sys
sp = json.load(open(sys.argv[1]))
if sys.argv[2]: sp["measure"] = float(sys.argv[2])
print(" ".join("--set %s=%s" % (k, repr(v) if isinstance(v, float) else v)
               for k, v in sp.items() if k not in ("command", "replica")))
PY
}
printf "%-48s %-8s %-8s %-8s %-8s %-9s %s\n" run old_best new_best old_med new_med best_new/old median_new/old
for spec in "${specs[@]}"; do
  sp=${spec%|*} measure=${spec#*|}
  args=$(args_of "$sp" "$measure")
  : > "$tmp/old"; : > "$tmp/new"
  for r in $(seq "$rounds"); do
    for which in old new; do
      bin=$old; [ $which = new ] && bin=$new
      # shellcheck disable=SC2086
      { /usr/bin/time -f "%U" taskset -c $cpu "$bin" run $args --out "$tmp/run" --quiet --force; } 2>> "$tmp/$which.log"
      tail -1 "$tmp/$which.log" >> "$tmp/$which"
    done
  done
  stats=$(python3 - "$tmp/old" "$tmp/new" <<'PY'
import statistics, sys
o = [float(x) for x in open(sys.argv[1])]; n = [float(x) for x in open(sys.argv[2])]
print("%-8.2f %-8.2f %-8.2f %-8.2f %-9.2f %.2f" % (min(o), min(n), statistics.median(o), statistics.median(n),
      min(n) / min(o), statistics.median(n) / statistics.median(o)))
PY
)
  name=$(basename "$(dirname "$sp")")${measure:+ (measure $measure)}
  printf "%-48s %s\n" "${name:0:48}" "$stats"
done

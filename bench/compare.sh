#!/bin/bash
# Interleaved comparison of two builds of a benchmark on one core: each case is run
# with OLD, then NEW, ROUNDS times, and the best of each is reported with the ratio.
# On a shared machine single runs vary by 10-30%; interleaving and taking the best
# cancels most of the drift. Pinned to one CPU (taskset) so a run is not migrated.
#   usage: bench/compare.sh OLD/BENCH NEW/BENCH [ROUNDS] [CASES...]
#   BENCH is bench_engine (CASES are PHI,N; default 0.05,1000 0.05,10000 0.05,100000
#   0.05,1000000 0.3,1000 0.3,10000 0.3,100000 0.3,1000000) or bench_workload (CASES
#   are its case names; default all but gas-1e6). The figure compared is collisions/s
#   (column 3 of the bench's result line). EXTRA_ARGS (environment) is passed to both.
set -euo pipefail
if [ $# -lt 2 ]; then sed -n 2,10p "$0"; exit 2; fi
old=$1 new=$2 rounds=${3:-3}
shift $(( $# < 3 ? $# : 3 ))
cases=("$@")
if [ ${#cases[@]} -eq 0 ]; then
  case $(basename "$new") in
    bench_workload*) cases=(uniform central 2point-0.01 2point-1 wall-0.05 wall-0.02 gas-1e3 gas-1e4 gas-1e5) ;;
    *) cases=(0.05,1000 0.05,10000 0.05,100000 0.05,1000000 0.3,1000 0.3,10000 0.3,100000 0.3,1000000) ;;
  esac
fi
cpu=$(( $(nproc) - 1 ))
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
best() { sort -g | tail -1; }
printf "%-12s %-12s %-12s %s\n" case old new new/old
for c in "${cases[@]}"; do
  for r in $(seq "$rounds"); do
    for which in old new; do
      bin=$old; [ $which = new ] && bin=$new
      # shellcheck disable=SC2086
      taskset -c $cpu "$bin" "$tmp/out.tsv" --case="$c" ${EXTRA_ARGS:-} | awk 'NR==2 {print $3}' >> "$tmp/$which"
    done
  done
  o=$(best < "$tmp/old"); n=$(best < "$tmp/new")
  printf "%-12s %-12s %-12s %s\n" "$c" "$o" "$n" "$(awk -v a="$n" -v b="$o" 'BEGIN {printf "%.2f", a / b}')"
  rm -f "$tmp/old" "$tmp/new"
done

#!/usr/bin/env bash
# Fuzz every reader of user input with libFuzzer (docs/fuzzing.md).
#   bash scripts/fuzz.sh [SECONDS] [TARGET ...]
# builds the fuzz targets in build-fuzz/ (clang, ASan + UBSan) and runs each TARGET
# (default: all) for SECONDS (default 60), as many at once as there are cores
# (FUZZ_JOBS=N to choose): 7 targets on 2 cores take 4 x SECONDS. The committed seeds
# (fuzz/corpus/TARGET/) are only read; new corpus entries go to build-fuzz/corpus/TARGET/
# (copy good ones into fuzz/corpus/ by hand), crashes to build-fuzz/artifacts/TARGET/,
# logs to build-fuzz/logs/TARGET.log. Exit status 1 if any target crashed, leaked or hung.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
[ $# -gt 0 ] && shift
all=(config spec preset checkpoint analyze aggregate values)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
case "$seconds" in ''|*[!0-9]*) echo "fuzz.sh: SECONDS must be a whole number, got '$seconds'" >&2; exit 2 ;; esac
for t in "${targets[@]}"; do
  [ -d "fuzz/corpus/$t" ] || { echo "fuzz.sh: unknown target '$t' (one of: ${all[*]})" >&2; exit 2; }
done
command -v clang >/dev/null || { echo "fuzz.sh: clang not found (bash scripts/install-deps.sh installs it)" >&2; exit 2; }

dir=build-fuzz
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B "$dir" -DCMAKE_C_COMPILER=clang -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRAINS_FUZZ=ON -DGRAINS_MPI=OFF >/dev/null
cmake --build "$dir" --target fuzz -j"$jobs" >/dev/null
mkdir -p "$dir/tmp" "$dir/logs"
# the targets' scratch files (a checkpoint or data.h5 per input, written, fsynced and
# removed) on a memory file system when there is one: disk writes and fsyncs are not what
# is being tested
scratch="$PWD/$dir/tmp"
if [ -d /dev/shm ] && [ -w /dev/shm ]; then scratch=$(mktemp -d /dev/shm/grains-fuzz.XXXXXX); trap 'rm -rf "$scratch"' EXIT; fi

# one target: libFuzzer for SECONDS; its status in $dir/logs/TARGET.rc
run_target() {
  local t=$1 log="$dir/logs/$1.log" rc=0
  mkdir -p "$dir/corpus/$t" "$dir/artifacts/$t"
  local dict=()
  [ -f "fuzz/dict/$t.dict" ] && dict=(-dict="fuzz/dict/$t.dict")
  # -close_fd_mask=3: the readers' own messages are not wanted; libFuzzer and the
  # sanitizers still report on a duplicate of stderr (into the log).
  # ASan: a 16 MB quarantine (default 256 MB) and no 0xbe fill of fresh blocks: freed
  # memory is reused sooner (fewer fresh pages to fault in for HDF5's many small
  # allocations per input; a use after free within an input is still caught), and the
  # fill only helps to spot uninitialised reads by eye, which ASan does not detect
  TMPDIR="$scratch" ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1:quarantine_size_mb=16:max_malloc_fill_size=0 \
  LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0" \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$dir/fuzz_$t" -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 -close_fd_mask=3 \
    -print_final_stats=1 -artifact_prefix="$dir/artifacts/$t/" "${dict[@]}" \
    "$dir/corpus/$t" "fuzz/corpus/$t" >"$log" 2>&1 || rc=$?
  echo "$rc" >"$dir/logs/$t.rc"
}

jobs=${FUZZ_JOBS:-$jobs}
case "$jobs" in ''|*[!0-9]*|0) echo "fuzz.sh: FUZZ_JOBS must be a whole number >= 1, got '$jobs'" >&2; exit 2 ;; esac
running=0
for t in "${targets[@]}"; do
  rm -f "$dir/logs/$t.rc"
  if [ "$running" -ge "$jobs" ]; then wait -n || true; running=$((running - 1)); fi
  run_target "$t" &
  running=$((running + 1))
done
wait

failed=()
total=0
printf '%-12s %10s %8s %s\n' target executions exec/s result
for t in "${targets[@]}"; do
  log="$dir/logs/$t.log"
  rc=$(cat "$dir/logs/$t.rc" 2>/dev/null || echo '?')
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  total=$((total + ${execs:-0}))
  if [ "$rc" = 0 ]; then result=ok; else result="FAILED (exit $rc; see $log, $dir/artifacts/$t/)"; failed+=("$t"); fi
  printf '%-12s %10s %8s %s\n' "$t" "${execs:-?}" "${speed:-?}" "$result"
done
printf '%-12s %10s          (%s at a time, %s s each)\n' total "$total" "$jobs" "$seconds"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz.sh: failures in: ${failed[*]}" >&2
  for t in "${failed[@]}"; do grep -m3 -E 'ERROR|SUMMARY|runtime error|Test unit written' "$dir/logs/$t.log" >&2 || true; done
  exit 1
fi

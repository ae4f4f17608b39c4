#!/bin/sh
# Every statement of presets/paper_values.tsv under every wall reading (docs/reproduce.md,
# "One reading of the paper"): the presets with only `wall_kick` changed, each run by
# `grains reproduce` (--quick unless the first argument is "full") over the figures whose
# specs set wall_kick (the others do not depend on it). Writes
# docs/data/sensitivity_<quick|full>.tsv, one row per reading and statement: reading, id,
# ours, verdict class (the report's section #sensitivity shows it). Information only: the
# report never explains a row by another reading.
#   scripts/sensitivity.sh [quick|full] [BUILD_DIR] [WORK_DIR] [READING ...]
# Defaults: quick, build, a temporary folder (removed), every reading. JOBS=2 by default.
# A WORK_DIR kept from an earlier call reuses its finished runs (only the reports are made
# again), and WORK_DIR/out-<reading> may be a link to a finished `grains reproduce --out`
# of the presets themselves (its report is rewritten for the wall figures only).
set -eu
which=${1:-quick}
build=${2:-build}
work=${3:-}
[ $# -ge 3 ] && shift 3 || shift $#
readings=${*:-normal-reheat normal normal-before vector-abs vector-reheat vector-before}
case $which in quick) flag=--quick ;; full) flag= ;; *) echo "sensitivity.sh: first argument quick or full" >&2; exit 2 ;; esac
grains=$(cd "$build" && pwd)/grains
if [ -z "$work" ]; then
    work=$(mktemp -d)
    trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work" docs/data
figures=""
for d in presets/*/; do
    if grep -q '^wall_kick' "$d"*.spec 2>/dev/null; then figures="$figures $(basename "$d")"; fi
done
out=docs/data/sensitivity_$which.tsv
tmp=$out.tmp
rev=$("$grains" --version 2>/dev/null | head -n 1)
printf '# scripts/sensitivity.sh %s, readings %s, %s: reading, id, ours, class (figures:%s)\n' \
    "$which" "$(echo $readings)" "$rev" "$figures" > "$tmp"
for k in $readings; do
    p=$work/presets-$k
    rm -rf "$p"
    cp -r presets "$p"
    for f in "$p"/*/*.spec; do sed -i "s/^wall_kick = .*/wall_kick = $k/" "$f"; done
    args=""
    for fig in $figures; do args="$args --figure $fig"; done
    # shellcheck disable=SC2086
    "$grains" reproduce $flag --presets "$p" --out "$work/out-$k" --jobs "${JOBS:-2}" --quiet $args
    awk -F '\t' -v k="$k" -v figs="$figures" '
        BEGIN { n = split(figs, a, " "); for (i = 1; i <= n; ++i) wall[a[i]] = 1 }
        /^#/ { next }
        ($2 in wall) { printf "%s\t%s\t%s\t%s\n", k, $1, $5, $7 }' "$work/out-$k/report/values.tsv" >> "$tmp"
done
mv "$tmp" "$out"
echo "wrote $out"

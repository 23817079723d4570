#!/usr/bin/env bash
# A benchmark (not a test): eroded pieces whose breaks no longer touch
# (scripts/bench/eroded_cases.py: the Stanford bunny broken by the bench's make_fixtures.py and
# the real Pot pair, a slab removed between the pieces, 3-5 taps at 3 %, a marked skin patch and
# a drawn line on both), aligned side by side in one run by
#   pharos (contact ICP)            pharos align-cases
#   pharos --starts 7               several starts chosen by verification
#   pharos --continuity             the continuity constraints (pharos_registration::continuity)
# and scored by the bench's score.py; prints one table row per method and source.
#
# Usage: bash scripts/bench/eroded.sh [OUT_DIR] [generator options, e.g. --draws 4 --gap 0.02]
# Needs target/release/pharos and python3 with numpy and scipy.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../lib.sh"
SHARED="$ROOT/../shared"

out=""
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then
  out="$1"
  shift
fi
if [ ! -x "$PHAROS_BIN" ]; then
  echo "eroded: $PHAROS_BIN not found; build it: cargo build --release -p pharos-cli" >&2
  exit 1
fi
if [ -z "$out" ]; then
  out="$(mktemp -d "${TMPDIR:-/tmp}/eroded.XXXXXX")"
  trap 'rm -rf "$out"' EXIT
fi
mkdir -p "$out/cases"
if [ ! -f "$out/cases/.done" ]; then
  step "eroded cases in $out/cases"
  python3 scripts/bench/eroded_cases.py "$out/cases" "$@"
  touch "$out/cases/.done"
fi
declare -A methods=([icp]="" [starts7]="--starts 7" [continuity]="--continuity")
for m in icp starts7 continuity; do
  step "pharos align-cases ${methods[$m]}"
  # shellcheck disable=SC2086
  "$PHAROS_BIN" align-cases "$out/cases" --out "$out/est_$m.json" ${methods[$m]}
  python3 "$SHARED/bench/reassembly/score.py" "$out/cases" "$out/est_$m.json" \
    --json "$out/score_$m.json" --csv "$out/per_case_$m.csv" >/dev/null
done
step "side by side (strict: 2° and 1 % of the diagonal; loose: 5° and 2 %)"
python3 scripts/bench/eroded_report.py "$out"

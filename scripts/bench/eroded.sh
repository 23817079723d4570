#!/usr/bin/env bash
# A benchmark (not a test): eroded pieces whose breaks no longer touch
# (scripts/bench/eroded_cases.py: the Stanford bunny broken by the bench's make_fixtures.py and
# the real Pot pair, a slab removed between the pieces, 3-5 taps at 3 %, a marked skin patch and
# a drawn line on both), aligned side by side in one run by scripts/bench/baselines.sh (pharos,
# --starts 7, the thesis's ICP, Open3D point-to-plane when it imports, and --continuity, the
# continuity constraints) and scored by the bench's score.py; then one row per method and source.
#
# Usage: bash scripts/bench/eroded.sh [OUT_DIR] [generator options, e.g. --draws 16 --gap 0.02]
#   (cases already in OUT_DIR/cases are reused)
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
bash scripts/bench/baselines.sh "$out/cases" "$out"
step "side by side (strict: 2° and 1 % of the diagonal; loose: 5° and 2 %)"
python3 scripts/bench/eroded_report.py "$out"

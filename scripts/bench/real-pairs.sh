#!/usr/bin/env bash
# A benchmark (not a test): `pharos align-cases` on the real fracture pairs of
# ../shared/data/real_fracture_pairs_aafr (FigurineS3, FigurineS4, Pot, FrescoRepair), each
# case with B re-posed by a random rigid motion and 3-5 taps on the break with 3 % noise
# (scripts/bench/real_fracture_cases.py), scored by the bench's score.py, with the contact
# measure of scripts/bench/contact.py; prints one table row per pair and an overall row.
#
# Usage: bash scripts/bench/real-pairs.sh [OUT_DIR] [generator options] [-- align-cases options]
#   OUT_DIR    keep the cases, est.json, score.json, per_case.csv there (default: a temp folder,
#              removed at the end)
#   generator  e.g. --draws 4 (cases per pair, default 8), --level all (also easy/medium/hard)
#   after --    passed to `pharos align-cases`, e.g. -- --hypotheses 4
# Needs target/release/pharos (cargo build --release -p pharos-cli; this script does not
# build) and python3 with numpy and scipy (pip install numpy scipy).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../lib.sh"
SHARED="$ROOT/../shared"

out=""
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then
  out="$1"
  shift
fi
gen_args=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
  gen_args+=("$1")
  shift
done
[ $# -gt 0 ] && shift # the --
align_args=("$@")

if [ ! -x "$PHAROS_BIN" ]; then
  echo "real-pairs: $PHAROS_BIN not found; build it: cargo build --release -p pharos-cli" >&2
  exit 1
fi
python3 -c 'import numpy, scipy' 2>/dev/null || {
  echo "real-pairs: python3 needs numpy and scipy (pip install numpy scipy)" >&2
  exit 1
}
if [ -z "$out" ]; then
  out="$(mktemp -d "${TMPDIR:-/tmp}/real-pairs.XXXXXX")"
  trap 'rm -rf "$out"' EXIT
fi
mkdir -p "$out/cases"

step "cases (re-posed B, simulated taps) in $out/cases"
python3 scripts/bench/real_fracture_cases.py "$out/cases" --polish "$out/polish" ${gen_args[@]+"${gen_args[@]}"}
step "pharos align-cases"
"$PHAROS_BIN" align-cases "$out/cases" --out "$out/est.json" ${align_args[@]+"${align_args[@]}"}
step "the solutions refined: the ICP from each case's solution (exact pairs there)"
"$PHAROS_BIN" align-cases "$out/polish" --out "$out/polished.json" >/dev/null
step "score.py"
python3 "$SHARED/bench/reassembly/score.py" "$out/cases" "$out/est.json" \
  --json "$out/score.json" --csv "$out/per_case.csv"
step "per pair (contact: B's points within 2 point spacings of A; RMS of their distances)"
python3 scripts/bench/real_pairs_report.py "$out/cases" "$out/est.json" "$out/score.json" \
  --polished "$out/polished.json"

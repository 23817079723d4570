#!/usr/bin/env bash
# A benchmark (not a test): Pharos and its peers side by side on the same cases and the same
# taps, scored by the bench's score.py in one run. Methods:
#   pharos          `pharos align-cases` defaults (one start)
#   pharos-starts7  `--starts 7` (several starts, chosen by verification)
#   pharos-continuity  `--continuity` (the continuity constraints), when the cases carry
#                   continuity marks (scripts/bench/eroded_cases.py)
#   thesis-icp      the thesis's ICP in Pharos's kernel: point-to-point by quaternion, a single
#                   threshold d_T = 5 % of the diagonal, o_T = 0.5, α = 0.5, one schedule
#                   (the settings of thesis_wicp in ../shared/bench/reassembly/RESULTS.md)
#   open3d-p2l      Open3D point-to-plane ICP from Horn on the taps, d_T = 2 % (when open3d
#                   imports; scripts/bench/open3d_icp.py)
#
# Usage: bash scripts/bench/baselines.sh CASES_DIR [OUT_DIR]
#   CASES_DIR  cases in the bench's format: the ladder (make_fixtures.py ladder), the real
#              pairs (scripts/bench/real_fracture_cases.py), or ../shared/bench/reassembly/sample
# Needs target/release/pharos and python3 with numpy and scipy (open3d optional).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../lib.sh"
SHARED="$ROOT/../shared"
cases="${1:?usage: baselines.sh CASES_DIR [OUT_DIR]}"
out="${2:-}"
if [ -z "$out" ]; then
  out="$(mktemp -d "${TMPDIR:-/tmp}/baselines.XXXXXX")"
  trap 'rm -rf "$out"' EXIT
fi
mkdir -p "$out"
[ -x "$PHAROS_BIN" ] || { echo "baselines: $PHAROS_BIN not found; cargo build --release -p pharos-cli" >&2; exit 1; }

run_pharos() { # name, align-cases options...
  local name="$1"
  shift
  step "$name"
  "$PHAROS_BIN" align-cases "$cases" --out "$out/$name.json" "$@"
}
run_pharos pharos
run_pharos pharos-starts7 --starts 7
run_pharos thesis-icp --minimizer point --alpha 0.5 --oT 0.5 --dT-frac 0.05 --dT-start 1e-12 --hypotheses 1 --max-iterations 100
methods=(pharos pharos-starts7 thesis-icp)
if grep -rqs --include=case.json '"continuity"' "$cases"; then
  run_pharos pharos-continuity --continuity
  methods+=(pharos-continuity)
fi
if python3 -c 'import open3d' 2>/dev/null; then
  step "open3d-p2l"
  python3 scripts/bench/open3d_icp.py "$cases" "$out/open3d-p2l.json" --dT-frac 0.02
  methods+=(open3d-p2l)
else
  echo "baselines: open3d does not import here (pip install open3d): its column is left out" >&2
fi

step "scores (strict: < 2° and < 1 % of the diagonal; loose: < 5° and < 2 %)"
for m in "${methods[@]}"; do
  python3 "$SHARED/bench/reassembly/score.py" "$cases" "$out/$m.json" --json "$out/$m.score.json" \
    --csv "$out/$m.csv" >/dev/null
done
python3 - "$out" "${methods[@]}" <<'PY'
import json, sys
out, methods = sys.argv[1], sys.argv[2:]
scores = {m: json.load(open(f"{out}/{m}.score.json"))["summary"] for m in methods}
groups = [g for g in ["easy", "medium", "hard", "real", "eroded", "ALL"] if any(g in s for s in scores.values())]
print(f"{'method':<18}" + "".join(f"{g + ' strict/loose':>24}" for g in groups))
for m in methods:
    row = ""
    for g in groups:
        s = scores[m].get(g)
        row += f"{'—':>24}" if s is None else f"{100 * s['success']:>11.1f} % / {100 * s['success_loose']:5.1f} %"
    print(f"{m:<18}{row}")
PY

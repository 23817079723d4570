#!/usr/bin/env bash
# `npm run bench`: the benchmark programs (not tests): `pharos bench gls` (extra arguments go
# to it, e.g. `npm run bench -- --run A`); then, with PHAROS_BENCH_GPU=1, gls-gpu's exact/LOD ×
# CPU/GPU comparison (`cargo run --release -p gls-gpu --example bench_gls`).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
step "cargo build --release -p pharos-cli"
cargo build --release -p pharos-cli
step "pharos bench gls $*"
"$PHAROS_BIN" bench gls "$@"
if [ "${PHAROS_BENCH_GPU:-0}" = 1 ]; then
  step "gls-gpu bench_gls"
  cargo run --release -p gls-gpu --example bench_gls
fi

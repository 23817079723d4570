#!/usr/bin/env bash
# `npm run bench`: the benchmark programs (not tests). First `pharos bench gls` (exact, against
# Ponca's recorded time; extra arguments go to it, e.g. `npm run bench -- --run A`); then gls-gpu's
# `bench_gls`: exact and level of detail on the CPU with the error table, and, with
# PHAROS_BENCH_GPU=1, exact and LOD on the GPU (whatever adapter wgpu finds) in the same run.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
step "cargo build --release -p pharos-cli"
cargo build --release -p pharos-cli
step "pharos bench gls $*"
"$PHAROS_BIN" bench gls "$@"
skip=exact-gpu,lod-gpu
if [ "${PHAROS_BENCH_GPU:-0}" = 1 ]; then skip=none; fi
step "gls-gpu bench_gls --skip $skip"
cargo run --release -p gls-gpu --example bench_gls -- --skip "$skip"

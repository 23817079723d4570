#!/usr/bin/env bash
# Builds the threaded wasm (nightly Rust with rust-src: `rustup toolchain install nightly
# --component rust-src`) and times it: `bash scripts/bench/wasm-threads/run.sh [POINTS] [THREADS…]`.
# Compare with the app's pool in the same hour: `npx playwright test tests/analysis.spec.ts -g
# "200k demo on the CPU pool"` (from e2e/, after scripts/build.sh).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
cargo +nightly build --release --target wasm32-unknown-unknown
wasm-bindgen --target web --out-dir pkg target/wasm32-unknown-unknown/release/wasm_threads_bench.wasm
node run.mjs "${1:-200000}" "${2:-1,2}"

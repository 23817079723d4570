#!/usr/bin/env bash
# Builds everything `npm start` serves and `npm test` tests: the pharos binary, the demo
# statue's fragment files (web/public/demo/reassembly), the wasm engine (gls-wasm +
# wasm-bindgen into web/src/engine/pkg) and the web app (web/dist).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

step "cargo build --release -p pharos-cli   (the pharos binary)"
cargo build --release -p pharos-cli

step "pharos demo reassembly --out web/public/demo/reassembly   (the demo statue, served static)"
"$PHAROS_BIN" demo reassembly --out web/public/demo/reassembly

step "cargo build --target wasm32-unknown-unknown --release -p gls-wasm"
cargo build --target wasm32-unknown-unknown --release -p gls-wasm

step "wasm-bindgen --target web --out-dir web/src/engine/pkg"
wasm-bindgen --target web --out-dir web/src/engine/pkg "$TARGET_DIR/wasm32-unknown-unknown/release/gls_wasm.wasm"

step "vite build   (web/dist)"
npm run --silent build -w web

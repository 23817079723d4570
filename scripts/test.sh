#!/usr/bin/env bash
# Runs every test suite (after scripts/build.sh), all of them even when one fails, then
# prints a summary. Exits non-zero if any suite failed.
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

passed=()
failed=()
suite() {
  local name=$1
  shift
  step "$name: $*"
  local t0=$SECONDS
  if "$@"; then
    passed+=("$name ($((SECONDS - t0)) s)")
  else
    failed+=("$name ($((SECONDS - t0)) s)")
  fi
}

suite "rust" cargo test --workspace --release --no-fail-fast
suite "web unit" npm run --silent test -w web
suite "web types" npm run --silent typecheck -w web
suite "e2e types" npm run --silent typecheck -w e2e
suite "e2e" npm run --silent test -w e2e
# WebGPU (SwiftShader in headless Chromium) held to the wasm CPU twin: gls-gpu's browser check.
webgpu_check() {
  wasm-bindgen --target web --out-dir crates/gls-gpu/browser-check/pkg "$TARGET_DIR/wasm32-unknown-unknown/release/gls_wasm.wasm" &&
    node crates/gls-gpu/browser-check/run.mjs
}
suite "webgpu" webgpu_check

step "summary"
for s in "${passed[@]}"; do printf '  passed  %s\n' "$s"; done
for s in "${failed[@]+"${failed[@]}"}"; do printf '  FAILED  %s\n' "$s"; done
if [ ${#failed[@]} -gt 0 ]; then
  printf 'npm test: %d of %d suites failed\n' "${#failed[@]}" $((${#passed[@]} + ${#failed[@]}))
  exit 1
fi
printf 'npm test: all %d suites passed\n' "${#passed[@]}"

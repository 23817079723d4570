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

# The GPU tests (gls-gpu, natively on Vulkan) need an adapter: Mesa's lavapipe where the machine
# has no GPU. They fail without one; PHAROS_REQUIRE_GPU=0 (set by hand) turns that into a loud skip.
if [ -z "${PHAROS_REQUIRE_GPU:-}" ]; then
  if ! ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1 && ! ls /etc/vulkan/icd.d/*.json >/dev/null 2>&1; then
    printf 'test: no Vulkan driver found: install Mesa lavapipe (Debian: apt-get install mesa-vulkan-drivers; scripts/bootstrap.sh does it as root), or set PHAROS_REQUIRE_GPU=0 to skip the GPU comparisons\n' >&2
  fi
  export PHAROS_REQUIRE_GPU=1
fi

# Style first (quick): formatting, lints of the Rust (native and the wasm crate) and TypeScript.
suite "rust format" cargo fmt --all --check
suite "rust lints" cargo clippy --workspace --all-targets --release -- -D warnings
suite "wasm lints" cargo clippy --target wasm32-unknown-unknown --release -p gls-wasm -- -D warnings
suite "ts lints" npm run --silent lint
# With a throwaway PostgreSQL and S3 server (scripts/services.sh): the server's API tests run
# on both storage backends, and the cluster tests run several servers on them.
suite "rust" bash scripts/services.sh cargo test --workspace --release --no-fail-fast
# gls-core's runnable examples: each checks its own output against analytic truth and exits
# non-zero when it does not hold.
rust_examples() {
  local ex
  for ex in crates/gls-core/examples/*.rs; do
    ex=$(basename "$ex" .rs)
    step "example $ex"
    cargo run --quiet --release -p gls-core --example "$ex" || return 1
  done
}
suite "examples" rust_examples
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
  case " ${failed[*]} " in *" e2e ("*) node scripts/e2e-failures.mjs test-results/e2e-report.json ;; esac
  printf 'npm test: %d of %d suites failed\n' "${#failed[@]}" $((${#passed[@]} + ${#failed[@]}))
  exit 1
fi
printf 'npm test: all %d suites passed\n' "${#passed[@]}"

# Shared by the scripts/: the repository root, the cargo target folder, and step banners.
# Sourced, not run.
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
# Tools that `cargo install` put in place (wasm-bindgen-cli) are found even where the shell's
# PATH lacks cargo's bin folder (a fresh machine, another CARGO_HOME).
export PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH"
export PHAROS_BIN="$TARGET_DIR/release/pharos"
# Playwright must never download browsers: the tests use the Debian Chromium.
export PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1

step() { printf '\n\033[1m== %s\033[0m\n' "$*"; }

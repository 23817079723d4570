#!/usr/bin/env bash
# Installs what `npm start` and `npm test` need, only where it is missing, and says so.
# Idempotent: a second run installs nothing and takes seconds. Sources: Debian apt (as root
# on Debian only), rustup, crates.io (cargo install), the npm registry (npm ci).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

say() { printf 'bootstrap: %s\n' "$*"; }
die() { printf 'bootstrap: error: %s\n' "$*" >&2; exit 1; }

for tool in cargo rustc node npm; do
  command -v "$tool" >/dev/null || die "$tool is not installed (Rust: https://rustup.rs, Node.js >= 20.19)"
done

# 1. Debian packages: Chromium (the e2e browser), Mesa's Vulkan drivers (CPU Vulkan for WebGPU)
#    and PostgreSQL (the storage tests start a throwaway cluster: scripts/services.sh).
missing=()
chromium_bin="${PHAROS_CHROMIUM:-/usr/bin/chromium}"
[ -x "$chromium_bin" ] || missing+=(chromium)
if command -v dpkg-query >/dev/null; then
  dpkg-query -W -f='${Status}' mesa-vulkan-drivers 2>/dev/null | grep -q 'install ok installed' || missing+=(mesa-vulkan-drivers)
fi
if ! command -v initdb >/dev/null && ! ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1; then
  missing+=(postgresql)
fi
if [ ${#missing[@]} -eq 0 ]; then
  say "present: $chromium_bin, mesa-vulkan-drivers, PostgreSQL"
elif [ "$(id -u)" = 0 ] && [ -f /etc/debian_version ] && command -v apt-get >/dev/null; then
  say "installing Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  say "warning: missing ${missing[*]} and not root on Debian: install them yourself (the e2e tests need Chromium at $chromium_bin, or set PHAROS_CHROMIUM)"
fi

# 2. The wasm32 target of the Rust standard library.
if [ -d "$(rustc --print sysroot)/lib/rustlib/wasm32-unknown-unknown" ]; then
  say "present: rust target wasm32-unknown-unknown"
else
  command -v rustup >/dev/null || die "the wasm32-unknown-unknown target is missing and rustup is not installed"
  say "installing: rustup target add wasm32-unknown-unknown"
  rustup target add wasm32-unknown-unknown
fi

# 3. wasm-bindgen-cli, at exactly the version of the wasm-bindgen crate in Cargo.lock
#    (the CLI refuses modules built by another version).
want=$(awk '$0 == "name = \"wasm-bindgen\"" { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
[ -n "$want" ] || die "no wasm-bindgen entry in Cargo.lock"
have=$( (wasm-bindgen --version 2>/dev/null || true) | awk '{ print $2 }')
if [ "$have" = "$want" ]; then
  say "present: wasm-bindgen-cli $have"
else
  say "installing: cargo install wasm-bindgen-cli --version $want --locked (found: ${have:-none}; takes a few minutes)"
  if ! cargo install wasm-bindgen-cli --version "$want" --locked; then
    # The CLI's own Cargo.lock can pin a dependency the registry no longer serves (seen:
    # webpki-roots 1.0.11). The same CLI version with freshly resolved dependencies is
    # equivalent for our use (it only reads and writes files).
    say "the locked install failed (a pinned dependency of wasm-bindgen-cli cannot be resolved): retrying without --locked"
    cargo install wasm-bindgen-cli --version "$want"
  fi
  hash -r
  have=$( (wasm-bindgen --version 2>/dev/null || true) | awk '{ print $2 }')
  [ "$have" = "$want" ] || die "installed wasm-bindgen-cli $want, but the wasm-bindgen on PATH is ${have:-missing} (put ~/.cargo/bin first on PATH)"
fi

# 4. s3s-fs, a small S3-compatible server on a folder, for the object-storage tests
#    (scripts/services.sh). Pinned; the same fallback as above when its lock cannot be resolved.
s3s_want=0.14.1
if (s3s-fs --version 2>/dev/null || true) | grep -q "$s3s_want"; then
  say "present: s3s-fs $s3s_want"
else
  say "installing: cargo install s3s-fs --version $s3s_want --features binary --locked (takes a few minutes)"
  if ! cargo install s3s-fs --version "$s3s_want" --features binary --locked; then
    say "the locked install failed: retrying without --locked"
    cargo install s3s-fs --version "$s3s_want" --features binary
  fi
  hash -r
  command -v s3s-fs >/dev/null || die "installed s3s-fs, but it is not on PATH (put ~/.cargo/bin first on PATH)"
fi

# 5. JavaScript packages, from package-lock.json exactly. npm writes node_modules/.package-lock.json
#    at every install: an older one means the lock file changed since.
if [ ! -f node_modules/.package-lock.json ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  say "installing: npm ci (node_modules is missing or older than package-lock.json)"
  npm ci --no-audit --no-fund
else
  say "present: node_modules (up to date with package-lock.json)"
fi

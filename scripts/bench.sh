#!/usr/bin/env bash
# `npm run bench`: the benchmark programs (not tests). Default: `pharos bench gls`; extra
# arguments go to it (e.g. `npm run bench -- --run A`).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
step "cargo build --release -p pharos-cli"
cargo build --release -p pharos-cli
step "pharos bench gls $*"
exec "$PHAROS_BIN" bench gls "$@"

#!/usr/bin/env bash
# Crash soak of `pharos serve` (a benchmark-style program, not part of `npm test`): kills the
# server with SIGKILL N times (default 200) while two clients stream scene updates and one
# uploads fragments; after each kill checks PRAGMA integrity_check and, after a restart,
# every acknowledged revision and fragment. Prints the totals. Usage: scripts/crash-soak.sh [N]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
n="${1:-200}"
step "crash soak: $n SIGKILLs of pharos serve"
PHAROS_CRASH_ITERS="$n" cargo test --release -p pharos-cli --test serve_crash -- --nocapture

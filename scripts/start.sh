#!/usr/bin/env bash
# `npm start`: install what is missing, build, then serve the app on http://localhost:8080.
# Extra arguments go to `pharos serve` (e.g. `npm start -- --port 9000`).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
bash scripts/bootstrap.sh
bash scripts/build.sh
# Fragments and scenes are kept in ./data (git-ignored); PHAROS_DATA picks another folder.
data="${PHAROS_DATA:-$ROOT/data}"
step "pharos serve --port 8080 --data $data"
exec "$PHAROS_BIN" serve --port 8080 --data "$data" "$@"

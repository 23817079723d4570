#!/usr/bin/env bash
# A benchmark (not a test): scene writes and fragment reads per second of `pharos serve` on
# each storage backend, side by side in one run: the data folder (SQLite + blob files) and
# PostgreSQL + S3 (a throwaway PostgreSQL and s3s-fs from scripts/services.sh, on loopback).
# Extra arguments go to `pharos bench serve` (e.g. --clients 100 --seconds 20).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
step "cargo build --release -p pharos-cli"
cargo build --release -p pharos-cli
step "pharos bench serve: data folder vs PostgreSQL + S3"
# shellcheck disable=SC2016 # expanded by the inner shell, once services.sh has set them
exec bash scripts/services.sh bash -c '"$0" bench serve --clients 32 --seconds 10 \
  --mix scene-writes --mix fragment-reads \
  --storage "" --storage "--database $PHAROS_TEST_POSTGRES --blobs s3://$PHAROS_TEST_S3_BUCKET/bench" "$@"' \
  "$PHAROS_BIN" "$@"

#!/usr/bin/env bash
# Runs a command with a real PostgreSQL and a real S3-compatible server (s3s-fs) of its own,
# started in a temporary folder on free loopback ports and stopped afterwards:
#
#   bash scripts/services.sh cargo test -p pharos-cli --test serve_cluster
#
# The command sees, exported:
#   PHAROS_TEST_POSTGRES   postgres://pharos@127.0.0.1:PORT/postgres (a superuser, trust auth:
#                          tests create a database each)
#   PHAROS_TEST_S3_BUCKET  an empty bucket (tests use a prefix each)
#   AWS_ENDPOINT_URL, AWS_ACCESS_KEY_ID, AWS_SECRET_ACCESS_KEY, AWS_REGION, AWS_ALLOW_HTTP
#   PHAROS_REQUIRE_SERVICES=1 (the tests fail, rather than skip, where these are missing)
#
# PostgreSQL: the initdb / pg_ctl binaries on PATH or of the newest /usr/lib/postgresql/*/bin
# (as root, run as the `postgres` user: initdb refuses root). s3s-fs: `cargo install s3s-fs
# --version 0.14.1 --features binary` (scripts/bootstrap.sh installs both).
# The cluster runs with fsync off: it is thrown away at the end, and the crash tests kill
# Pharos servers, never the database.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

say() { printf 'services: %s\n' "$*" >&2; }
die() { say "error: $*"; exit 1; }

[ $# -gt 0 ] || die "usage: bash scripts/services.sh COMMAND [ARGS...]"
# A missing PostgreSQL or s3s-fs is an error; with PHAROS_REQUIRE_SERVICES=0 (set by hand) the
# command runs without them, and the storage tests skip loudly.
command_line=("$@")
missing() {
  if [ "${PHAROS_REQUIRE_SERVICES:-}" = 0 ]; then
    say "warning: $* -- running without PostgreSQL and S3 (PHAROS_REQUIRE_SERVICES=0)"
    exec "${command_line[@]}"
  fi
  die "$*"
}

pg_bin=""
if command -v pg_ctl >/dev/null && command -v initdb >/dev/null; then
  pg_bin=$(dirname "$(command -v pg_ctl)")
else
  pg_bin=$(ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -n 1 || true)
fi
[ -n "$pg_bin" ] && [ -x "$pg_bin/initdb" ] ||
  missing "PostgreSQL's initdb / pg_ctl not found (Debian: apt-get install postgresql; scripts/bootstrap.sh does it as root)"
command -v s3s-fs >/dev/null ||
  missing "s3s-fs not found (cargo install s3s-fs --version 0.14.1 --features binary; scripts/bootstrap.sh does it)"

free_port() {
  node -e 'const s = require("net").createServer().listen(0, "127.0.0.1", () => { console.log(s.address().port); s.close(); });'
}
port_open() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

dir=$(mktemp -d "${TMPDIR:-/tmp}/pharos-services.XXXXXX")
as_pg=()
if [ "$(id -u)" = 0 ]; then
  id postgres >/dev/null 2>&1 || die "running as root, and there is no postgres user to run PostgreSQL as"
  chown postgres "$dir"
  as_pg=(runuser -u postgres --)
fi
s3_pid=""
cleanup() {
  local rc=$?
  if [ -f "$dir/pg/PG_VERSION" ]; then
    "${as_pg[@]}" "$pg_bin/pg_ctl" -D "$dir/pg" -m immediate -w stop >/dev/null 2>&1 || true
  fi
  [ -z "$s3_pid" ] || kill "$s3_pid" 2>/dev/null || true
  [ -z "$s3_pid" ] || wait "$s3_pid" 2>/dev/null || true
  rm -rf "$dir"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# PostgreSQL: a fresh cluster, superuser `pharos`, trust on loopback, socket in the folder.
pg_port=$(free_port)
"${as_pg[@]}" "$pg_bin/initdb" -D "$dir/pg" -U pharos --auth=trust -E UTF8 --no-sync >"$dir/initdb.log" 2>&1 ||
  { cat "$dir/initdb.log" >&2; die "initdb failed"; }
"${as_pg[@]}" "$pg_bin/pg_ctl" -D "$dir/pg" -l "$dir/pg/server.log" -w -t 60 \
  -o "-p $pg_port -k $dir -c listen_addresses=127.0.0.1 -c fsync=off -c max_connections=300" start >/dev/null ||
  { cat "$dir/pg/server.log" >&2; die "PostgreSQL did not start"; }
say "PostgreSQL $("$pg_bin/postgres" --version | awk '{print $3}') on 127.0.0.1:$pg_port"

# s3s-fs: buckets are folders under its root.
s3_port=$(free_port)
mkdir -p "$dir/s3/pharos-test"
export AWS_ACCESS_KEY_ID=pharos-test AWS_SECRET_ACCESS_KEY=pharos-test-secret AWS_REGION=us-east-1
s3s-fs --host 127.0.0.1 --port "$s3_port" --access-key "$AWS_ACCESS_KEY_ID" \
  --secret-key "$AWS_SECRET_ACCESS_KEY" "$dir/s3" >"$dir/s3.log" 2>&1 &
s3_pid=$!
for _ in $(seq 1 200); do
  port_open "$s3_port" && break
  kill -0 "$s3_pid" 2>/dev/null || { cat "$dir/s3.log" >&2; die "s3s-fs exited"; }
  sleep 0.05
done
port_open "$s3_port" || die "s3s-fs did not open 127.0.0.1:$s3_port"
say "s3s-fs on 127.0.0.1:$s3_port"

export PHAROS_TEST_POSTGRES="postgres://pharos@127.0.0.1:$pg_port/postgres"
export PHAROS_TEST_S3_BUCKET=pharos-test
export AWS_ENDPOINT_URL="http://127.0.0.1:$s3_port" AWS_ALLOW_HTTP=true
export PHAROS_REQUIRE_SERVICES=1
"$@"

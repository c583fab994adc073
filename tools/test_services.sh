#!/usr/bin/env bash
# Run a command with the services the tests need (make test; issue 13, docs/decisions.md D33):
# - Debian's postgresql and chromium, installed with apt-get when missing (apt-get update first;
#   nothing is done when both are there);
# - a throw-away PostgreSQL server: initdb as the postgres user in a fresh temp folder, started on
#   127.0.0.1 at a free port with trust authentication, database polywear_test; its URL exported
#   as POLYWEAR_TEST_PG_URL for the pytest fixture (test/conftest.py); stopped and removed when
#   the command ends (also on failure or Ctrl-C).
# Usage: tools/test_services.sh <command...>
set -euo pipefail

need=()
pg_bin=""
for d in /usr/lib/postgresql/*/bin; do
  if [[ -x "$d/initdb" && -x "$d/pg_ctl" ]]; then pg_bin="$d"; fi
done
[[ -n "$pg_bin" ]] || need+=(postgresql)
[[ -x /usr/bin/chromium ]] || need+=(chromium)
if (( ${#need[@]} )); then
  echo "test services: apt-get install ${need[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >/dev/null
  apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
  for d in /usr/lib/postgresql/*/bin; do
    if [[ -x "$d/initdb" && -x "$d/pg_ctl" ]]; then pg_bin="$d"; fi
  done
fi

run_as_pg() {
  if [[ $(id -u) -eq 0 ]]; then runuser -u postgres -- "$@"; else "$@"; fi
}

pg_dir=$(mktemp -d /tmp/polywear-pg.XXXXXX)
chmod 755 "$pg_dir"
[[ $(id -u) -eq 0 ]] && chown postgres:postgres "$pg_dir"
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')

stop_pg() {
  run_as_pg "$pg_bin/pg_ctl" -D "$pg_dir/data" -m immediate stop >/dev/null 2>&1 || true
  rm -rf "$pg_dir"
}
trap stop_pg EXIT

run_as_pg "$pg_bin/initdb" -D "$pg_dir/data" -U postgres -A trust -E UTF8 >"$pg_dir/initdb.log" 2>&1 \
  || { cat "$pg_dir/initdb.log" >&2; exit 1; }
run_as_pg "$pg_bin/pg_ctl" -D "$pg_dir/data" -l "$pg_dir/server.log" -w -t 60 \
  -o "-c listen_addresses=127.0.0.1 -p $port -k $pg_dir -c fsync=on -c max_connections=100" \
  start >/dev/null || { cat "$pg_dir/server.log" >&2; exit 1; }
run_as_pg "$pg_bin/createdb" -h 127.0.0.1 -p "$port" -U postgres polywear_test
export POLYWEAR_TEST_PG_URL="postgresql+psycopg://postgres@127.0.0.1:$port/polywear_test"
export POLYWEAR_TEST_PG_BIN="$pg_bin"
echo "test services: PostgreSQL $("$pg_bin/postgres" --version | awk '{print $3}') at 127.0.0.1:$port" >&2
"$@"

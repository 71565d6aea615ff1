#!/usr/bin/env bash
# A throwaway PostgreSQL server for the tests: `scripts/postgres-server.sh start DIR`
# makes a cluster in DIR (initdb, trust authentication, no TCP: a Unix socket in DIR),
# starts it and prints the URL to give microsim (postgresql:///postgres?host=DIR...);
# `scripts/postgres-server.sh stop DIR` stops it. As root it runs the server as the
# postgres user (PostgreSQL refuses to run as root), so DIR's parent folders must let
# that user through (scripts/test.sh makes DIR under a mktemp folder it opens to all).
# Debian's postgresql package.
set -euo pipefail
cmd=${1:?start|stop} dir=${2:?folder}
bin=$(ls -d /usr/lib/postgresql/*/bin | sort -V | tail -1)
as_server() {
  if [ "$(id -u)" -eq 0 ]; then runuser -u postgres -- "$@"; else "$@"; fi
}
user=$(if [ "$(id -u)" -eq 0 ]; then echo postgres; else id -un; fi)
case $cmd in
  start)
    mkdir -p "$dir"
    [ "$(id -u)" -eq 0 ] && chown postgres: "$dir"
    as_server "$bin/initdb" -D "$dir/data" -A trust -U "$user" --no-sync >"$dir/initdb.log" 2>&1 ||
      { cat "$dir/initdb.log" >&2; exit 1; }
    as_server "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 60 \
      -o "-k $dir -c listen_addresses='' -c fsync=off" start >/dev/null ||
      { cat "$dir/server.log" >&2; exit 1; }
    echo "postgresql:///postgres?host=$dir&user=$user"
    ;;
  stop)
    as_server "$bin/pg_ctl" -D "$dir/data" -m fast -w stop >/dev/null
    ;;
  *) echo "usage: $0 start|stop DIR" >&2; exit 2 ;;
esac

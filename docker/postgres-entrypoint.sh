#!/bin/sh
# docker/Dockerfile.postgres's start: initdb at the first start (the superuser `pingpong` with
# the password $PINGPONG_DB_PASSWORD, scram-sha-256 over TCP; trust on the container's own
# socket, in /tmp, only), the database `pingpong`, then the server on every address of the
# container.
set -eu
bin=/usr/lib/postgresql/15/bin
if [ ! -s "$PGDATA/PG_VERSION" ]; then
  : "${PINGPONG_DB_PASSWORD:?set PINGPONG_DB_PASSWORD}"
  pwfile=$(mktemp)
  printf '%s\n' "$PINGPONG_DB_PASSWORD" > "$pwfile"
  "$bin/initdb" -D "$PGDATA" -U pingpong --pwfile="$pwfile" --encoding=UTF8 \
    --auth-local=trust --auth-host=scram-sha-256
  rm -f "$pwfile"
  echo "host all all all scram-sha-256" >> "$PGDATA/pg_hba.conf"
  "$bin/pg_ctl" -D "$PGDATA" -w start -o "-c listen_addresses='' -k /tmp"
  "$bin/createdb" -h /tmp -U pingpong pingpong
  "$bin/pg_ctl" -D "$PGDATA" -w stop
fi
exec "$bin/postgres" -D "$PGDATA" -c listen_addresses='*' -k /tmp

# docker compose -f docker/compose.yaml up -d   (from the repository's root)
# The database lives in the named volume pingpong-data (/var/lib/pingpong/pingpong.db inside);
# back it up while running with:
#   docker compose -f docker/compose.yaml exec pingpong \
#     sqlite3 /var/lib/pingpong/pingpong.db ".backup /var/lib/pingpong/backup.db"
# (the runtime image has the sqlite3 shell for this; docs/operations.md has more).
#
# Several servers on one PostgreSQL (issue 20), the "cluster" profile:
#   PINGPONG_COACH_TOKEN=… PINGPONG_DB_PASSWORD=… \
#     docker compose -f docker/compose.yaml --profile cluster up -d db pingpong-a pingpong-b
# A PostgreSQL 15 (docker/Dockerfile.postgres, volume pingpong-pg) and two servers on it, on
# 127.0.0.1:8081 and :8082: a match started on either is watched, steered and queried on both.
# Put a reverse proxy in front of both (docs/operations.md, "Several servers").
services:
  pingpong:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: pingpong:latest
    ports:
      - "127.0.0.1:8080:8080"   # loopback only; put a TLS proxy in front to expose it
    environment:
      PINGPONG_COACH_TOKEN: "${PINGPONG_COACH_TOKEN:?set PINGPONG_COACH_TOKEN to the coach token}"
    volumes:
      - pingpong-data:/var/lib/pingpong
    restart: unless-stopped
    stop_signal: SIGTERM
    stop_grace_period: 30s

  db:
    profiles: [cluster]
    build:
      context: ..
      dockerfile: docker/Dockerfile.postgres
    environment:
      PINGPONG_DB_PASSWORD: "${PINGPONG_DB_PASSWORD:?set PINGPONG_DB_PASSWORD}"
    volumes:
      - pingpong-pg:/var/lib/postgresql/data
    restart: unless-stopped

  pingpong-a: &cluster-server
    profiles: [cluster]
    image: pingpong:latest
    build:
      context: ..
      dockerfile: docker/Dockerfile
    depends_on:
      db:
        condition: service_healthy
    environment:
      PINGPONG_COACH_TOKEN: "${PINGPONG_COACH_TOKEN:?set PINGPONG_COACH_TOKEN to the coach token}"
      PGPASSWORD: "${PINGPONG_DB_PASSWORD:?set PINGPONG_DB_PASSWORD}"  # never in the URL
    entrypoint: ["pingpong", "serve", "--host", "0.0.0.0", "--port", "8080",
                 "--db", "postgresql://pingpong@db:5432/pingpong",
                 "--web", "/usr/share/pingpong/web"]
    ports:
      - "127.0.0.1:8081:8080"
    restart: unless-stopped
    stop_signal: SIGTERM
    stop_grace_period: 30s

  pingpong-b:
    <<: *cluster-server
    ports:
      - "127.0.0.1:8082:8080"

volumes:
  pingpong-data:
  pingpong-pg:

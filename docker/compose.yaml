# docker compose -f docker/compose.yaml up -d   (from the repository's root)
# The database lives in the named volume pingpong-data (/var/lib/pingpong/pingpong.db inside);
# back it up while running with:
#   docker compose -f docker/compose.yaml exec pingpong \
#     sqlite3 /var/lib/pingpong/pingpong.db ".backup /var/lib/pingpong/backup.db"
# (the runtime image has the sqlite3 shell for this; docs/operations.md has more).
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

volumes:
  pingpong-data:

# pingpong's server in a container (issue 10). Build from the repository's root:
#   docker build -f docker/Dockerfile -t pingpong .
# No Docker engine runs on the project's own machines, so this file is kept in step with the
# README's scripts by using them: the build stage installs with scripts/setup.sh (the same
# script as the README's two commands) and the runtime stage with its runtime list
# (PINGPONG_SETUP=runtime); tests/docker/check_runtime_deps.sh checks that list against the
# libraries the built binary links, in every test run.

FROM debian:bookworm AS build
WORKDIR /src
COPY scripts/setup.sh scripts/setup.sh
RUN bash scripts/setup.sh run \
 && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake --preset release -DPINGPONG_BUILD_BENCH=OFF \
 && cmake --build build-release --target pingpong

FROM debian:bookworm-slim AS runtime
COPY scripts/setup.sh /tmp/setup.sh
RUN PINGPONG_SETUP=runtime bash /tmp/setup.sh && rm -rf /var/lib/apt/lists/* /tmp/setup.sh \
 && useradd --system --create-home --home-dir /var/lib/pingpong --shell /usr/sbin/nologin pingpong
COPY --from=build /src/build-release/bin/pingpong /usr/local/bin/pingpong
COPY --from=build /src/web /usr/share/pingpong/web
USER pingpong
WORKDIR /var/lib/pingpong
VOLUME /var/lib/pingpong
EXPOSE 8080
# The coach token: set PINGPONG_COACH_TOKEN (compose.yaml requires it); without it the server
# makes one and prints it in the dashboard URL (docker logs).
HEALTHCHECK --interval=30s --timeout=3s --start-period=10s --retries=3 \
  CMD curl -fsS http://127.0.0.1:8080/api/health || exit 1
STOPSIGNAL SIGTERM
ENTRYPOINT ["pingpong", "serve", "--host", "0.0.0.0", "--port", "8080", \
            "--db", "/var/lib/pingpong/pingpong.db", "--web", "/usr/share/pingpong/web"]

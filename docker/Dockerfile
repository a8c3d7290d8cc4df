# wingbeat-server in a container (Debian 12, the same packages as scripts/setup.sh).
# Not built in CI: our build machines have no Docker engine. Build: docker build -f docker/Dockerfile .
FROM debian:12 AS build
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends \
      build-essential cmake ninja-build lld pkg-config git libeigen3-dev nlohmann-json3-dev \
      libvalijson-dev \
      libsqlite3-dev libcpp-httplib-dev libssl-dev libgtest-dev libgmock-dev libbenchmark-dev \
      libfftw3-dev libosmesa6-dev libpng-dev libfreetype-dev fonts-dejavu-core \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN cmake --preset release -DWB_BUILD_TESTS=OFF -DWB_BUILD_BENCH=OFF \
    && cmake --build --preset release -j"$(nproc)" --target wingbeat-server wingbeat wingbeat-render

FROM debian:12-slim
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends \
      libsqlite3-0 libcpp-httplib0.11 libssl3 curl libfftw3-double3 libgomp1 libosmesa6 libpng16-16 libfreetype6 \
      fonts-dejavu-core \
    && rm -rf /var/lib/apt/lists/* && useradd --system --home /data wingbeat
COPY --from=build /src/build/release/server/wingbeat-server /opt/wingbeat/server/wingbeat-server
COPY --from=build /src/build/release/engine/wingbeat /opt/wingbeat/engine/wingbeat
COPY --from=build /src/build/release/engine/wingbeat-render /opt/wingbeat/engine/wingbeat-render
COPY web /opt/wingbeat/web
USER wingbeat
VOLUME /data
EXPOSE 8080
HEALTHCHECK CMD curl -fsS http://127.0.0.1:8080/healthz || exit 1
# inside a container the service must listen on all interfaces; set a token for anything
# reachable from outside the host (WINGBEAT_TOKEN or --token-file)
ENTRYPOINT ["/opt/wingbeat/server/wingbeat-server", "--listen", "0.0.0.0:8080", "--data", "/data", \
            "--web", "/opt/wingbeat/web"]

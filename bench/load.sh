#!/usr/bin/env bash
# Bounded load test of wingbeat-server on 127.0.0.1 (results in docs/PERFORMANCE.md):
#   bench/load.sh [connections] [seconds] [tiny runs]
# Builds the release tree if needed, starts a server with a fresh data folder (2 workers,
# synchronous=FULL as always), runs bench/load_client.cpp's phases and prints its JSON.
set -euo pipefail
cd "$(dirname "$0")/.."
conns="${1:-8}"; secs="${2:-10}"; tiny="${3:-3000}"
[ -x build/release/bench/wb_load ] || scripts/build.sh release
data=$(mktemp -d /tmp/wb-load-XXXXXX)
port=$((20000 + RANDOM % 20000))
build/release/server/wingbeat-server --listen "127.0.0.1:$port" --data "$data" --quiet \
  --max-queued 100000 >"$data/stdout" 2>"$data/server.log" &
pid=$!
trap 'kill $pid 2>/dev/null; wait $pid 2>/dev/null; rm -rf "$data"' EXIT
for _ in $(seq 100); do curl -fsS "http://127.0.0.1:$port/readyz" >/dev/null 2>&1 && break; sleep 0.1; done
echo "# $(date -u +%FT%TZ) $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
build/release/bench/wb_load --port "$port" --connections "$conns" --seconds "$secs" --tiny-runs "$tiny"
kill -TERM $pid; wait $pid || true
grep -v "^$" "$data/server.log" | tail -3

#!/usr/bin/env bash
# Bounded load test of wingbeat-server on 127.0.0.1 (results in docs/PERFORMANCE.md):
#   bench/load.sh [connections] [seconds] [tiny runs]
# Builds the release tree if needed. Two servers, each on a fresh data folder with 2 workers
# and synchronous=FULL as always:
#   1. the default server: every phase of bench/load_client.cpp (GET and POST while both
#      workers simulate, then tiny runs end to end);
#   2. the baseline: the same end-to-end phase with --max-commit-batch 1 (one commit per
#      write operation, i.e. without group commit), measured in the same run for the ratio;
#   3. both again with every commit made 4 ms slower (--bench-commit-latency-ms 4), which
#      emulates the ~240 commits/s disk of SERVICE.md (fsync is ~0.2 ms on our VMs).
set -euo pipefail
cd "$(dirname "$0")/.."
conns="${1:-8}"; secs="${2:-10}"; tiny="${3:-3000}"
[ -x build/release/bench/wb_load ] || scripts/build.sh release
pid=""; data=""
start_server() {
  data=$(mktemp -d /tmp/wb-load-XXXXXX)
  port=$((20000 + RANDOM % 20000))
  build/release/server/wingbeat-server --listen "127.0.0.1:$port" --data "$data" --quiet \
    --max-queued 100000 "$@" >"$data/stdout" 2>"$data/server.log" &
  pid=$!
  for _ in $(seq 100); do curl -fsS "http://127.0.0.1:$port/readyz" >/dev/null 2>&1 && break; sleep 0.1; done
}
stop_server() {
  kill -TERM "$pid"; wait "$pid" || true
  grep -v "^$" "$data/server.log" | tail -2 >&2
  rm -rf "$data"; pid=""
}
trap '[ -n "$pid" ] && kill $pid 2>/dev/null; true' EXIT
echo "# $(date -u +%FT%TZ) $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "## group commit (default)"
start_server
build/release/bench/wb_load --port "$port" --connections "$conns" --seconds "$secs" --tiny-runs "$tiny"
stop_server
echo "## baseline: one commit per write operation (--max-commit-batch 1)"
start_server --max-commit-batch 1
build/release/bench/wb_load --port "$port" --phase e2e --connections "$conns" --tiny-runs "$tiny"
stop_server
slow=$((tiny / 2))
echo "## slow disk emulated (4 ms per commit), group commit"
start_server --bench-commit-latency-ms 4
build/release/bench/wb_load --port "$port" --phase e2e --connections "$conns" --tiny-runs "$slow"
stop_server
echo "## slow disk emulated (4 ms per commit), one commit per operation"
start_server --bench-commit-latency-ms 4 --max-commit-batch 1
build/release/bench/wb_load --port "$port" --phase e2e --connections "$conns" --tiny-runs "$slow"
stop_server

#!/usr/bin/env bash
# The README's first command: installs what is missing, builds, and starts wingbeat-server on
# its embedded default: http://127.0.0.1:8080/, data (SQLite database and artifacts) in ./var,
# one engine worker per core. Once the server is ready it submits one demo run (the blowfly of
# seed 002) and prints where to look. Ctrl-C stops the server cleanly (a second Ctrl-C at once).
# Arguments are passed to wingbeat-server (e.g. --listen 127.0.0.1:9090, --workers 1).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh release
listen=127.0.0.1:8080
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  case "${args[$i]}" in
    --listen) listen="${args[$((i + 1))]}" ;;
    --listen=*) listen="${args[$i]#--listen=}" ;;
  esac
done
url="http://$listen"
mkdir -p var
(
  for _ in $(seq 100); do
    if curl -fsS "$url/readyz" >/dev/null 2>&1; then
      loc=$(curl -fsS -D - -o /dev/null -X POST "$url/v1/runs" -H 'Content-Type: application/json' \
        -H 'Idempotency-Key: demo-blowfly-lehmann' -d '{"preset": "blowfly-lehmann"}' |
        tr -d '\r' | sed -n 's/^Location: //p')
      echo "demo run submitted: $url$loc   (result: $url$loc/result)"
      echo "in a browser: $url/#/runs/${loc##*/}   (runs, new run form, sweeps, presets: $url/)"
      echo "try: curl $url/v1/presets   |   curl '$url/v1/runs?limit=5'   |   docs/API.md"
      exit 0
    fi
    sleep 0.1
  done
  echo "demo: the server did not become ready at $url" >&2
) &
exec build/release/server/wingbeat-server --data var --web web "$@"

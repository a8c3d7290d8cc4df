#!/usr/bin/env bash
# Fails when an engine layer includes a header of a layer to its right (DESIGN.md):
# core <- model <- kinematics <- aero <- cfd <- structure <- fsi <- flight <- energetics <- study <- render <- report
# <- cli
# (render uses core only: it draws plain data; report turns result documents into figures)
set -euo pipefail
cd "$(dirname "$0")/../engine"
order=(core model kinematics aero cfd structure fsi flight energetics study render report cli)
rank() { local i; for i in "${!order[@]}"; do [ "${order[$i]}" = "$1" ] && echo "$i" && return; done; echo -1; }
bad=0
for layer in "${order[@]}"; do
  r=$(rank "$layer")
  while IFS= read -r line; do
    file=${line%%:*}
    inc=$(sed -E 's/.*#include "([a-z_]+)\/.*/\1/' <<<"$line")
    ri=$(rank "$inc")
    if [ "$ri" -gt "$r" ]; then
      echo "layer violation: $file includes $inc/ (a layer to the right of $layer/)"
      bad=1
    fi
  done < <(grep -HE '#include "[a-z_]+/' "$layer"/*.hpp "$layer"/*.cpp 2>/dev/null || true)
done
# render draws plain data: it includes core/ and itself only
if grep -HE '#include "(model|kinematics|aero|cfd|structure|fsi|flight|energetics|study)/' render/* 2>/dev/null; then
  echo "layer violation: render/ includes a physics or study layer (it draws plain data)"
  bad=1
fi
# nothing in engine/ below study includes JSON or HTTP code
if grep -lE '#include <(nlohmann|httplib|sqlite3)' core/* model/* kinematics/* aero/* cfd/* structure/* fsi/* flight/* energetics/* render/* 2>/dev/null; then
  echo "layer violation: JSON/HTTP/SQLite included below study/"
  bad=1
fi
# server/: store <- queue <- workers <- api <- http <- main.cpp; only http/ includes httplib.h;
# the engine is reached through study/ and report/ only
cd ../server
sorder=(store queue workers api http)
srank() { local i; for i in "${!sorder[@]}"; do [ "${sorder[$i]}" = "$1" ] && echo "$i" && return; done; echo -1; }
for layer in "${sorder[@]}"; do
  r=$(srank "$layer")
  while IFS= read -r line; do
    file=${line%%:*}
    inc=$(sed -E 's/.*#include "([a-z_]+)\/.*/\1/' <<<"$line")
    ri=$(srank "$inc")
    if [ "$ri" -gt "$r" ]; then
      echo "layer violation: server/$file includes $inc/ (a layer to the right of $layer/)"
      bad=1
    fi
    case "$inc" in
      core|model|kinematics|aero|cfd|structure|fsi|flight|energetics|render|cli)
        if [ "$inc" != core ] || ! grep -q 'core/error.hpp' <<<"$line"; then
          echo "layer violation: server/$file includes engine/$inc/ (the server uses study/ and report/ only)"
          bad=1
        fi ;;
    esac
  done < <(grep -HE '#include "[a-z_]+/' "$layer"/*.hpp "$layer"/*.cpp 2>/dev/null || true)
done
if grep -lE '#include <httplib' --include='*.?pp' -r . | grep -v '^./http/'; then
  echo "layer violation: httplib.h included outside server/http/"
  bad=1
fi
[ "$bad" -eq 0 ] && echo "layers: ok"
exit "$bad"

#!/usr/bin/env bash
# Installs what wingbeat needs to build and test on Debian 12, and nothing that is already
# there. Safe to run again. Uses sudo when not root.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build lld pkg-config git
  libeigen3-dev nlohmann-json3-dev libvalijson-dev
  libsqlite3-dev sqlite3 libcpp-httplib-dev libssl-dev curl
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-format
  libfftw3-dev
  libosmesa6-dev libpng-dev libfreetype-dev fonts-dejavu-core
  chromium
)
# Node.js and npm drive the browser tests (playwright-core); a machine that has node already
# (e.g. from NodeSource, whose nodejs bundles npm) keeps it: Debian's npm would conflict
if ! command -v node >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all packages present"
fi

# browser-test packages (tests/web/package-lock.json), from the npm registry; never a browser
# download: the tests drive Debian's /usr/bin/chromium
if [ -f tests/web/package-lock.json ]; then
  if [ ! -d tests/web/node_modules/playwright-core ] ||
     [ tests/web/package-lock.json -nt tests/web/node_modules/.package-lock.json ]; then
    echo "setup: npm ci in tests/web"
    PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --prefix tests/web --no-audit --no-fund --loglevel=error
  fi
fi

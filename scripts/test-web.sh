#!/usr/bin/env bash
# The studio's web build in a real browser: installs Debian's Chromium and
# playwright-core (tests/web) when missing, builds the web version
# (scripts/build-web.sh), then tests/web/studio.mjs loads it from a localhost
# server in headless Chromium, drags a control point and takes screenshots
# (into target/studio-web-test, or the directory given).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x /usr/bin/chromium ]; then
    echo "installing Debian's chromium" >&2
    sudo=()
    [ "$(id -u)" -eq 0 ] || sudo=(sudo)
    "${sudo[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends chromium >/dev/null
fi
if [ ! -d tests/web/node_modules/playwright-core ]; then
    echo "installing playwright-core (npm ci --prefix tests/web)" >&2
    npm ci --prefix tests/web --no-audit --no-fund --loglevel=error
fi
bash scripts/build-web.sh
node tests/web/studio.mjs "$@"

#!/usr/bin/env bash
# What the browser test needs, installed when missing: Debian's chromium (apt, needs root or
# sudo) and playwright-core from the npm registry (pinned in package-lock.json).
set -euo pipefail
cd "$(dirname "$0")"
chromium="${WW_CHROMIUM:-/usr/bin/chromium}"
if [ ! -x "$chromium" ]; then
  sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo"
  echo "setup: installing Debian's chromium" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium >/dev/null
fi
if [ ! -f node_modules/playwright-core/package.json ]; then
  command -v npm >/dev/null || { echo "setup: npm not found (Debian: apt install npm)" >&2; exit 1; }
  echo "setup: npm ci (playwright-core)" >&2
  npm ci --no-audit --no-fund --silent
fi

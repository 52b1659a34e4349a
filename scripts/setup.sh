#!/usr/bin/env bash
# Installs everything raybeat and its tests need on Debian 12 (run as root).
#   scripts/setup.sh          system packages + npm + PyPI
#   RAYBEAT_SKIP_APT=1 ...    skip apt (packages already there)
set -euo pipefail
cd "$(dirname "$0")/.."

need() { command -v "$1" >/dev/null 2>&1 || { echo "setup: '$1' is required but not installed ($2)" >&2; exit 1; }; }
need cargo "Rust 1.85+ via rustup"
need node "Node.js 20+"
need npm "npm"
need python3 "Python 3.11"

if [ "${RAYBEAT_SKIP_APT:-0}" != 1 ]; then
  pkgs=$(grep -v '^\s*#' scripts/apt-packages.txt | grep -v '^\s*$' | tr '\n' ' ')
  missing=""
  for p in $pkgs; do dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"; done
  if [ -n "$missing" ]; then
    echo "setup: apt-get install$missing"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get install -y -q --no-install-recommends $missing
  fi
fi

if [ -f package-lock.json ]; then npm ci --no-audit --no-fund; else npm install --no-audit --no-fund; fi

if [ -s scripts/requirements.txt ]; then
  python3 -m pip install -q --disable-pip-version-check -r scripts/requirements.txt
fi
echo "setup: done"

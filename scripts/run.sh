#!/usr/bin/env bash
# The main job: install what is needed, build the page and the server, and start it with
# the embedded demo song. Extra arguments go to `raybeat serve` (e.g. --music DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
npm run build
exec cargo run --release --bin raybeat -- serve "$@"

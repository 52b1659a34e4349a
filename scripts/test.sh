#!/usr/bin/env bash
# The whole test suite: installs every dependency (scripts/setup.sh), then runs the Rust
# tests, the RTL lint and tests, and the web/browser tests. Each runner prints its own
# summary line; this script ends with one line per step and exits non-zero if any failed.
set -uo pipefail
cd "$(dirname "$0")/.."
# RAYBEAT_REQUIRE_GPU: the render tests fail (instead of skipping) without the lavapipe adapter.
# RAYBEAT_REQUIRE_MUSIC: the real-music tests fail (instead of skipping) without fluidsynth etc.
export NODEVICE_SELECT=1 CARGO_TERM_COLOR=never RAYBEAT_REQUIRE_GPU=1 RAYBEAT_REQUIRE_MUSIC=1
# A one-shot build gains nothing from incremental state, which took ~3 GB of disk.
export CARGO_INCREMENTAL=0

t_setup=$SECONDS
scripts/setup.sh || { echo "test: setup failed"; exit 1; }
t_setup=$((SECONDS - t_setup))

results=()
failed=0
step() {
  local name=$1; shift
  echo
  echo "=== $name: $*"
  local t0=$SECONDS
  if "$@"; then results+=("PASS  $name ($((SECONDS - t0)) s)")
  else results+=("FAIL  $name ($((SECONDS - t0)) s)"); failed=1; fi
}

step "cargo test" cargo test --no-fail-fast
if [ -f rtl/Makefile ]; then step "rtl lint+test" make -C rtl lint test; fi
if grep -q '"test"' package.json 2>/dev/null; then
  step "web build" npm run build
  # cargo test already built target/debug/raybeat (integration tests need the binary)
  [ -x target/debug/raybeat ] || step "server binary for the browser test" cargo build --bin raybeat
  step "web + browser tests" npm test
fi

echo
echo "=== summary"
echo "disk: $(df -h . | awk 'NR==2 {print $4 " free of " $2}'), target/: $(du -sh target 2>/dev/null | cut -f1)"
echo "setup (apt, npm, PyPI): $t_setup s; all steps: $SECONDS s"
printf '%s\n' "${results[@]}"
exit $failed

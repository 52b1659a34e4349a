#!/usr/bin/env bash
# Renders the Debian planetblupi-music-midi songs with fluidsynth + TimGM6mb into
# tests/data/generated/planetblupi/ (skipping those already there) and tiles the Amen
# break from npm supersonic-scsynth-samples 20 times into tests/data/generated/amen_x20.wav.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
out="$root/tests/data/generated"
mkdir -p "$out/planetblupi"
sf=/usr/share/sounds/sf2/TimGM6mb.sf2
for mid in /usr/share/planetblupi/music/*.mid; do
  wav="$out/planetblupi/$(basename "${mid%.mid}").wav"
  [ -f "$wav" ] || fluidsynth -ni -q -F "$wav" -r 44100 -g 0.6 "$sf" "$mid"
done
amen="$out/npm/node_modules/supersonic-scsynth-samples/samples/loop_amen.flac"
if [ ! -f "$amen" ]; then
  mkdir -p "$out/npm"
  (cd "$out/npm" && { [ -f package.json ] || npm init -y >/dev/null; } && npm install --no-audit --no-fund supersonic-scsynth-samples >/dev/null)
fi
[ -f "$out/amen_x20.wav" ] || sox "$amen" -b 16 "$out/amen_x20.wav" repeat 19
echo "rendered into $out"

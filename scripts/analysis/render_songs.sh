#!/usr/bin/env bash
# Real test music with exact ground truth, rendered into tests/data/generated/ (skipping what
# is already there):
# * the ten Debian planetblupi-music-midi songs, each cut to its first $SECONDS s
#   (trim_midi.py; they loop for 10-28 min) -> planetblupi/NAME.mid (the ground truth) and
#   rendered with fluidsynth + TimGM6mb -> planetblupi/NAME.wav;
# * the Amen break from npm supersonic-scsynth-samples tiled 20 times -> amen_x20.wav.
# Needs: fluidsynth timgm6mb-soundfont planetblupi-music-midi sox (apt), mido (PyPI), npm.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
out="$root/tests/data/generated"
seconds="${SECONDS_PER_SONG:-90}"
mkdir -p "$out/planetblupi"
sf=/usr/share/sounds/sf2/TimGM6mb.sf2
render_one() {
  local mid="$1" out="$2" sf="$3" seconds="$4"
  local name; name="$(basename "${mid%.mid}")"
  local cut="$out/planetblupi/$name.mid" wav="$out/planetblupi/$name.wav"
  [ -f "$wav" ] && [ -f "$cut" ] && return 0
  python3 "$TRIM_MIDI" "$mid" "$cut.tmp" --seconds "$seconds"
  fluidsynth -ni -q -F "$wav.tmp.wav" -r 44100 -g 0.6 "$sf" "$cut.tmp"
  mv "$cut.tmp" "$cut" && mv "$wav.tmp.wav" "$wav"
}
export -f render_one
export TRIM_MIDI="$root/scripts/analysis/trim_midi.py"
ls /usr/share/planetblupi/music/*.mid | xargs -P "$(nproc)" -I{} bash -c 'render_one "$@"' _ {} "$out" "$sf" "$seconds"
# the root package.json already installs the samples (npm ci); fetch them here only without it
amen="$root/node_modules/supersonic-scsynth-samples/samples/loop_amen.flac"
[ -f "$amen" ] || amen="$out/npm/node_modules/supersonic-scsynth-samples/samples/loop_amen.flac"
if [ ! -f "$amen" ]; then
  mkdir -p "$out/npm"
  (cd "$out/npm" && { [ -f package.json ] || npm init -y >/dev/null; } && npm install --no-audit --no-fund supersonic-scsynth-samples >/dev/null)
fi
[ -f "$out/amen_x20.wav" ] || sox "$amen" -b 16 "$out/amen_x20.wav" repeat 19
echo "rendered into $out"

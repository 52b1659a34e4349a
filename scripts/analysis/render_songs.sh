#!/usr/bin/env bash
# Real test music with exact ground truth, rendered into tests/data/generated/ (skipping what
# is already there):
# * the ten Debian planetblupi-music-midi songs, each cut to its first $SECONDS s
#   (trim_midi.py; they loop for 10-28 min) -> planetblupi/NAME.mid (the ground truth) and
#   rendered with fluidsynth + TimGM6mb -> planetblupi/NAME.wav;
# * the Amen break from npm supersonic-scsynth-samples tiled 20 times -> amen_x20.wav;
# * with --soundfonts, the same cut songs also rendered with MuseScore General and OPL3 FM
#   (the corpus's other two soundfonts) -> planetblupi-musescore/NAME.wav and
#   planetblupi-opl3/NAME.wav, for the soundfont invariance test (audio/soundfonts.rs).
#   FluidR3_GM stays out: it is reserved for the held-out evaluation (docs/analysis.md).
# Needs: fluidsynth timgm6mb-soundfont planetblupi-music-midi sox (apt), mido (PyPI), npm;
# --soundfonts also musescore-general-soundfont opl3-soundfont.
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
if [ "${1:-}" = --soundfonts ]; then
  render_sf() {
    local cut="$1" dir="$2" sf="$3" seconds="$4"
    local wav; wav="$dir/$(basename "${cut%.mid}").wav"
    [ -f "$wav" ] && return 0
    # dynamic sample loading: MuseScore General is an SF3 that would otherwise be decoded
    # whole at every start (the audio is the same); the trim drops the voices that linger
    # for 25 s at -94 dB after the music, as scripts/corpus/common.py does
    fluidsynth -ni -q -o synth.dynamic-sample-loading=1 -F "$wav.tmp.wav" -r 44100 -g 0.6 "$sf" "$cut"
    sox "$wav.tmp.wav" "$wav.cut.wav" trim 0 "$((seconds + 2))"
    rm "$wav.tmp.wav" && mv "$wav.cut.wav" "$wav"
  }
  export -f render_sf
  for pair in musescore:/usr/share/sounds/sf3/MuseScore_General_Full.sf3 opl3:/usr/share/sounds/sf2/OPL-3_FM_128M.sf2; do
    name="${pair%%:*}" sf="${pair#*:}"
    [ -f "$sf" ] || { echo "render_songs.sh: $sf missing (apt-get install musescore-general-soundfont opl3-soundfont)" >&2; exit 1; }
    mkdir -p "$out/planetblupi-$name"
    ls "$out"/planetblupi/*.mid | xargs -P "$(nproc)" -I{} bash -c 'render_sf "$@"' _ {} "$out/planetblupi-$name" "$sf" "$seconds"
  done
fi
echo "rendered into $out"

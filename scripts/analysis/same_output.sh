#!/bin/bash
# Do two raybeat builds give the same analysis? md5 of `analyze --json` and of `--frames`
# for every rendered song, the Amen loop and the demo, side by side (a speed change that
# claims "no output bit changes" is checked with this). Where the frames differ,
# frame_diff.py says in which fields and by how much.
#   scripts/analysis/same_output.sh OLD_BINARY NEW_BINARY
# Needs the rendered songs (scripts/test.sh renders them into tests/data/generated).
set -u
A=$1; B=$2
G=$(cd "$(dirname "$0")/../.." && pwd)/tests/data/generated
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
diffs=0
for w in "$G"/planetblupi/music*.wav "$G"/amen_x20.wav demo; do
  if [ "$w" = demo ]; then arg=--demo; else [ -f "$w" ] || continue; arg=$w; fi
  sums=()
  for k in 0 1; do
    b=$A; [ $k = 1 ] && b=$B
    j=$("$b" analyze "$arg" --json 2>/dev/null | md5sum | cut -c1-8)
    "$b" analyze "$arg" --frames "$tmp/$k.jsonl" >/dev/null 2>&1
    sums+=("$j/$(md5sum < "$tmp/$k.jsonl" | cut -c1-8)")
  done
  verdict=same
  [ "${sums[0]}" = "${sums[1]}" ] || { verdict=DIFFERENT; diffs=$((diffs + 1)); }
  echo "$(basename "$w") ${sums[0]} ${sums[1]} $verdict"
  [ $verdict = same ] || python3 "$(dirname "$0")/frame_diff.py" "$tmp/0.jsonl" "$tmp/1.jsonl"
done
echo "$diffs file(s) differ"
[ "$diffs" -eq 0 ]

#!/usr/bin/env bash
# Regenerates the DEM sample campaign's recordings (data/dem-campaign/README.md): the case
# T_1ball.toml at four rotation speeds, two releases each (insertion seeds 7 and 8), written by
# `damprig dem run`. Usage: data/dem-campaign/generate.sh [path/to/damprig]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
damprig="${1:-$here/../../build/tools/damprig}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$here/recordings"
for speed in 0.00 1.00 2.00 3.00; do
  for seed in 7 8; do
    case_file="$work/T_1ball_${speed}rps_s${seed}.toml"
    sed -e "s/^rotation_speed_rev_s = 0.0$/rotation_speed_rev_s = ${speed}/" -e "s/^seed = 7$/seed = ${seed}/" \
      "$here/T_1ball.toml" > "$case_file"
    "$damprig" dem run "$case_file" -o "$here/recordings/T-1ball_${speed}rps_s${seed}.h5" > /dev/null
  done
done
echo "generate.sh: 8 recordings in $here/recordings"

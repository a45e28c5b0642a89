#!/usr/bin/env bash
# Regenerates the DEM sample campaign (data/dem-campaign/README.md): the bed case B_4mm_soft.toml on
# the sample rig's beam (data/campaign/beam.toml) at 0, 0.5, 1 and 1.5 rev/s, two releases each
# (insertion seeds 7 and 8), recorded through the virtual rig's strain bridge, tacho and noise, with
# the empty-container runs and the static calibration. Usage: data/dem-campaign/generate.sh
# [path/to/damprig]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
damprig="${1:-$here/../../build/tools/damprig}"
rm -rf "$here/recordings"
"$damprig" synth dem-campaign "$here/B_4mm_soft.toml" --beam "$here/../campaign/beam.toml" -o "$here" \
  --speeds 0,0.5,1,1.5 --seeds 7,8 --damping-ratio 0.003 --empty-decay-s 5 --threads 2

#!/usr/bin/env bash
# Regenerates the DEM sample campaign (data/dem-campaign-one-ball/README.md): the case T_1ball.toml on the beam
# of beam.toml at 0, 1, 2 and 3 rev/s, two releases each (insertion seeds 7 and 8), recorded through
# the virtual rig's strain bridge, tacho and noise, with the empty-container runs and the static
# calibration. Usage: data/dem-campaign-one-ball/generate.sh [path/to/damprig]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
damprig="${1:-$here/../../build/tools/damprig}"
rm -rf "$here/recordings"
"$damprig" synth dem-campaign "$here/T_1ball.toml" --beam "$here/beam.toml" -o "$here" \
  --speeds 0,1,2,3 --seeds 7,8 --damping-ratio 0.003 --threads 2

#!/usr/bin/env bash
# The README's quick-start job on the sample campaign (data/campaign/): the static calibration, every
# decay of every recording reduced, the damping zones drawn, the beam characterised from the empty
# runs, and the campaign report written (build/demo/report/index.html). `cmake --build build --target demo`
# runs it as: data/campaign/demo.sh build/tools/damprig build/demo
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
damprig="${1:?usage: demo.sh DAMPRIG OUT}"
out="${2:?usage: demo.sh DAMPRIG OUT}"
mkdir -p "$out"
"$damprig" calibrate static "$here/calibration.csv" -o "$out/calibration.json"
"$damprig" reduce "$here/campaign.toml" --calibration "$out/calibration.json" -o "$out/results.h5" \
  --threads 2 | tee "$out/reduce.txt"
"$damprig" plot zones "$out/results.h5" -o "$out/zones.svg"
"$damprig" characterize "$here/campaign.toml" -o "$out/system.h5" > /dev/null
"$damprig" report "$out/results.h5" --system "$out/system.h5" -o "$out/report"

#!/usr/bin/env bash
# The README's calibration demo on the DEM sample campaign (data/dem-campaign/): the campaign
# reduced, the beam characterised from its empty runs, restitution and friction fitted to the decays
# at rest and at 1 rev/s, the held-out speeds predicted with their 95 % bands and checked against the
# measurement, the fit and the damping zones drawn, and the campaign report written with the
# calibration beside the measurement. `cmake --build build --target dem-demo` runs
# it as: data/dem-campaign/demo.sh build/tools/damprig build/dem-demo. Each step's output is kept
# beside its files (fit.txt, predict.txt), which the documentation's blocks are checked against.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
damprig="${1:?usage: demo.sh DAMPRIG OUT}"
out="${2:?usage: demo.sh DAMPRIG OUT}"
mkdir -p "$out"
rm -rf "$out/predict"
"$damprig" reduce "$here/campaign.toml" -o "$out/results.h5" --threads 2 > "$out/reduce.txt"
"$damprig" characterize "$here/campaign.toml" -o "$out/system.h5" > "$out/characterize.txt"
"$damprig" dem fit "$here/fit.toml" --results "$out/results.h5" --system "$out/system.h5" \
  -o "$out/fit.h5" --threads 2 | tee "$out/fit.txt"
"$damprig" dem predict "$out/fit.h5" "$here/sweep.toml" --system "$out/system.h5" \
  --results "$out/results.h5" -o "$out/predict" --threads 2 | tee "$out/predict.txt"
"$damprig" reduce "$out/predict/campaign.toml" -o "$out/predict/results.h5" > /dev/null
"$damprig" plot fit "$out/fit.h5" -o "$out/fit.svg" > /dev/null
"$damprig" plot zones "$out/results.h5" --beside "$out/predict/results.h5" \
  --beside-title "DEM, calibrated" --band "$out/predict/prediction.h5" -o "$out/zones.svg" > /dev/null
"$damprig" report "$out/results.h5" --system "$out/system.h5" --fit "$out/fit.h5" \
  --predict "$out/predict/results.h5" -o "$out/report" > /dev/null
echo "dem-demo: $out/fit.txt, $out/predict.txt, $out/fit.svg, $out/zones.svg, $out/report/index.html"

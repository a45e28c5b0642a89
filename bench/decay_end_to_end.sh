#!/bin/bash
# End-to-end time of `damprig decay` on a CSV of 10^6 samples (docs/performance.md, [8]): the file
# is written here (a 40 Hz decay at 10 kHz, zeta 0.002, with noise); `damprig import --list` reads
# it and no more, so the difference is the analysis.
set -euo pipefail
build=${1:?usage: bench/decay_end_to_end.sh BUILD_DIR [ROUNDS]}
rounds=${2:-3}
damprig="$build/tools/damprig"
csv=$(mktemp --suffix=.csv)
trap 'rm -f "$csv"' EXIT
awk 'BEGIN { srand(2); fs = 10000; w = 2 * 3.141592653589793 * 40; print "t,x";
  for (k = 0; k < 1000000; ++k) { t = k / fs;
    # a Gaussian sample from two uniform ones (Box-Muller)
    n = sqrt(-2 * log(1 - rand())) * cos(2 * 3.141592653589793 * rand());
    printf "%.5f,%.7g\n", t, exp(-0.002 * w * t) * cos(w * t) + 1e-3 * n } }' > "$csv"
for ((r = 1; r <= rounds; ++r)); do
  /usr/bin/time -f "round $r: decay %e s" "$damprig" decay "$csv" > /dev/null
  /usr/bin/time -f "round $r: reading only %e s" "$damprig" import --list "$csv" > /dev/null
done

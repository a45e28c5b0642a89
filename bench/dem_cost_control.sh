#!/usr/bin/env bash
# Cost control of a DEM calibration (docs/dem-fit.md, "Cost control"): data/dem/B_3mm.toml at rest
# with 1.5 s of decay, as shipped and with each lever (a softer modulus, a bed settled with other
# contact parameters, a coarser time step, the first cycles only), seeds 1 and 2; prints steps, wall time and zeta per
# cycle at 3.8, 3.3 and 3.0 mm. Usage: bench/dem_cost_control.sh [build folder] (about 7 min).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
damprig="$(cd "${1:-$root/build}" && pwd)/tools/damprig"
base="$root/data/dem/B_3mm.toml"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
mk() {  # name, then sed expressions
  local name=$1; shift
  sed "$@" -e 's/^decay_s = 2.0$/decay_s = 1.5/' -e 's/^rotation_speed_rev_s = 2.0$/rotation_speed_rev_s = 0.0/' "$base" > "$name.toml"
}
run() {  # name, then dem run options
  local name=$1; shift
  local t0 t1
  t0=$(date +%s.%N)
  "$damprig" dem run "$name.toml" -o "$name.h5" --json "$@" > "$name.json"
  t1=$(date +%s.%N)
  "$damprig" reduce "$name.h5" -o "$name.res.h5" > /dev/null 2>&1
  /usr/bin/python3 - "$name" "$t0" "$t1" <<'PY'
import json, sys, h5py, numpy as np
name, t0, t1 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
steps = json.load(open(name + ".json"))["steps"]
f = h5py.File(name + ".res.h5", "r")
g = f["decays"][list(f["decays"].keys())[0]]
a, z = g["amplitude_m"][:], g["damping_ratio"][:]
o = np.argsort(a)
at = [np.interp(np.log(x), np.log(a[o]), z[o], left=np.nan, right=np.nan) for x in (3.8e-3, 3.3e-3, 3.0e-3)]
print(f"{name}: {steps} steps, {t1 - t0:.1f} s, zeta at 3.8/3.3/3.0 mm: " + " ".join(f"{v:.5f}" for v in at))
PY
}
for s in 1 2; do
  mk "base_s$s" -e "s/^seed = 1$/seed = $s/"; run "base_s$s"
  mk "soft20_s$s" -e "s/^seed = 1$/seed = $s/" -e 's/^youngs_modulus_pa = 200e9$/youngs_modulus_pa = 20e9/'; run "soft20_s$s"
  mk "soft2_s$s" -e "s/^seed = 1$/seed = $s/" -e 's/^youngs_modulus_pa = 200e9$/youngs_modulus_pa = 2e9/'; run "soft2_s$s"
  # A bed settled with restitution 0.6, released with the case's 0.8 (a calibration's pattern).
  mk "settle06_s$s" -e 's/^decay_s = 2.0$/decay_s = 0.01/' -e "s/^seed = 1$/seed = $s/" \
    -e 's/^restitution_ball_ball = 0.8$/restitution_ball_ball = 0.6/' -e 's/^restitution_ball_wall = 0.8$/restitution_ball_wall = 0.6/'
  "$damprig" dem run "settle06_s$s.toml" -o "settle06_s$s.h5" --save-settled "bed06_s$s.h5" > /dev/null
  cp "base_s$s.toml" "reused_s$s.toml"; run "reused_s$s" --from-bed "bed06_s$s.h5"
  mk "coarse15_s$s" -e "s/^seed = 1$/seed = $s/" -e 's/^decay_s = 2.0$/decay_s = 1.5\ntime_step_factor = 1.5/'; run "coarse15_s$s"
  mk "coarse2_s$s" -e "s/^seed = 1$/seed = $s/" -e 's/^decay_s = 2.0$/decay_s = 1.5\ntime_step_factor = 2/'; run "coarse2_s$s"
done
mk cycles9 -e 's/^decay_s = 2.0$/decay_s = 1.5\ndecay_cycles = 9/'; run cycles9

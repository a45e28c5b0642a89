#!/usr/bin/env bash
# A calibration of a real PD's size (docs/performance.md): container B with 54 balls of 3 mm
# (data/dem/B_3mm.toml, restitution 0.8 and friction 0.3 as its truth) on the sample rig's beam
# (data/campaign/beam.toml), a campaign at 0, 1 and 2 rev/s with releases at seeds 7 and 8 made by
# `damprig synth dem-campaign`, fitted (restitution and friction) to the decays at rest and at
# 2 rev/s on 2 threads. Prints, in one command, the yardstick (one full B_3mm run's wall time on one
# core), the campaign's and the fit's wall times, the fit's runs, and whether each truth lies in its
# 95 % interval. Usage: bench/dem_fit_b3mm.sh [build folder] [extra [solver] lines]
# (the figures of docs/performance.md: extra = 'explore_points_per_parameter = 6\nseeds_per_point =
# 1\nnoise_repeats = 3\nmin_rounds = 1\nmax_runs = 60')
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
damprig="$(cd "${1:-$root/build}" && pwd)/tools/damprig"
extra="${2:-}"
work="${DAMPRIG_B3MM_WORK:-$(mktemp -d)}"
mkdir -p "$work"
cd "$work"
# The case on the rig's beam (the campaign replaces the beam by the beam model at each speed) and
# released where the bed moves at rest (Gamma about 2.5 on the 7.2 Hz beam).
sed -e 's/^release_displacement_m = .*/release_displacement_m = 0.012/' \
  -e 's/^rotation_speed_rev_s = 2.0$/rotation_speed_rev_s = 0.0/' "$root/data/dem/B_3mm.toml" > B_3mm.toml
# The wall time of a command [s], its output discarded.
t() {
  local t0 t1
  t0=$(date +%s.%N)
  "$@" > /dev/null
  t1=$(date +%s.%N)
  /usr/bin/python3 -c "print($t1 - $t0)"
}
yard=$(t "$damprig" dem run B_3mm.toml -o yardstick.h5 --threads 1)
if [ ! -f campaign/campaign.toml ]; then
  camp=$(t "$damprig" synth dem-campaign B_3mm.toml --beam "$root/data/campaign/beam.toml" \
    -o campaign --speeds 0,1,2 --seeds 7,8 --empty-decay-s 5 --threads 2)
else
  camp=0
fi
"$damprig" reduce campaign/campaign.toml -o results.h5 > /dev/null
"$damprig" characterize campaign/campaign.toml -o system.h5 > /dev/null
cat > fit.toml <<TOML
name = "B_3mm twin"
results = "results.h5"
system = "system.h5"
seed = 1
[[target]]
name = "B-3mm at rest"
case = "B_3mm.toml"
configuration = "B-3mm"
rotation_speed_rev_s = 0.0
[[target]]
name = "B-3mm at 2 rev/s"
case = "B_3mm.toml"
configuration = "B-3mm"
rotation_speed_rev_s = 2.0
[[parameter]]
name = "restitution"
keys = ["contact.restitution_ball_ball", "contact.restitution_ball_wall"]
start = 0.65
lower = 0.5
upper = 0.97
[[parameter]]
name = "friction"
keys = ["contact.friction_ball_ball", "contact.friction_ball_wall"]
start = 0.4
lower = 0.02
upper = 0.6
[residuals]
bins = 5
[solver]
$(printf '%b' "$extra")
TOML
t0=$(date +%s.%N)
"$damprig" dem fit fit.toml -o fit.h5 --threads 2 --json > fit.json
fit=$(/usr/bin/python3 -c "print($(date +%s.%N) - $t0)")
/usr/bin/python3 - "$yard" "$camp" "$fit" <<'PY'
import json, sys
yard, camp, fit = (float(x) for x in sys.argv[1:4])
j = json.load(open("fit.json"))
truth = {"restitution": 0.8, "friction": 0.3}
print(f"one full B_3mm run (2 s of decay, 1 core): {yard:.1f} s; campaign: {camp:.0f} s")
print(f"fit: {j['status']}, {j['simulations']} runs ({j['simulations_run']} run), {fit / 60:.1f} min "
      f"on 2 threads, chi^2/dof {j['reduced_chi_square']:.2f}")
for name, p in j["parameters"].items():
    inside = p["lower_95"] <= truth[name] <= p["upper_95"]
    print(f"  {name}: truth {truth[name]}, best {p['value']:.3f}, 95 % [{p['lower_95']:.3f}, "
          f"{p['upper_95']:.3f}]: {'inside' if inside else 'outside'}")
PY

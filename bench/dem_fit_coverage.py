#!/usr/bin/env python3
"""Coverage of `damprig dem fit`'s intervals in twin experiments (docs/dem-fit.md, docs/performance.md).

For each of N truths (restitution, friction) drawn from a scrambled Sobol sequence with a stated
seed over the box of the case's FIT.toml, the DEM makes a campaign at that truth
(`damprig synth dem-campaign`: speeds 0, 1, 2 and 3 rev/s, releases at insertion seeds 7 and 8),
`damprig reduce` and `damprig characterize` read it, and `damprig dem fit` fits its decays at 0 and
2 rev/s (a speed where the reduction accepted none of the twin's releases is left out) from
FIT.toml's start with the fit's own seeds (1 on). Per parameter the script counts the truths inside the 95 %
and the 68 % intervals, the median width of the 95 % interval over the box, the runs and the wall
time of each fit; with --predict it also runs `damprig dem predict --results` at the held-out
speeds (1 and 3 rev/s) and counts the measured bins inside the 95 % band.

Usage (from the repository root, after building Release into build/):
    /usr/bin/python3 bench/dem_fit_coverage.py build --case one-ball --twins 30 [--predict]
    /usr/bin/python3 bench/dem_fit_coverage.py build --case three-balls --twins 30
Writes one JSON line per twin to --log (default build/coverage-<case>.jsonl; a twin already in it
is not run again, so a killed benchmark resumes) and prints the summary table.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.stats import qmc

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CASES = {
    "one-ball": os.path.join(ROOT, "data", "dem-campaign-one-ball", "T_1ball.toml"),
    "three-balls": os.path.join(HERE, "coverage", "T_3balls.toml"),
}
BEAM = os.path.join(ROOT, "data", "dem-campaign-one-ball", "beam.toml")
SOBOL_SEED = 20261221
BOX = {"restitution": (0.5, 0.97), "friction": (0.02, 0.6)}
START = {"restitution": 0.65, "friction": 0.4}


TARGET_SPEEDS = (0.0, 2.0)


def fit_toml(case, results, system, solver="", speeds=TARGET_SPEEDS):
    targets = "".join(f"""
[[target]]
name = "{'at rest' if v == 0.0 else f'at {v:g} rev/s'}"
case = "{case}"
configuration = "T-3mm"
rotation_speed_rev_s = {v}
""" for v in speeds)
    return f"""name = "coverage twin"
results = "{results}"
system = "{system}"
seed = 1
{targets}
[[parameter]]
name = "restitution"
keys = ["contact.restitution_ball_ball", "contact.restitution_ball_wall"]
start = {START["restitution"]}
lower = {BOX["restitution"][0]}
upper = {BOX["restitution"][1]}

[[parameter]]
name = "friction"
keys = ["contact.friction_ball_ball", "contact.friction_ball_wall"]
start = {START["friction"]}
lower = {BOX["friction"][0]}
upper = {BOX["friction"][1]}

[residuals]
bins = 5

[solver]
seeds_per_point = 2
""" + solver


def case_at(template, restitution, friction):
    out = []
    for line in open(template):
        key = line.split("=")[0].strip()
        if key in ("restitution_ball_ball", "restitution_ball_wall"):
            line = f"{key} = {restitution!r}\n"
        elif key in ("friction_ball_ball", "friction_ball_wall"):
            line = f"{key} = {friction!r}\n"
        out.append(line)
    return "".join(out)


def run(command, **kwargs):
    return subprocess.run(command, check=True, capture_output=True, text=True, **kwargs)


def twin(damprig, case_template, k, truth, predict, threads, solver=""):
    with tempfile.TemporaryDirectory(prefix=f"coverage-{k}-") as d:
        case = os.path.join(d, "case.toml")
        with open(case, "w") as f:
            f.write(case_at(case_template, truth[0], truth[1]))
        campaign = os.path.join(d, "campaign")
        run([damprig, "synth", "dem-campaign", case, "--beam", BEAM, "-o", campaign,
             "--speeds", "0,1,2,3", "--seeds", "7,8", "--threads", str(threads)])
        results = os.path.join(d, "results.h5")
        system = os.path.join(d, "system.h5")
        run([damprig, "reduce", os.path.join(campaign, "campaign.toml"), "-o", results])
        run([damprig, "characterize", os.path.join(campaign, "campaign.toml"), "-o", system])
        fit = os.path.join(d, "fit.toml")
        speeds = list(TARGET_SPEEDS)
        while True:
            with open(fit, "w") as f:
                f.write(fit_toml(case, results, system, solver, speeds))
            started = time.perf_counter()
            out = subprocess.run([damprig, "dem", "fit", fit, "-o", os.path.join(d, "fit.h5"),
                                  "--threads", str(threads), "--json"],
                                 capture_output=True, text=True)
            wall = time.perf_counter() - started
            # A speed at which the reduction accepted none of the twin's releases (a decay too
            # short at that truth) is no target: the fit runs on the others, as a user's would.
            missing = re.search(r"holds no accepted decay of \S+ at (\S+) rev/s", out.stderr)
            if out.returncode != 2 or not missing or len(speeds) < 2:
                break
            speeds.remove(float(missing.group(1)))
        row = {"twin": k, "truth": list(truth), "exit": out.returncode, "wall_s": wall,
               "target_speeds": speeds}
        if out.returncode not in (0, 3):
            row["error"] = out.stderr.strip()
            return row
        j = json.loads(out.stdout)
        row.update({"status": j["status"], "simulations": j["simulations"],
                    "reduced_chi_square": j["reduced_chi_square"],
                    "discrepancy_scale": j["discrepancy_scale"],
                    "parameters": j["parameters"]})
        if predict and out.returncode == 0:
            sweep = os.path.join(d, "sweep.toml")
            with open(sweep, "w") as f:
                f.write(f'name = "held out"\ncases = ["{case}"]\nrotation_speeds_rev_s = [1.0, 3.0]\n')
            p = run([damprig, "dem", "predict", os.path.join(d, "fit.h5"), sweep, "--system", system,
                     "--results", results, "-o", os.path.join(d, "predict"), "--threads",
                     str(threads), "--json"])
            row["prediction"] = json.loads(p.stdout).get("coverage")
        return row


def summary(rows, twins):
    print(f"| parameter | 95 % intervals covering | 68 % covering | median 95 % width / box | "
          f"runs per fit (median) | wall time per fit (median) |")
    print("|---|---|---|---|---|---|")
    done = [r for r in rows if r.get("exit") == 0]
    for name, (lo, hi) in BOX.items():
        c95 = c68 = 0
        widths = []
        for r in done:
            p = r["parameters"][name]
            t = r["truth"][0 if name == "restitution" else 1]
            c95 += p["lower_95"] <= t <= p["upper_95"]
            c68 += p["lower_68"] <= t <= p["upper_68"]
            widths.append((p["upper_95"] - p["lower_95"]) / (hi - lo))
        runs = np.median([r["simulations"] for r in done]) if done else float("nan")
        wall = np.median([r["wall_s"] for r in done]) if done else float("nan")
        print(f"| {name} | {c95} of {len(done)} | {c68} of {len(done)} | "
              f"{np.median(widths) if widths else float('nan'):.3f} | {runs:.0f} | {wall:.0f} s |")
    failed = [r for r in rows if r.get("exit") != 0]
    print(f"\n{len(done)} of {twins} twins fitted; {len(failed)} failed"
          + "".join(f"\n  twin {r['twin']}: exit {r['exit']} {r.get('error', r.get('status', ''))}"
                    for r in failed))
    predicted = [r["prediction"] for r in done if r.get("prediction")]
    if predicted:
        inside = sum(p["inside"] for p in predicted)
        total = sum(p["bins"] for p in predicted)
        print(f"held-out speeds: {inside} of {total} measured bins inside the 95 % band "
              f"({100.0 * inside / max(total, 1):.1f} %)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("build", help="the build folder (holds tools/damprig)")
    parser.add_argument("--case", choices=sorted(CASES), default="one-ball")
    parser.add_argument("--twins", type=int, default=30)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--predict", action="store_true", help="check the held-out prediction bands")
    parser.add_argument("--log", help="JSON lines, one per twin (resumed when present)")
    parser.add_argument("--solver", default="",
                        help="lines added to FIT.toml's [solver], e.g. 'emulator_tolerance = 0.02'")
    parser.add_argument("--only", type=int, nargs="*", help="run these twins only")
    a = parser.parse_args()
    damprig = os.path.join(a.build, "tools", "damprig")
    if not os.access(damprig, os.X_OK):
        parser.error(f"{damprig} is not an executable: build damprig first")
    if a.twins < 1:
        parser.error("--twins must be at least 1")
    log = a.log or os.path.join(a.build, f"coverage-{a.case}.jsonl")
    rows = []
    if os.path.exists(log):
        rows = [json.loads(line) for line in open(log) if line.strip()]
    have = {r["twin"] for r in rows}
    sobol = qmc.Sobol(d=2, scramble=True, seed=SOBOL_SEED)
    unit = sobol.random_base2(max(1, int(np.ceil(np.log2(a.twins)))))
    names = list(BOX)
    for k in range(a.twins):
        if k in have or (a.only is not None and k not in a.only):
            continue
        truth = [BOX[n][0] + unit[k][i] * (BOX[n][1] - BOX[n][0]) for i, n in enumerate(names)]
        row = twin(damprig, CASES[a.case], k, truth, a.predict, a.threads,
                   a.solver.replace("\\n", "\n") + "\n")
        rows.append(row)
        with open(log, "a") as f:
            f.write(json.dumps(row) + "\n")
        print(f"twin {k}: truth {truth[0]:.3f}, {truth[1]:.3f}: exit {row['exit']}, "
              f"{row.get('simulations', '-')} runs, {row['wall_s']:.0f} s", file=sys.stderr)
    summary([r for r in rows if r["twin"] < a.twins], a.twins)


if __name__ == "__main__":
    main()

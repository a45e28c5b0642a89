#!/usr/bin/env python3
"""Does reusing a settled bed bias zeta(A)? (docs/dem-fit.md, "Cost control").

`dem fit` settles each target's bed once per seed with the start values and releases it with every
trial's parameters (`reuse_settled_bed`). For a case at given contact parameters, at each speed
and insertion seed (the hold before the release lengthened to 0.6 s, so that the reduction sees
the tip still before it), this runs the case (a) from a bed of its own settled with those parameters and
(b) from a bed settled with the fit's start values (`damprig dem run --from-bed`), reduces both
with `damprig reduce`, puts their per-cycle zeta on common amplitude bins and, per bin, compares
the means over the seeds with their seed-to-seed scatter: the lever does not bias where the
difference lies within two standard errors of the difference.

Usage (from the repository root, after building Release into build/):
    /usr/bin/python3 bench/dem_lever_bias.py build data/dem-campaign/B_4mm_soft.toml \
        --speeds 0,1 --seeds 1,2,3,4 --start restitution=0.65,friction=0.4
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

import h5py
import numpy as np

HOLD_S = 0.6
KEYS = {"restitution": ("restitution_ball_ball", "restitution_ball_wall"),
        "friction": ("friction_ball_ball", "friction_ball_wall")}


def case_with(text, values, seed, speed):
    """The case file's text with contact values, the insertion seed and the speed replaced."""
    out = []
    section = ""
    for line in text.splitlines():
        m = re.match(r"\s*\[(\w+)\]", line)
        if m:
            section = m.group(1)
        key = line.split("=")[0].strip()
        for name, value in values.items():
            if key in KEYS[name]:
                line = f"{key} = {value!r}"
        if section == "particles" and key == "seed":
            line = f"seed = {seed}"
        if section == "frame" and key == "rotation_speed_rev_s":
            line = f"rotation_speed_rev_s = {speed!r}"
        # A hold of several periods before the release, so that `damprig reduce` sees the tip
        # still before it (the fit puts the cam's lead-in before its trials' records instead).
        if section == "procedure" and key == "hold_min_s":
            continue
        if section == "procedure" and key == "hold_max_s":
            line = f"hold_max_s = {HOLD_S!r}"
        out.append(line)
        if m and section == "procedure":
            out.append(f"hold_min_s = {HOLD_S!r}")
    return "\n".join(out) + "\n"


def curve(damprig, run_h5):
    res = run_h5.replace(".h5", ".res.h5")
    subprocess.run([damprig, "reduce", run_h5, "-o", res], check=True, capture_output=True)
    with h5py.File(res, "r") as f:
        accepted = [g for g in f["decays"].values() if g.attrs["accepted"] > 0.5]
        if not accepted:
            return None
        g = accepted[0]
        return np.asarray(g["amplitude_m"][:]), np.asarray(g["damping_ratio"][:])


def one(damprig, work, text, truth, start, speed, seed):
    tag = f"v{speed:g}_s{seed}"
    own = os.path.join(work, f"own_{tag}.toml")
    settle = os.path.join(work, f"start_{tag}.toml")
    open(own, "w").write(case_with(text, truth, seed, speed))
    open(settle, "w").write(case_with(text, start, seed, speed))
    bed = os.path.join(work, f"bed_{tag}.h5")
    fresh = os.path.join(work, f"fresh_{tag}.h5")
    reused = os.path.join(work, f"reused_{tag}.h5")
    # The start values' bed (its own decay is not used), then the case from its own bed and from
    # the start values' bed.
    subprocess.run([damprig, "dem", "run", settle, "-o", os.path.join(work, f"x_{tag}.h5"),
                    "--save-settled", bed], check=True, capture_output=True)
    subprocess.run([damprig, "dem", "run", own, "-o", fresh], check=True, capture_output=True)
    subprocess.run([damprig, "dem", "run", own, "-o", reused, "--from-bed", bed], check=True,
                   capture_output=True)
    return speed, seed, curve(damprig, fresh), curve(damprig, reused)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("build")
    p.add_argument("case")
    p.add_argument("--speeds", default="0,1")
    p.add_argument("--seeds", default="1,2,3,4")
    p.add_argument("--start", default="restitution=0.65,friction=0.4",
                   help="the fit's start values the reused bed is settled with")
    p.add_argument("--truth", default="", help="the case's own values are used where not given")
    p.add_argument("--bins", type=int, default=5)
    p.add_argument("--jobs", type=int, default=2)
    a = p.parse_args()
    damprig = os.path.join(a.build, "tools", "damprig")
    if not os.access(damprig, os.X_OK):
        p.error(f"{damprig} is not an executable: build damprig first")
    parse = lambda s: {k: float(v) for k, v in (kv.split("=") for kv in s.split(",") if kv)}
    start, truth = parse(a.start), parse(a.truth)
    speeds = [float(v) for v in a.speeds.split(",")]
    seeds = [int(s) for s in a.seeds.split(",")]
    if len(seeds) < 4:
        p.error("the seed scatter needs at least 4 seeds")
    text = open(a.case).read()
    with tempfile.TemporaryDirectory(prefix="lever-") as work, ThreadPoolExecutor(a.jobs) as pool:
        jobs = [pool.submit(one, damprig, work, text, truth, start, v, s)
                for v in speeds for s in seeds]
        rows = [j.result() for j in jobs]
    print(f"case {a.case}, truth {truth or 'as in the case'}, bed settled with {start}, "
          f"seeds {seeds}")
    print("| speed [rev/s] | bin A [mm] | zeta, own bed | zeta, reused bed | difference | "
          "2 SE of it | within |")
    print("|---|---|---|---|---|---|---|")
    worst = 0.0
    for v in speeds:
        fresh = [r[2] for r in rows if r[0] == v and r[2] is not None]
        reused = [r[3] for r in rows if r[0] == v and r[3] is not None]
        if len(fresh) < 4 or len(reused) < 4:
            print(f"| {v:g} | too few accepted decays ({len(fresh)}, {len(reused)}) | | | | | |")
            continue
        amps = np.concatenate([c[0] for c in fresh])
        edges = np.geomspace(amps.min(), amps.max() * 1.0001, a.bins + 1)
        for b in range(a.bins):
            def per_seed(curves):
                out = []
                for amp, zeta in curves:
                    m = (amp >= edges[b]) & (amp < edges[b + 1])
                    if m.any():
                        out.append(zeta[m].mean())
                return np.array(out)
            f, r = per_seed(fresh), per_seed(reused)
            if len(f) < 2 or len(r) < 2:
                continue
            d = r.mean() - f.mean()
            se = np.sqrt(f.var(ddof=1) / len(f) + r.var(ddof=1) / len(r))
            worst = max(worst, abs(d) / (2 * se) if se > 0 else np.inf)
            centre = np.sqrt(edges[b] * edges[b + 1]) * 1e3
            print(f"| {v:g} | {centre:.3g} | {f.mean():.5f} +- {f.std(ddof=1):.5f} | "
                  f"{r.mean():.5f} +- {r.std(ddof=1):.5f} | {d:+.5f} | {2 * se:.5f} | "
                  f"{'yes' if abs(d) <= 2 * se else 'no'} |")
    print(f"largest |difference| / (2 SE): {worst:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Generates the sample decays in data/decays/ and their true parameters (truth.json).

Independent of damprig's code (numpy only), deterministic (fixed seeds). Run from the repository root:
    python3 data/generate_sample_decays.py
Every signal is a tip displacement [m] sampled uniformly; the time column is in seconds.
"""
import json
import pathlib

import numpy as np

OUT = pathlib.Path(__file__).resolve().parent / "decays"


def sdof_release(t, fn, zeta, x0):
    wn = 2 * np.pi * fn
    wd = wn * np.sqrt(1 - zeta**2)
    s = zeta * wn
    return x0 * np.exp(-s * t) * (np.cos(wd * t) + s / wd * np.sin(wd * t))


def rk4(fs, n, x0, v0, accel, substeps=8):
    h = 1.0 / (fs * substeps)
    out = np.empty(n)
    x, v = x0, v0
    for k in range(n):
        out[k] = x
        for _ in range(substeps):
            k1x, k1v = v, accel(x, v)
            k2x, k2v = v + 0.5 * h * k1v, accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v)
            k3x, k3v = v + 0.5 * h * k2v, accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v)
            k4x, k4v = v + h * k3v, accel(x + h * k3x, v + h * k3v)
            x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
            v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return out


def write(name, t, x, column):
    path = OUT / name
    with open(path, "w") as f:
        f.write(f"time_s,{column}\n")
        for tk, xk in zip(t, x):
            f.write(f"{tk:.6f},{xk:.6e}\n")


def main():
    OUT.mkdir(exist_ok=True)
    truth = {}

    # 1. Cam release on the rotating rig: held 1 s at 2 mm, released; 1x and 2x rotation lines,
    #    bridge offset and sensor noise.
    fs, duration, release = 5000.0, 12.0, 1.0
    fn, zeta, x0, rev_s = 15.0, 0.02, 2e-3, 5.0
    t = np.arange(int(fs * duration)) / fs
    after = np.clip(t - release, 0, None)
    x = np.where(t < release, x0, sdof_release(after, fn, zeta, x0))
    x += 40e-6 * np.cos(2 * np.pi * rev_s * t + 0.7) + 15e-6 * np.cos(2 * np.pi * 2 * rev_s * t - 1.2)
    x += 0.3e-3 + np.random.default_rng(1).normal(0.0, 5e-6, t.size)
    write("release_15hz.csv", t, x, "tip_displacement_m")
    truth["release_15hz.csv"] = {
        "sample_rate_hz": fs, "release_time_s": release, "natural_frequency_hz": fn,
        "damping_ratio": zeta, "initial_displacement_m": x0, "rotation_speed_rev_s": rev_s,
        "rotation_lines_m": [40e-6, 15e-6], "offset_m": 0.3e-3, "noise_std_m": 5e-6}

    # 2. Amplitude-dependent damping: viscous (zeta_v) plus Coulomb friction (F/k), so that
    #    zeta(A) = zeta_v + 2 F / (pi k A).
    fs, duration = 2000.0, 15.0
    fn, zeta_v, f_over_k, x0 = 12.0, 0.004, 4e-6, 2e-3
    w = 2 * np.pi * fn
    x = rk4(fs, int(fs * duration), x0, 0.0,
            lambda x, v: -2 * zeta_v * w * v - w * w * x - w * w * f_over_k * np.tanh(v / 1e-6))
    x += np.random.default_rng(2).normal(0.0, 1e-6, x.size)
    t = np.arange(x.size) / fs
    write("amplitude_dependent.csv", t, x, "tip_displacement_m")
    truth["amplitude_dependent.csv"] = {
        "sample_rate_hz": fs, "natural_frequency_hz": fn, "viscous_damping_ratio": zeta_v,
        "friction_displacement_m": f_over_k, "initial_displacement_m": x0,
        "damping_law": "zeta(A) = zeta_v + 2 F / (pi k A)"}

    # 3. Two simultaneous modes for HVD: 10 Hz (1 mm) and 23 Hz (0.3 mm), lightly decaying.
    fs, duration = 1000.0, 10.0
    t = np.arange(int(fs * duration)) / fs
    x = 1e-3 * np.exp(-0.05 * t) * np.cos(2 * np.pi * 10 * t) \
        + 0.3e-3 * np.exp(-0.05 * t) * np.cos(2 * np.pi * 23 * t + 0.5)
    x += np.random.default_rng(3).normal(0.0, 1e-6, t.size)
    write("two_modes.csv", t, x, "tip_displacement_m")
    truth["two_modes.csv"] = {"sample_rate_hz": fs, "modes_hz": [10.0, 23.0],
                              "initial_amplitudes_m": [1e-3, 0.3e-3], "decay_rate_1_s": 0.05}

    with open(OUT / "truth.json", "w") as f:
        json.dump(truth, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main()

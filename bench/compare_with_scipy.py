#!/usr/bin/env python3
"""Side-by-side timing of damprig's analytic signal and scipy.signal.hilbert, in one run.

Usage (from the repository root, after building Release into build/):
    /usr/bin/python3 bench/compare_with_scipy.py build
Prints a Markdown table (damprig, scipy, ratio) and the pipeline benchmarks. Uses Debian's
python3-scipy; each scipy timing is the median of repeated calls on the same random record.
"""
import json
import subprocess
import sys
import time

import numpy as np
import scipy
import scipy.signal

LENGTHS = [1 << 16, 1_000_000, 1_000_003, 1 << 24]


def scipy_ms(n, repeats):
    x = np.random.default_rng(1).standard_normal(n)
    scipy.signal.hilbert(x)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        scipy.signal.hilbert(x)
        times.append(time.perf_counter() - start)
    return 1e3 * float(np.median(times))


def run_json(command):
    out = subprocess.run(command, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    ours = run_json([f"{build}/bench/analytic_signal_bench", "--benchmark_format=json",
                     "--benchmark_repetitions=5", "--benchmark_report_aggregates_only=true"])
    median = {}
    for b in ours["benchmarks"]:
        if b.get("aggregate_name") == "median":
            median[int(b["run_name"].split("/")[1])] = b["real_time"]
    print(f"scipy {scipy.__version__}, numpy {np.__version__}")
    print("| N | damprig [ms] | scipy.signal.hilbert [ms] | speed-up | damprig peak extra memory [bytes/sample] |")
    print("|---|---|---|---|---|")
    for n in LENGTHS:
        theirs = scipy_ms(n, 5 if n > 2_000_000 else 20)
        memory = run_json([f"{build}/bench/analytic_signal_memory", str(n)])
        print(f"| {n} | {median[n]:.2f} | {theirs:.2f} | {theirs / median[n]:.1f}x | "
              f"{memory['bytes_per_sample']:.1f} (limit 48) |")
    pipeline = run_json([f"{build}/bench/reduce_pipeline_bench", "--benchmark_format=json",
                         "--benchmark_repetitions=3", "--benchmark_report_aggregates_only=true"])
    print()
    print("| benchmark | median [ms] |")
    print("|---|---|")
    for b in pipeline["benchmarks"]:
        if b.get("aggregate_name") == "median":
            print(f"| {b['run_name']} | {b['real_time']:.1f} |")


if __name__ == "__main__":
    main()

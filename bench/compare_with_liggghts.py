#!/usr/bin/python3
"""Side-by-side runs of the bundled DEM and LIGGGHTS 3.8.0 (Debian package `liggghts`).

    [DAMPRIG_DEM_BED=bed.csv] /usr/bin/python3 bench/compare_with_liggghts.py BUILD_DIR [--quick]
    [DAMPRIG_DEM_BED=bed.csv] /usr/bin/python3 bench/compare_with_liggghts.py BUILD_DIR --speed-rounds N [--cpu K]

Runs, on this machine, one after the other:
  * speed: the settled 1000 x 3 mm bed of bench/dem_bench.cpp (28 mm cylinder, Hertz-Mindlin with
    history, e 0.8, mu 0.3, dt 2.5e-7 s, skin 0.3 mm): ours on 1 and 2 threads with fixed walls and on
    the SDOF beam; LIGGGHTS with fixed primitive walls and with the cavity as a mesh wiggled by 1 mm at 7 Hz (the swing of our SDOF container);
  * validation: a ball on a wall (restitution at 0.1-2 m/s), a poured bed (300 balls into a 20 mm
    cylinder, fill height and packing fraction after 0.5 s) and that bed shaken along z (granular
    temperature and the bed's mean height over the container).
Prints the tables of docs/dem-validation.md and the README's DEM rows (markdown).
With --speed-rounds N only the speed is measured, N rounds in which the two codes run alternately
(this machine's timings drift by tens of per cent between runs: a ratio is taken within a round):
the 1000-ball bed (ours on 1 thread, LIGGGHTS, ours on 1 thread, on 2 threads, on 1 thread, then
two one-thread runs at once; ours against LIGGGHTS is the mean of the runs before and after
LIGGGHTS, 2 threads against 1 uses the runs before and after the 2-thread one, so that a drift
within the round cancels; the two runs at once, summed, are what the machine's two vCPUs give two
independent jobs, the ceiling for two threads; bench/machine_probe's clock and cache-line round trip
between the two threads, taken in the round, since the two-thread step pays that trip for every line
that crosses its slab boundary) and the
calibration's small bed, data/dem/B_3mm.toml's 54 balls after settling (bracketed likewise; ours: the release and decay on the SDOF beam in the
rotating frame; LIGGGHTS: the same bed in a fixed container under the same body force, primitive
walls, at our time step), in simulated seconds per second. Every one-thread run of either code runs
on the same vCPU, K (0 unless --cpu says otherwise): this VM's two vCPUs need not run at the same
speed (on 2026-12-18 vCPU 1 ran at 0.8x vCPU 0 for a spell), and Open MPI binds a single rank to core 0
while the scheduler puts an unbound process on either, so that unpinned, LIGGGHTS always ran on
vCPU 0 and ours on whichever it was given. The two-thread run, the two runs at once and the probe
are not pinned. LIGGGHTS runs
through `mpirun --allow-run-as-root --bind-to none -np 1` with its screen output sent to a file (`-screen none`
crashes 3.8.0); `hard_particles yes` admits the steel modulus. The tests never need LIGGGHTS.
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile

# The arguments are read before anything runs, so that --help, a missing build folder or a bad
# count stop with a message rather than a traceback from the first run.
_parser = argparse.ArgumentParser(
    description="Side-by-side runs of the bundled DEM and LIGGGHTS 3.8.0 (see this script's docstring).")
_parser.add_argument("build", nargs="?", default="build",
                     help="the CMake build folder holding bench/dem_bench, bench/dem_peer_cases, bench/machine_probe")
_parser.add_argument("--quick", action="store_true", help="shorter validation runs")
_parser.add_argument("--speed-rounds", type=int, metavar="N", help="measure only the speed, N alternating rounds")
_parser.add_argument("--cpu", type=int, default=0, metavar="K", help="the vCPU of every one-thread run (default 0)")
_args = _parser.parse_args()
if _args.speed_rounds is not None and _args.speed_rounds < 1:
    _parser.error(f"--speed-rounds {_args.speed_rounds}: must be at least 1")
for _tool in ("dem_bench", "dem_peer_cases", "machine_probe"):
    if not os.access(os.path.join(_args.build, "bench", _tool), os.X_OK):
        _parser.error(f"{os.path.join(_args.build, 'bench', _tool)}: not found or not executable "
                      f"(build it: cmake --build {_args.build} --target dem_bench dem_peer_cases machine_probe)")
BUILD = _args.build
QUICK = _args.quick
CPU = _args.cpu
WORK = tempfile.mkdtemp(prefix="damprig_liggghts_")
RADIUS = 1.5e-3
BALL_MASS = 7850.0 * 4.0 / 3.0 * math.pi * RADIUS**3

HEADER = """hard_particles yes
atom_style granular
atom_modify map array sort 0 0
boundary f f f
newton off
communicate single vel yes
units si
{box}
neighbor 0.0003 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 2e11 2e11
fix m2 all property/global poissonsRatio peratomtype 0.3 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 2 {e} {e} {e} {e}
fix m4 all property/global coefficientFriction peratomtypepair 2 {mu} {mu} {mu} {mu}
pair_style gran model hertz tangential history
pair_coeff * *
timestep {dt}
"""


def on_cpu():
    """For the one-thread runs: the process, and what it starts, on vCPU CPU only."""
    os.sched_setaffinity(0, {CPU})


def liggghts(name, deck):
    """Runs one deck; returns the screen text."""
    path = os.path.join(WORK, name)
    os.makedirs(path, exist_ok=True)
    with open(os.path.join(path, "in.deck"), "w") as f:
        f.write(deck)
    screen = os.path.join(path, "screen.txt")
    subprocess.run(["mpirun", "--allow-run-as-root", "--bind-to", "none", "-np", "1", "liggghts", "-in", "in.deck", "-screen",
                    screen, "-log", "log.txt"], cwd=path, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   preexec_fn=on_cpu)
    with open(screen) as f:
        return f.read()


def loop_rate(screen):
    """particle-steps per second of the last `run` (LIGGGHTS's 'Loop time of T on P procs for N steps with A atoms')."""
    m = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", screen)
    t, steps, atoms = m[-1]
    return int(steps) * int(atoms) / float(t)


def printed(screen, key):
    return [float(v) for v in re.findall(key + r" = ([0-9.eE+-]+)", screen)]


def ours(*args):
    out = subprocess.run([os.path.join(BUILD, "bench", "dem_peer_cases"), *map(str, args)], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


def cylinder_stl(path, radius, height, segments=96, rows=12, rings=4):
    """The cavity (side wall and floor, open top) as an ASCII STL.

    The polygon circumscribes the circle (its facets touch it at their middles): an inscribed one
    would cut 20-30 um into the balls that a settled bed presses on the round wall, and steel
    contacts at that overlap explode the bed."""
    def facet(f, a, b, c):
        f.write("facet normal 0 0 0\n outer loop\n")
        for p in (a, b, c):
            f.write(f"  vertex {p[0]:.9g} {p[1]:.9g} {p[2]:.9g}\n")
        f.write(" endloop\nendfacet\n")
    with open(path, "w") as f:
        f.write("solid cavity\n")
        outer = radius / math.cos(math.pi / segments)
        ring = lambda r, z, k: (r * math.cos(2 * math.pi * k / segments), r * math.sin(2 * math.pi * k / segments), z)
        for row in range(rows):
            z0, z1 = height * row / rows, height * (row + 1) / rows
            for k in range(segments):
                facet(f, ring(outer, z0, k), ring(outer, z1, k), ring(outer, z0, k + 1))
                facet(f, ring(outer, z1, k), ring(outer, z1, k + 1), ring(outer, z0, k + 1))
        for q in range(rings):
            r0, r1 = outer * q / rings, outer * (q + 1) / rings
            for k in range(segments):
                if q == 0:
                    facet(f, (0, 0, 0), ring(r1, 0, k), ring(r1, 0, k + 1))
                else:
                    facet(f, ring(r0, 0, k), ring(r1, 0, k), ring(r1, 0, k + 1))
                    facet(f, ring(r0, 0, k), ring(r1, 0, k + 1), ring(r0, 0, k + 1))
        f.write("endsolid cavity\n")


def bed_data(csv, data):
    rows = [list(map(float, line.split(","))) for line in open(csv).read().split("\n")[1:] if line]
    with open(data, "w") as f:
        f.write(f"damprig bench bed\n\n{len(rows)} atoms\n2 atom types\n\n")
        f.write("-0.016 0.016 xlo xhi\n-0.016 0.016 ylo yhi\n-0.004 0.08 zlo zhi\n\nAtoms\n\n")
        for i, (x, y, z) in enumerate(rows, 1):
            f.write(f"{i} 1 0.003 7850 {x:.17g} {y:.17g} {z:.17g}\n")


def speed():
    # The poured bed is kept where DAMPRIG_DEM_BED says (pouring it takes minutes), else poured here.
    bed = os.environ.get("DAMPRIG_DEM_BED", os.path.join(WORK, "bed_1000x3mm.csv"))
    env = dict(os.environ, DAMPRIG_DEM_BED=bed)
    out = subprocess.run([os.path.join(BUILD, "bench", "dem_bench"), "--benchmark_format=json"], env=env, check=True,
                         capture_output=True, text=True).stdout
    ours_rate = {b["name"]: b["particle_steps_per_s"] for b in json.loads(out)["benchmarks"]}
    memory = json.loads(out)["benchmarks"][0]["bytes_per_particle"]
    bed_data(bed, os.path.join(WORK, "bed.data"))
    steps = 4000 if QUICK else 20000
    base = HEADER.format(box="read_data ../bed.data", e=0.8, mu=0.3, dt=2.5e-7)
    common = "fix gravi all gravity 9.81 vector 0.0 0.0 -1.0\n{walls}\nfix integr all nve/sphere\nthermo 1000\nrun 200\nrun {steps}\n"
    primitive = ("fix floor all wall/gran model hertz tangential history primitive type 2 zplane 0.0\n"
                 "fix side all wall/gran model hertz tangential history primitive type 2 zcylinder 0.014 0.0 0.0")
    cylinder_stl(os.path.join(WORK, "cavity.stl"), 0.014, 0.04)
    mesh = ("fix cavity all mesh/surface file ../cavity.stl type 2\n"
            "fix walls all wall/gran model hertz tangential history mesh n_meshes 1 meshes cavity\n"
            "fix shake all move/mesh mesh cavity wiggle amplitude 0.0 0.0 0.001 period 0.14")
    theirs = {"fixed": loop_rate(liggghts("bed_primitive", base + common.format(walls=primitive, steps=steps))),
              "mesh": loop_rate(liggghts("bed_mesh", base + common.format(walls=mesh, steps=steps)))}
    rows = [("settled bed, fixed walls, 1 thread", ours_rate["BM_SettledBed/1/min_time:2.000/real_time"], theirs["fixed"]),
            ("settled bed, fixed walls, 2 threads", ours_rate["BM_SettledBed/2/min_time:2.000/real_time"], theirs["fixed"]),
            ("bed on the SDOF beam (LIGGGHTS: wiggled mesh), 1 thread",
             ours_rate["BM_BedOnBeam/1/min_time:2.000/real_time"], theirs["mesh"]),
            ("bed on the SDOF beam (LIGGGHTS: wiggled mesh), 2 threads",
             ours_rate["BM_BedOnBeam/2/min_time:2.000/real_time"], theirs["mesh"])]
    print("| case | damprig [M particle-steps/s] | LIGGGHTS 3.8.0, 1 process | ratio |")
    print("|---|---|---|---|")
    for name, a, b in rows:
        print(f"| {name} | {a / 1e6:.2f} | {b / 1e6:.2f} | {a / b:.2f} |")
    one, two = rows[0][1], rows[1][1]
    print(f"\nthreads 1 -> 2: {two / one:.2f}x; memory {memory:.0f} B per particle (ours)\n")


def impacts():
    print("| impact speed [m/s] | e (damprig) | e (LIGGGHTS) | contact time (damprig) [us] |")
    print("|---|---|---|---|")
    for v in (0.1, 0.5, 1.0, 2.0):
        a = ours("impact", v, 0.8)
        deck = HEADER.format(box="region domain block -0.005 0.005 -0.005 0.005 -0.001 0.01 units box\ncreate_box 2 domain",
                             e=0.8, mu=0.0, dt=1e-8)
        deck += ("create_atoms 1 single 0 0 0.0015 units box\nset atom 1 diameter 0.003 density 7850\n"
                 f"velocity all set 0 0 {-v} units box\n"
                 "fix floor all wall/gran model hertz tangential history primitive type 2 zplane 0.0\n"
                 "fix integr all nve/sphere\nrun 20000\nvariable vz equal vz[1]\nprint \"vz = ${vz}\"\n")
        vz = printed(liggghts(f"impact_{v}", deck), "vz")[-1]
        print(f"| {v} | {a['restitution']:.6f} | {vz / v:.6f} | {a['contact_time_s'] * 1e6:.2f} |")
    print()


def beds():
    count = 150 if QUICK else 300
    pour_dir = os.path.join(WORK, "pour")
    a = ours("pour", count, 3, pour_dir)
    settle_steps = int(0.5 / 2.5e-7)
    box = "read_data ../pour/inserted.data"
    walls = ("fix floor all wall/gran model hertz tangential history primitive type 2 zplane 0.0\n"
             "fix side all wall/gran model hertz tangential history primitive type 2 zcylinder 0.01 0.0 0.0\n")
    deck = HEADER.format(box=box, e=0.8, mu=0.3, dt=2.5e-7) + "fix gravi all gravity 9.81 vector 0.0 0.0 -1.0\n" + walls
    deck += f"fix integr all nve/sphere\nthermo 100000\nrun {settle_steps}\nvariable zc equal xcm(all,z)\nprint \"zc = ${{zc}}\"\n"
    zc = printed(liggghts("pour", deck), "zc")[-1]
    h = 2.0 * zc
    phi = count * 4.0 / 3.0 * math.pi * RADIUS**3 / (math.pi * 0.01**2 * h)
    print(f"| poured bed, {count} x 3 mm in 20 mm, 0.5 s | damprig | LIGGGHTS | difference |")
    print("|---|---|---|---|")
    print(f"| fill height 2<z> [mm] | {a['fill_height_m'] * 1e3:.3f} | {h * 1e3:.3f} | "
          f"{(a['fill_height_m'] - h) / h * 100:+.2f} % |")
    print(f"| packing fraction | {a['packing_fraction']:.4f} | {phi:.4f} | {(a['packing_fraction'] - phi) / phi * 100:+.2f} % |")
    print()
    # The settled bed (ours) shaken along z in both codes.
    amplitude, frequency, seconds = 1e-3, 30.0, (0.1 if QUICK else 0.3)
    b = ours("shake", pour_dir, amplitude, frequency, seconds)
    cylinder_stl(os.path.join(WORK, "shaker.stl"), 0.01, 0.06)
    per_sample = 400
    deck = HEADER.format(box="read_data ../pour/settled.data", e=0.8, mu=0.3, dt=2.5e-7)
    deck += "fix gravi all gravity 9.81 vector 0.0 0.0 -1.0\n"
    deck += ("fix cavity all mesh/surface file ../shaker.stl type 2\n"
             "fix walls all wall/gran model hertz tangential history mesh n_meshes 1 meshes cavity\n"
             f"fix shake all move/mesh mesh cavity wiggle amplitude 0.0 0.0 {amplitude} period {1.0 / frequency}\n"
             "fix integr all nve/sphere\ncompute kin all ke\n"
             "variable zc equal xcm(all,z)\nvariable vx equal vcm(all,x)\nvariable vy equal vcm(all,y)\n"
             "variable vzc equal vcm(all,z)\nvariable t equal time\nvariable k equal c_kin\n"
             f"fix out all print {per_sample} \"sample ${{t}} ${{zc}} ${{k}} ${{vx}} ${{vy}} ${{vzc}}\" screen yes\n"
             f"thermo 100000\nrun {int(seconds / 2.5e-7)}\n")
    samples = [list(map(float, s.split())) for s in re.findall(r"^sample (.*)$", liggghts("shake", deck), re.M)]
    mass = count * BALL_MASS
    late = [s for s in samples if s[0] > seconds / 2]
    tg = sum((s[2] - 0.5 * mass * (s[3]**2 + s[4]**2 + s[5]**2)) / count for s in late) / len(late)
    zc = sum(s[1] - amplitude * math.sin(2 * math.pi * frequency * s[0]) for s in late) / len(late)
    print(f"| shaken bed, {amplitude * 1e3:g} mm at {frequency:g} Hz (Gamma = "
          f"{amplitude * (2 * math.pi * frequency)**2 / 9.81:.1f}), {seconds} s | damprig | LIGGGHTS | difference |")
    print("|---|---|---|---|")
    print(f"| granular temperature [uJ] | {b['granular_temperature_j'] * 1e6:.4f} | {tg * 1e6:.4f} | "
          f"{(b['granular_temperature_j'] - tg) / tg * 100:+.1f} % |")
    print(f"| bed centre over the container [mm] | {b['centre_height_m'] * 1e3:.3f} | {zc * 1e3:.3f} | "
          f"{(b['centre_height_m'] - zc) / zc * 100:+.2f} % |")


def bench_command(pattern):
    return [os.path.join(BUILD, "bench", "dem_bench"), "--benchmark_format=json", f"--benchmark_filter={pattern}"]


def ours_bench(env, pattern, one_vcpu=True):
    """One benchmark; a one-thread run on vCPU CPU, as LIGGGHTS (one_vcpu=False for the two threads)."""
    out = subprocess.run(bench_command(pattern), env=env, check=True, capture_output=True, text=True,
                         preexec_fn=on_cpu if one_vcpu else None).stdout
    return json.loads(out)["benchmarks"][0]


def ours_bench_twice_at_once(env, pattern):
    """Two copies of one benchmark started together: what the machine gives two independent
    one-thread jobs, the ceiling for two threads (a VM's two vCPUs may share a core)."""
    jobs = [subprocess.Popen(bench_command(pattern), env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True) for _ in range(2)]
    return [json.loads(job.communicate()[0])["benchmarks"][0] for job in jobs]


def machine_probe():
    """The vCPU clock [GHz] and a cache line's round trip between two threads [ns] (bench/machine_probe.cpp):
    the second moves with where the host puts the two vCPUs, and the two-thread step pays it for every
    line that crosses the slab boundary."""
    out = subprocess.run([os.path.join(BUILD, "bench", "machine_probe")], check=True, capture_output=True, text=True).stdout
    clock = float(re.search(r"clock \(dependent additions\): ([0-9.]+) GHz", out).group(1))
    trip = re.search(r"round trip between two threads: ([0-9.]+) ns", out)
    return clock, float(trip.group(1)) if trip else float("nan")


def speed_rounds(rounds):
    bed = os.environ.get("DAMPRIG_DEM_BED", os.path.join(WORK, "bed_1000x3mm.csv"))
    sample = os.path.join(WORK, "sample_bed.csv")
    env = dict(os.environ, DAMPRIG_DEM_BED=bed, DAMPRIG_DEM_SAMPLE_BED=sample)
    first = ours_bench(env, "BM_CaseDecay")  # settles the sample bed and writes it (and pours the big one once)
    dt = first["time_step_s"]
    big_memory = ours_bench(env, "BM_SettledBed/1/")["bytes_per_particle"]
    bed_data(bed, os.path.join(WORK, "bed.data"))
    rows = [list(map(float, line.split(","))) for line in open(sample).read().split("\n")[1:] if line]
    with open(os.path.join(WORK, "sample.data"), "w") as f:
        f.write(f"damprig B_3mm bed\n\n{len(rows)} atoms\n2 atom types\n\n")
        f.write("0.440 0.460 xlo xhi\n-0.011 0.011 ylo yhi\n-0.011 0.011 zlo zhi\n\nAtoms\n\n")
        for i, (x, y, z) in enumerate(rows, 1):
            f.write(f"{i} 1 0.003 7850 {x:.17g} {y:.17g} {z:.17g}\n")
    big = HEADER.format(box="read_data ../bed.data", e=0.8, mu=0.3, dt=2.5e-7) + (
        "fix gravi all gravity 9.81 vector 0.0 0.0 -1.0\n"
        "fix floor all wall/gran model hertz tangential history primitive type 2 zplane 0.0\n"
        "fix side all wall/gran model hertz tangential history primitive type 2 zcylinder 0.014 0.0 0.0\n"
        "fix integr all nve/sphere\nthermo 1000\nrun 200\nrun 20000\n")
    # The body force of the rotating frame at 2 rev/s and R = 0.45 m plus gravity: (Omega^2 R, 0, -g).
    omega2r = (2 * math.pi * 2.0) ** 2 * 0.45
    g = math.hypot(omega2r, 9.81)
    small_steps = 200000
    small = HEADER.format(box="read_data ../sample.data", e=0.8, mu=0.3, dt=dt) + (
        f"fix gravi all gravity {g:.6g} vector {omega2r / g:.6g} 0.0 {-9.81 / g:.6g}\n"
        "fix inner all wall/gran model hertz tangential history primitive type 2 xplane 0.442\n"
        "fix outer all wall/gran model hertz tangential history primitive type 2 xplane 0.458\n"
        "fix side all wall/gran model hertz tangential history primitive type 2 xcylinder 0.01 0.0 0.0\n"
        f"fix integr all nve/sphere\nthermo 10000\nrun 200\nrun {small_steps}\n")
    print("| round | 1000 balls: damprig 1 thread | LIGGGHTS | ratio | damprig 2 threads | 1 -> 2 threads "
          "| two 1-thread runs at once | the machine's 1 -> 2 | threads / machine "
          "| 54 balls (B_3mm): damprig [simulated s/s] | LIGGGHTS [simulated s/s] | ratio | clock [GHz] | line round trip [ns] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in range(1, rounds + 1):
        # Ours just before and just after LIGGGHTS, averaged: a drift of the machine's speed during
        # the round (this VM's drifts by tens of per cent within minutes) cancels to first order.
        before = ours_bench(env, "BM_SettledBed/1/")["particle_steps_per_s"]
        theirs = loop_rate(liggghts(f"bed_{r}", big))
        after = ours_bench(env, "BM_SettledBed/1/")["particle_steps_per_s"]
        one = 0.5 * (before + after)
        # The two-thread run bracketed the same way by one-thread runs, for the threads' ratio.
        two = ours_bench(env, "BM_SettledBed/2/", one_vcpu=False)["particle_steps_per_s"]
        again = ours_bench(env, "BM_SettledBed/1/")["particle_steps_per_s"]
        scaling = two / (0.5 * (after + again))
        # What two cores give here: two independent one-thread runs at once, summed, against the
        # same one-thread figure. Two threads cannot beat it; their ratio to it is the threads' own
        # efficiency.
        clock, trip = machine_probe()
        pair = sum(b["particle_steps_per_s"] for b in ours_bench_twice_at_once(env, "BM_SettledBed/1/"))
        ceiling = pair / (0.5 * (after + again))
        small_before = ours_bench(env, "BM_CaseDecay")["simulated_s_per_s"]
        theirs_small = loop_rate(liggghts(f"sample_{r}", small)) / len(rows) * dt
        ours_small = 0.5 * (small_before + ours_bench(env, "BM_CaseDecay")["simulated_s_per_s"])
        print(f"<!-- round {r}: ours 1 thread {before / 1e6:.2f} M before, {after / 1e6:.2f} M after LIGGGHTS, "
              f"{again / 1e6:.2f} M after the 2-thread run -->", flush=True)
        print(f"| {r} | {one / 1e6:.2f} M | {theirs / 1e6:.2f} M | {one / theirs:.2f}x | {two / 1e6:.2f} M | "
              f"{scaling:.2f}x | {pair / 1e6:.2f} M | {ceiling:.2f}x | {two / pair:.2f} | {ours_small:.4f} | {theirs_small:.4f} | {ours_small / theirs_small:.2f}x | {clock:.2f} | {trip:.0f} |", flush=True)
    print(f"\nmemory (ours): {big_memory:.0f} B per ball on the 1000-ball bed, {first['bytes_per_particle']:.0f} B per "
          f"ball on the 54-ball bed; the small bed's time step {dt:.4g} s")


if __name__ == "__main__":
    print(f"(work folder {WORK}; one-thread runs on vCPU {CPU})\n")
    if _args.speed_rounds is not None:
        speed_rounds(_args.speed_rounds)
        sys.exit(0)
    impacts()
    beds()
    speed()

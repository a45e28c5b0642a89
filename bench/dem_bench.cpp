// The DEM on the benchmark bed: 1000 x 3 mm steel balls (E = 200 GPa, nu = 0.3, e = 0.8,
// mu = 0.3, Hertz-Mindlin with history), settled in a 28 mm cylinder, dt = 2.5e-7 s, skin 0.1 d.
// BM_SettledBed: fixed walls, 1 and 2 threads. BM_BedOnBeam: the container on the SDOF beam
// (m_e = 0.0943 kg, 10 Hz), released 1 mm from its sag, so that the walls move every step. The
// 2-thread runs use the team at every step (adaptive_threads off): they measure the threads'
// speed-up, not the choice.
// BM_CaseDecay: the calibration's workload, data/dem/B_3mm.toml (54 balls, rotating frame, SDOF
// beam): the release and 0.2 s of decay from a settled, ramped bed, in simulated seconds per
// second. BM_CaseWholeRun and BM_CaseFromSettledBed: the whole procedure against the release and
// decay alone from a bed settled once (the saving of reusing a bed).
// The bed is poured once (random insertion in a tall cylinder, settled under gravity at the same
// step) and kept in the file that DAMPRIG_DEM_BED names (default: the temporary folder), which the
// LIGGGHTS scripts of bench/liggghts/ read too (bench/compare_with_liggghts.sh).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "damprig/dem/diagnostics.hpp"
#include "damprig/dem/procedure.hpp"
#include "damprig/dem/simulation.hpp"

namespace {

namespace fs = std::filesystem;
using namespace damprig::dem;

constexpr double kStep = 2.5e-7;

DemCase bed_case() {
  DemCase c;
  c.count = 1000;
  c.ball_diameter_m = 0.003;
  c.cavity_diameter_m = 0.028;
  c.cavity_depth_m = 0.12;  // tall enough for the random insertion (~0.3 packing)
  c.cavity_axis = CavityAxis::kVibration;
  c.radius_m = 0.0;
  c.ball_ball = {0.8, 0.3};
  c.ball_wall = {0.8, 0.3};
  c.seed = 7;
  return c;
}

fs::path bed_file() {
  if (const char* p = std::getenv("DAMPRIG_DEM_BED")) return p;
  return fs::temp_directory_path() / "damprig_dem_bed_1000x3mm.csv";
}

std::vector<Sphere> poured_bed() {
  const DemCase c = bed_case();
  const fs::path file = bed_file();
  std::vector<Sphere> balls;
  if (std::ifstream in(file); in) {
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::istringstream row(line);
      Sphere s;
      char comma = 0;
      row >> s.position_m.x() >> comma >> s.position_m.y() >> comma >> s.position_m.z();
      s.radius_m = 0.5 * c.ball_diameter_m;
      balls.push_back(s);
    }
    if (balls.size() == static_cast<std::size_t>(c.count)) return balls;
    balls.clear();
  }
  std::cerr << "pouring the 1000-ball bed into " << file << " (once)\n";
  Simulation sim(simulation_setup(c), insert_balls(c));
  for (int ms = 0; ms < 800; ++ms) {
    sim.run(kStep, 4000, 2.0);
    const EnergyState e = bed_energy(sim);
    if (ms > 200 && e.translational_j + e.rotational_j < 1e-9) break;
  }
  // Bottom of the cavity at z = 0 for the LIGGGHTS scripts.
  {
    std::ofstream out(file);
    out.precision(17);
    out << "x_m,y_m,z_m\n";
    for (const Sphere& s : sim.spheres()) {
      out << s.position_m.x() << ',' << s.position_m.y() << ','
          << s.position_m.z() + 0.5 * c.cavity_depth_m << '\n';
    }
  }
  return poured_bed();
}

SimulationSetup bench_setup(int threads, bool on_beam) {
  DemCase c = bed_case();
  SimulationSetup s = simulation_setup(c);
  for (auto& p : s.planes)
    p.point_m.z() += 0.5 * c.cavity_depth_m;  // the file's frame: floor at z = 0
  s.threads = threads;
  s.adaptive_threads = false;
  s.neighbour_skin_m = 0.1 * c.ball_diameter_m;
  if (on_beam) {
    s.container.motion = ContainerMotion::kSdof;
    s.container.mass_kg = 0.0943;
    s.container.stiffness_n_m = 0.0943 * std::pow(2.0 * 3.141592653589793 * 10.0, 2);
    // Released 1 mm above its static sag under the bed: the container swings at ~7 Hz with peak
    // accelerations below g, so that the bed stays seated as on the fixed-wall case.
    const double bed_weight =
        1000 * 7850.0 * 4.0 / 3.0 * 3.141592653589793 * std::pow(0.0015, 3) * 9.81;
    s.container.initial_displacement_m = -bed_weight / s.container.stiffness_n_m + 0.001;
  }
  return s;
}

void run_bench(benchmark::State& state, bool on_beam) {
  const int threads = static_cast<int>(state.range(0));
  const SimulationSetup setup = bench_setup(threads, on_beam);
  std::vector<Sphere> balls = poured_bed();
  for (Sphere& b : balls)
    b.position_m.z() += setup.container.initial_displacement_m;  // seated on the floor
  Simulation sim(setup, balls);
  sim.run(kStep, 200, 2.0);  // contact history formed
  const long steps = 2000;
  for (auto _ : state) sim.run(kStep, steps, 2.0);
  const double particle_steps =
      static_cast<double>(state.iterations()) * steps * static_cast<double>(sim.spheres().size());
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(particle_steps, benchmark::Counter::kIsRate);
  state.counters["bytes_per_particle"] = sim.memory_bytes_per_particle();
  state.counters["contacts"] = static_cast<double>(sim.contacts());
}

void BM_SettledBed(benchmark::State& state) { run_bench(state, false); }
void BM_BedOnBeam(benchmark::State& state) { run_bench(state, true); }

}  // namespace

BENCHMARK(BM_SettledBed)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);
BENCHMARK(BM_BedOnBeam)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

DemCase sample_case(double decay_s) {
  DemCase c = beam_at_speed(read_dem_case(DAMPRIG_SOURCE_DIR "/data/dem/B_3mm.toml"));
  c.decay_s = decay_s;
  return c;
}

// Settled and ramped once; written to DAMPRIG_DEM_SAMPLE_BED (x, y, z in the beam frame [m]) when
// set, for LIGGGHTS to run the same bed (bench/compare_with_liggghts.py --speed-rounds).
const BedState& ramped_sample_bed() {
  static const BedState bed = [] {
    const DemCase c = sample_case(0.2);
    BedState b = ramp_bed(c, settle_bed(c).bed).bed;
    if (const char* file = std::getenv("DAMPRIG_DEM_SAMPLE_BED")) {
      std::ofstream out(file);
      out.precision(17);
      out << "x_m,y_m,z_m\n";
      for (const Sphere& s : b.balls) {
        out << s.position_m.x() << ',' << s.position_m.y() << ','
            << s.position_m.z() - b.container_displacement_m << '\n';
      }
    }
    return b;
  }();
  return bed;
}

// Times `run()` (one DemRunResult per iteration) in simulated seconds and particle-steps per
// second.
template <typename Run>
DemRunResult time_runs(benchmark::State& state, const DemCase& c, const Run& run) {
  double simulated = 0.0, particle_steps = 0.0;
  DemRunResult r;
  for (auto _ : state) {
    r = run();
    simulated += static_cast<double>(r.steps) * r.time_step_s;
    particle_steps += static_cast<double>(r.steps) * c.count;
  }
  state.counters["simulated_s_per_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(particle_steps, benchmark::Counter::kIsRate);
  state.counters["time_step_s"] = r.time_step_s;
  return r;
}

void BM_CaseDecay(benchmark::State& state) {
  DemCase c = sample_case(0.2);
  c.hold_min_s = c.hold_max_s = 0.0;  // the release and the decay only
  const BedState& bed = ramped_sample_bed();
  time_runs(state, c, [&] { return record_release(c, bed); });
  state.counters["bytes_per_particle"] =
      Simulation::restore(simulation_setup(c), bed).memory_bytes_per_particle();
}

void BM_CaseWholeRun(benchmark::State& state) {
  const DemCase c = sample_case(0.5);
  time_runs(state, c, [&] { return run_dem_case(c); });
}

void BM_CaseFromSettledBed(benchmark::State& state) {
  const DemCase c = sample_case(0.5);
  const BedState& bed = ramped_sample_bed();
  time_runs(state, c, [&] { return record_release(c, bed); });
}

BENCHMARK(BM_CaseDecay)->Unit(benchmark::kSecond)->UseRealTime()->MinTime(3.0);
BENCHMARK(BM_CaseWholeRun)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_CaseFromSettledBed)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

BENCHMARK_MAIN();

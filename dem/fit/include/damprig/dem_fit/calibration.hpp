// Calibration of the DEM's contact parameters against measured decays (docs/dem-fit.md).
//
// For every target the case is simulated with the trial parameters, the simulated decay is reduced
// by the same rig/libreduce code as the measurement, and on the measured amplitude bins the
// residuals zeta_sim - zeta_meas and f_sim / f_meas - 1 are whitened by their noise: the
// measurement's variance (standard error of each bin's mean) plus the DEM's seed-to-seed covariance
// across the bins (from `noise_repeats` insertion seeds where the search starts), over the weights.
// The solver explores a Sobol design over the box, then runs Levenberg-Marquardt (Ceres) on the
// transformed parameters from the best explored points, with a forward-difference Jacobian whose
// 1 + n runs are launched together, and stops at the noise floor. Every run is cached on disk
// under a key of its inputs, seed and code version.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "damprig/dem_fit/damping_curve.hpp"
#include "damprig/dem_fit/fit_config.hpp"
#include "damprig/rig/reduction.hpp"
#include "damprig/rig/system_characterization.hpp"

namespace damprig::dem_fit {

// One DEM run of a target, reduced.
struct SimulatedDecay {
  std::size_t target = 0;
  std::vector<double> parameters;  // physical values, in the config's order
  std::uint64_t seed = 0;
  bool ok = false;
  std::string error;                // why not ok (unstable, no decay found, too short)
  std::vector<double> amplitude_m;  // per cycle, from the reduction
  std::vector<double> frequency_hz;
  std::vector<double> damping_ratio;
  long steps = 0;
  double wall_time_s = 0.0;
  double cost = 0.0;  // 0.5 sum r^2 of this target's residuals (infinite: failed)
  bool from_cache = false;
  std::string key;  // the cache key (SHA-256 of the inputs)
};

// A run's outcome (ok, error, the reduced curve, steps, wall time) as the text of a JSON object,
// and back into `run` (its other fields untouched); numbers round-trip exactly. The run cache keeps
// runs so, and MPI ranks send them so. run_from_json throws std::exception on a malformed text.
std::string run_to_json(const SimulatedDecay& run);
void run_from_json(const std::string& text, SimulatedDecay& run);

// A target ready to simulate: the case with the beam at the target's speed, the measured curve.
struct PreparedTarget {
  FitTarget target;
  dem::DemCase base;  // the case file's case, beam and speed set
  std::string case_sha256;
  std::vector<rig::DecayCurvePoint> measured_points;
  std::size_t measured_decays = 0;
  double rotation_speed_rev_s = 0.0;  // measured
  BinnedCurve measured;
  std::vector<std::size_t> used_bins;  // bins with enough measured points
  // The residual vector's layout: per used bin zeta, then f / f_meas - 1 (the kinds whose weight is
  // not 0). Its noise: the measurement's variance plus the DEM's seed-to-seed covariance (from the
  // noise repeats, over the seeds a point averages), over the weights; its Cholesky factor L
  // (row-major) whitens the residuals, r = L^-1 (sim - meas).
  std::vector<double> noise_cholesky;
  std::vector<double> noise_sigma;  // sqrt of the covariance's diagonal (without the weights)
  std::vector<double> dem_sigma;    // the DEM's part of it
  std::vector<double> dem_whitened_noise;  // L^-1 S_dem L^-T
};

struct FitProgress {
  std::string phase;  // "noise", "explore", "solve", "uncertainty"
  int iteration = 0;
  double cost = 0.0;
  std::vector<double> parameters;
  std::size_t simulations_done = 0;
  std::size_t simulations_running = 0;
  double elapsed_s = 0.0;
};

// One DEM run a fit asks for: a target at physical parameter values (the config's order) and an
// insertion seed.
struct RunRequest {
  std::size_t target = 0;
  std::vector<double> values;
  std::uint64_t seed = 0;
};

// Runs a batch of requests somewhere: results[k] for requests[k] (`results` comes sized), `done()`
// after each run finishes. The default runs them on the threads of this process; `damprig dem fit`
// under mpirun sends them to the other ranks, which run them with a TrialSimulator of their own.
using RunBatch = std::function<void(const std::vector<RunRequest>& requests,
                                    std::vector<SimulatedDecay>& results,
                                    const std::function<void()>& done)>;

struct FitOptions {
  int threads = 1;
  std::filesystem::path cache;  // "" : no cache on disk
  std::function<void(const FitProgress&)> progress;
  RunBatch runner;  // empty: `threads` threads of this process
};

struct ExploredPoint {
  std::vector<double> parameters;
  double cost = 0.0;  // 0.5 sum r^2; infinite when a run failed
};

struct TargetResiduals {
  std::string name;
  std::vector<double> amplitude_m;  // used bins' centres
  std::vector<double> measured_damping_ratio;
  std::vector<double> simulated_damping_ratio;
  std::vector<double> damping_sigma;      // the noise (measurement and DEM)
  std::vector<double> dem_damping_sigma;  // the DEM's seed-to-seed part
  std::vector<double> measured_frequency_hz;
  std::vector<double> simulated_frequency_hz;
  std::vector<double> frequency_sigma;  // relative
  std::vector<double> dem_frequency_sigma;
  std::vector<double> residuals;  // whitened (layout of PreparedTarget)
};

struct FitResult {
  std::string status;  // "converged", "no_convergence", "noise_floor"
  std::vector<std::string> names;
  std::vector<double> start;
  std::vector<double> values;
  std::vector<double> std_errors;
  std::vector<double> correlation;             // n x n, row-major
  std::vector<double> singular_values;         // of the whitened Jacobian in u, descending
  std::vector<double> right_singular_vectors;  // n x n, row-major, column k goes with value k
  std::vector<double> seed_scatter;  // standard deviation over the seed refits (empty: none)
  std::vector<double> sensitivity;   // per parameter: share of the explored cost's variance its
                                     // quadratic alone explains (empty: no exploration)
  double cost = 0.0;
  double reduced_chi_square = 0.0;  // 2 cost / (m - n)
  // Whether the misfit is what the noise gives: chi^2 / dof within 3 standard deviations
  // (sqrt(2 / dof)) of 1. When not, the model misses the data or the search stopped in a local
  // minimum (a chaotic objective has many): the standard errors then say little.
  bool consistent_with_noise = false;
  int iterations = 0;
  std::string solver_report;           // Ceres' brief report, its message and the iterations
  std::vector<double> iteration_cost;  // Ceres' cost at each iteration
  std::vector<ExploredPoint> explored;
  std::vector<TargetResiduals> targets;
  std::vector<SimulatedDecay> simulations;    // every run asked for, in order
  std::vector<std::string> calibrated_cases;  // TOML text per target
  double wall_time_s = 0.0;
};

// Reads the results (and system) file and the cases, and puts the measurement on its bins; throws
// damprig::Error naming FIT.toml, the target and what is missing (no such decay, too few cycles in
// the amplitude range, a speed outside SYSTEM.h5's range).
std::vector<PreparedTarget> prepare_targets(const FitConfig& config);

// The reduction settings of the measurement (rotation orders, noise floor), from the results
// file's provenance: the simulated decays are reduced with the same.
rig::ReductionSettings reduction_settings(const FitConfig& config);

// The beam of SYSTEM.h5 at a speed: its points interpolated linearly (a speed beyond them by more
// than 2 % of their span is refused with `where` in the message); apply_system_beam puts m_e, f_n
// and zeta at the case's rotation speed into the case (its beam table cleared).
rig::SystemPoint system_at(const rig::SystemCharacterization& system,
                           double rotation_speed_rev_s,
                           const std::string& where);
void apply_system_beam(dem::DemCase& c,
                       const rig::SystemCharacterization& system,
                       const std::string& where);

// Simulates and reduces the runs of a fit: the trial case, the DEM (from the target's bed settled
// once per seed with the start values, when the config asks), the recording in memory and its
// reduction. A run that fails is returned with ok = false and the reason; settling a bed is
// thread-safe and happens once. The same request gives the same result in any process.
class TrialSimulator {
 public:
  TrialSimulator(const FitConfig& config,
                 const std::vector<PreparedTarget>& targets,
                 rig::ReductionSettings settings);
  ~TrialSimulator();
  TrialSimulator(const TrialSimulator&) = delete;
  TrialSimulator& operator=(const TrialSimulator&) = delete;
  SimulatedDecay simulate(const RunRequest& request) const;
  const rig::ReductionSettings& settings() const { return settings_; }

 private:
  struct Beds;
  const FitConfig& config_;
  const std::vector<PreparedTarget>& targets_;
  rig::ReductionSettings settings_;
  std::unique_ptr<Beds> beds_;
};

// The case a target runs with `values` (physical, the config's order) and insertion `seed`.
dem::DemCase trial_case(const FitConfig& config,
                        const PreparedTarget& target,
                        const std::vector<double>& values,
                        std::uint64_t seed);

// The whole calibration. A run that fails at the start point, in the noise repeats or at the
// solution stops the fit with damprig::Error naming the target and the parameters; during the
// search a failed run makes the optimiser step back.
FitResult run_fit(const FitConfig& config, const FitOptions& options = {});

// The calibrated case file of a target: the case file's keys with the fitted values (TOML).
std::string calibrated_case_text(const FitConfig& config,
                                 const PreparedTarget& target,
                                 const std::vector<double>& values);

// Writes FIT.h5 atomically (docs/dem-fit.md, "FIT.h5"), with provenance.
void write_fit(const std::filesystem::path& path,
               const FitConfig& config,
               const FitResult& result,
               const std::string& version,
               const std::string& commit);

// What `damprig plot fit` shows of a FIT.h5: the parameters, the explored points and the per-target
// curves; throws damprig::Error naming the file when it is not one.
struct FitSummary {
  std::string name;
  std::string status;
  double reduced_chi_square = 0.0;
  std::vector<std::string> names;
  std::vector<std::vector<std::string>> keys;  // the case-file keys each parameter sets
  std::vector<double> values;
  std::vector<double> std_errors;
  std::vector<ExploredPoint> explored;
  std::vector<TargetResiduals> targets;
};
FitSummary read_fit(const std::filesystem::path& path);

// The fitted parameters of a FIT.h5: key -> value, for `damprig dem predict`; throws damprig::Error
// naming the file when it is not one.
std::vector<std::pair<std::string, double>> read_fitted_keys(const std::filesystem::path& path);

}  // namespace damprig::dem_fit

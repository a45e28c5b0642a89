// Calibration of the DEM's contact parameters against measured decays (docs/dem-fit.md).
//
// For every target the case is simulated with trial parameters, the simulated decay is reduced by
// the same rig/libreduce code as the measurement, and its damping curve zeta(A) and backbone f(A)
// are put on the measured amplitude bins. The fit is Bayesian on an emulator (Kennedy and O'Hagan
// 2001; history matching and sequential design as in Vernon et al. 2010): a Sobol exploration of
// the box, a Gaussian process per binned output fitted to the runs (emulator.hpp), the posterior of
// the parameters under a uniform prior on the box and a Gaussian likelihood whose covariance holds
// the measurement's scatter, the DEM's seed-to-seed scatter (pooled from the runs' own seeds) and
// the emulator's variance (posterior.hpp), then rounds that run the DEM where the posterior needs
// it, until the emulator's share of that covariance is small over the posterior. The best point
// (the emulator's least-squares fit, Ceres' Levenberg-Marquardt from the posterior's mode) is run
// again at fresh seeds; a misfit beyond the noise widens the intervals by a stated factor. Every
// run is cached on disk under a key of its inputs, seed and code version.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "damprig/dem/procedure.hpp"
#include "damprig/dem_fit/damping_curve.hpp"
#include "damprig/dem_fit/fit_config.hpp"
#include "damprig/rig/reduction.hpp"
#include "damprig/rig/results.hpp"
#include "damprig/rig/system_characterization.hpp"

namespace damprig::dem_fit {

// The seeds a fit draws, beside FIT.toml's `seed` S: every design point runs seeds S ...
// S + seeds_per_point - 1 (the same seeds everywhere, so that neighbouring points share their
// settled beds), the noise repeats S ... S + noise_repeats - 1, a run that fails is retried at
// its seed + kRetrySeedOffset * attempt, the best point's checks at S + kCheckSeedOffset on (100
// further for each further check), and `dem predict` at S + kPredictSeedOffset on.
inline constexpr std::uint64_t kRetrySeedOffset = 100000;
inline constexpr std::uint64_t kCheckSeedOffset = 1000000;
inline constexpr std::uint64_t kPredictSeedOffset = 2000000;

// The cam's hold a DEM run is recorded with before its own short hold [s], as `damprig synth
// dem-campaign` records a release: the segmentation wants a hold of a few periods before it.
inline constexpr double kReleaseLeadInS = 0.5;

// One DEM run of a target, reduced.
struct SimulatedDecay {
  std::size_t target = 0;
  std::vector<double> parameters;  // physical values, in the config's order
  std::uint64_t seed = 0;
  std::string phase;  // "explore", "noise", "refine", "check"
  bool ok = false;
  std::string error;                // why not ok (unstable, no decay found, too short)
  std::vector<double> amplitude_m;  // per cycle, from the reduction
  std::vector<double> frequency_hz;
  std::vector<double> damping_ratio;
  long steps = 0;
  double wall_time_s = 0.0;
  double cost = 0.0;  // 0.5 r^T r of this run's whitened residuals (infinite: failed)
  bool from_cache = false;
  std::string key;  // the cache key (SHA-256 of the inputs)
};

// A run's outcome (ok, error, the reduced curve, steps, wall time) as the text of a JSON object,
// and back into `run` (its other fields untouched); numbers round-trip exactly. The run cache
// keeps runs so, and MPI ranks send them so. run_from_json throws std::exception on a malformed
// text.
std::string run_to_json(const SimulatedDecay& run);
void run_from_json(const std::string& text, SimulatedDecay& run);

// A target ready to simulate: the case with the beam at the target's speed, the measured curve.
struct PreparedTarget {
  FitTarget target;
  dem::DemCase base;  // the case file's case, beam and speed set
  std::string case_sha256;
  std::vector<rig::DecayCurvePoint> measured_points;
  std::size_t measured_decays = 0;
  std::vector<std::string> measured_decay_ids;  // "recording #index" of each
  double rotation_speed_rev_s = 0.0;            // measured
  BinnedCurve measured;
  // The amplitude bins: [residuals] bins, or fewer where a short decay (a few cycles falling far
  // apart in amplitude) leaves none of them min_points_per_bin cycles; then as many as leave one.
  std::size_t bins = 0;
  std::vector<std::size_t> used_bins;  // bins with enough measured points
  // Neighbouring cycles' estimates share data (a local fit's window spans more than one cycle), so
  // a bin's mean scatters more than s / sqrt(n) says: its variance carries the factor
  // (1 + rho) / (1 - rho), rho the lag-one correlation of consecutive cycles' deviations from
  // their bins' means (pooled over the target's decays), at least 1.
  double damping_variance_factor = 1.0;
  double frequency_variance_factor = 1.0;
};

// Before the first run: what the fit is expected to cost, from the design and the timed runs at
// the start point.
struct FitEstimate {
  std::size_t runs_planned = 0;        // exploration, noise repeats, the rounds at most, the check
  double seconds_per_run = 0.0;        // the start point's runs, on one thread
  double estimated_wall_s = 0.0;       // runs_planned * seconds_per_run / threads
  double slowest_corner_factor = 1.0;  // the box corner's steps over the start point's
};

struct FitProgress {
  std::string phase;  // "start", "explore", "noise", "refine", "check"
  int round = 0;
  std::vector<double> parameters;  // the current best estimate
  std::size_t runs_done = 0;
  std::size_t runs_running = 0;
  std::size_t runs_planned = 0;
  double elapsed_s = 0.0;
  double left_s = 0.0;  // estimated from the runs so far
};

// One DEM run a fit asks for: a target at physical parameter values (the config's order) and an
// insertion seed.
struct RunRequest {
  std::size_t target = 0;
  std::vector<double> values;
  std::uint64_t seed = 0;
};

// Runs a batch of requests somewhere: results[k] for requests[k] (`results` comes sized),
// `done(k)` as soon as results[k] is complete (from any thread; the fit caches each run there). The
// default runs them on the threads of this process; `damprig dem fit` under mpirun sends them to
// the other ranks, which run them with a TrialSimulator of their own.
using RunBatch = std::function<void(const std::vector<RunRequest>& requests,
                                    std::vector<SimulatedDecay>& results,
                                    const std::function<void(std::size_t)>& done)>;

struct FitOptions {
  int threads = 1;
  std::filesystem::path cache;  // "" : no cache on disk
  std::function<void(const FitProgress&)> progress;
  std::function<void(const FitEstimate&)> estimate;  // once, before the exploration
  RunBatch runner;                                   // empty: `threads` threads of this process
};

// A point the fit ran: its physical values, its cost (0.5 chi^2 of its seed-mean against the
// measurement, the DEM's noise over its seeds included), and why it failed when it did.
struct DesignPoint {
  std::vector<double> parameters;
  std::string phase;  // "explore", "refine", "check"
  int round = 0;
  bool ok = false;
  std::string error;
  double cost = 0.0;  // infinite when not ok
};

struct TargetResiduals {
  std::string name;
  std::size_t bins = 0;             // the target's amplitude bins (PreparedTarget::bins)
  std::vector<double> amplitude_m;  // used bins' centres
  std::vector<double> measured_damping_ratio;
  std::vector<double> simulated_damping_ratio;  // at the best point, over the check's seeds
  std::vector<double> damping_sigma;            // the likelihood's sigma (measurement and DEM)
  std::vector<double> dem_damping_sigma;        // the DEM's seed-to-seed part (one run)
  std::vector<double> measured_frequency_hz;
  std::vector<double> simulated_frequency_hz;
  std::vector<double> frequency_sigma;  // relative
  std::vector<double> dem_frequency_sigma;
  std::vector<double> residuals;  // whitened: per used bin zeta, then f / f_meas - 1
};

// The posterior on its last quadrature pass, in physical values.
struct PosteriorPoints {
  std::vector<double> parameters;  // points x n, row-major
  std::vector<double> log_density;
  std::vector<double> weight;  // sums to 1
  bool grid = false;           // a regular grid (n <= 2): grid_size points along each axis
  int grid_size = 0;
  double level_68 = 0.0;  // ln density bounding the 68 % and 95 % highest-density regions
  double level_95 = 0.0;
};

struct FitResult {
  // "converged" (the emulator is as good as asked where the posterior lies), "budget" (max_runs or
  // max_rounds reached first: the intervals hold the emulator's remaining variance), "failed" (no
  // start could make progress: too few points ran; `message` says why, the rest is what ran).
  std::string status;
  std::string message;
  std::vector<std::string> names;
  std::vector<double> start;
  std::vector<double> values;          // the best point (reported, checked at fresh seeds)
  std::vector<double> posterior_mean;  // per parameter
  std::vector<double> std_errors;      // the posterior's standard deviation
  std::vector<double> lower_95;        // equal-tailed marginal intervals
  std::vector<double> upper_95;
  std::vector<double> lower_68;
  std::vector<double> upper_68;
  std::vector<double> correlation;             // n x n, row-major, of the posterior
  std::vector<double> singular_values;         // of the emulator's whitened Jacobian in z
  std::vector<double> right_singular_vectors;  // n x n, row-major, column k goes with value k
  std::vector<double> sensitivity;  // per parameter: share of the explored cost's variance its
                                    // quadratic alone explains
  double cost = 0.0;                // 0.5 chi^2 of the check at the best point
  double reduced_chi_square = 0.0;  // chi^2 / (m - n) of the check
  // Whether the misfit is what the noise gives: chi^2 / dof within 3 standard deviations
  // (sqrt(2 / dof)) of 1. When not, the model misses the data (or the noise is larger than
  // measured), and the intervals are those of the widened likelihood (discrepancy_scale).
  bool consistent_with_noise = false;
  // The factor on the data's covariance in the reported posterior: max(1, chi^2 / dof) of the
  // check (a Birge ratio), so that a misfit beyond the noise widens the intervals.
  double discrepancy_scale = 1.0;
  double emulator_share = 0.0;  // the emulator's variance over the data's, posterior average
  int rounds = 0;
  std::vector<DesignPoint> design;
  std::vector<TargetResiduals> targets;
  std::vector<SimulatedDecay> simulations;    // every run asked for, in order
  std::vector<std::string> calibrated_cases;  // TOML text per target
  PosteriorPoints posterior;
  std::size_t residual_count = 0;
  double wall_time_s = 0.0;
};

// Reads the results (and system) file and the cases, and puts the measurement on its bins; throws
// damprig::Error naming FIT.toml, the target and what is missing (no such decay, too few cycles in
// the amplitude range, a speed outside SYSTEM.h5's range, a decay that two targets select).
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

// A DEM run reduced as a fit reduces its trials: recorded with the cam's hold before it (as
// `damprig synth dem-campaign` records a release), reduced with `settings` under `configuration`,
// the first accepted decay's per-cycle points kept; ok = false with the reason when there is none.
// Fills ok, error, the curve and steps.
SimulatedDecay reduce_run(const dem::DemCase& c,
                          const dem::DemRunResult& run,
                          const rig::ReductionSettings& settings,
                          const std::string& configuration,
                          const std::string& case_sha256);

// The reduction settings a results file was made with (rotation orders, noise floor, from its
// provenance; the defaults when it does not say).
rig::ReductionSettings reduction_settings_of(const rig::ResultsFile& results);

// The case a target runs with `values` (physical, the config's order) and insertion `seed`.
dem::DemCase trial_case(const FitConfig& config,
                        const PreparedTarget& target,
                        const std::vector<double>& values,
                        std::uint64_t seed);

// The time steps a run of the target takes at `values` (the case's procedure over its stable time
// step): how the box's corners compare in cost before any run.
double trial_steps(const FitConfig& config,
                   const PreparedTarget& target,
                   const std::vector<double>& values);

// The whole calibration. Bad input throws damprig::Error; a fit that cannot make progress (too few
// of its points ran) is a result with status "failed", holding what ran.
FitResult run_fit(const FitConfig& config, const FitOptions& options = {});

// The calibrated case file of a target: the case file's keys with the fitted values (TOML).
std::string calibrated_case_text(const FitConfig& config,
                                 const PreparedTarget& target,
                                 const std::vector<double>& values);

// FIT.h5's format version this build writes and reads.
inline constexpr int kFitFormatVersion = 2;

// Writes FIT.h5 atomically (docs/dem-fit.md, "FIT.h5"), with provenance.
void write_fit(const std::filesystem::path& path,
               const FitConfig& config,
               const FitResult& result,
               const std::string& version,
               const std::string& commit);

// What `damprig plot fit` and `damprig dem predict` read of a FIT.h5: the parameters with their
// intervals, the design, the per-target curves and the posterior; throws damprig::Error naming the
// file when it is not one, or one of another format version.
struct FitSummary {
  std::string name;
  std::string status;
  std::string message;
  double reduced_chi_square = 0.0;
  bool consistent_with_noise = false;  // the check's misfit is what the noise explains
  double discrepancy_scale = 1.0;      // the model-discrepancy factor on the data's covariance
  int seed = 1;
  int seeds_per_point = 1;
  std::vector<std::string> names;
  std::vector<std::vector<std::string>> keys;  // the case-file keys each parameter sets
  std::vector<double> values;
  std::vector<double> std_errors;
  std::vector<double> lower_95;
  std::vector<double> upper_95;
  std::vector<double> lower;  // the box
  std::vector<double> upper;
  std::vector<DesignPoint> design;
  std::vector<TargetResiduals> targets;
  PosteriorPoints posterior;
  // The measurement's sigma per kind, the median over the fit's bins (zeta, relative f): the
  // measurement noise a prediction band adds.
  double measured_damping_sigma = 0.0;
  double measured_frequency_sigma = 0.0;
};
FitSummary read_fit(const std::filesystem::path& path);

// The fitted parameters of a FIT.h5: key -> value, for `damprig dem predict`; throws
// damprig::Error naming the file when it is not one.
std::vector<std::pair<std::string, double>> read_fitted_keys(const std::filesystem::path& path);

// `count` parameter sets drawn from the posterior of a FIT.h5 by systematic resampling of its
// weights (deterministic: the same file gives the same draws), each as key -> value.
std::vector<std::vector<std::pair<std::string, double>>> posterior_draws(const FitSummary& fit,
                                                                         std::size_t count);

}  // namespace damprig::dem_fit

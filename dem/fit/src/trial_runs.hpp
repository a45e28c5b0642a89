// Private to dem_fit: the DEM runs of a fit. TrialRuns asks the simulator (on this process's
// threads, or through FitOptions::runner on MPI ranks) for what is not known yet, keeps every run
// in memory and in the on-disk cache as soon as it ends, retries a run that fails at another seed,
// and reports progress. evaluate_points turns points into seed-averaged output vectors.
#pragma once

#include <Eigen/Dense>
#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "damprig/dem_fit/calibration.hpp"
#include "noise_model.hpp"
#include "run_cache.hpp"

namespace damprig::dem_fit::detail {

class TrialRuns {
 public:
  TrialRuns(const FitConfig& config,
            const std::vector<PreparedTarget>& targets,
            const FitOptions& options,
            const TrialSimulator& simulator);

  // The runs asked for, in order; those not yet known are run `threads` at a time (the same
  // request twice in a batch is one run). Each run is logged under `phase`.
  std::vector<SimulatedDecay> run(const std::vector<RunRequest>& requests,
                                  const std::string& phase);

  // The progress line's state: the phase, the round, the current best estimate and the runs
  // planned in all (for the time left).
  void set_phase(const std::string& phase, int round, const std::vector<double>& best);
  void set_planned(std::size_t runs) { planned_ = runs; }
  std::size_t runs_done() const { return done_; }
  // The mean wall time of the runs made so far on one thread [s] (0 before any).
  double mean_run_time_s() const;
  const std::vector<SimulatedDecay>& log() const { return log_; }

 private:
  std::string key_of(const RunRequest& r) const;
  void report_progress() const;

  const FitConfig& config_;
  const std::vector<PreparedTarget>& targets_;
  const FitOptions& options_;
  const TrialSimulator& simulator_;
  RunCache cache_;
  std::chrono::steady_clock::time_point start_;
  std::vector<double> start_values_;
  std::map<std::string, SimulatedDecay> known_;
  std::vector<SimulatedDecay> log_;
  mutable std::mutex mutex_;
  std::string phase_ = "start";
  int round_ = 0;
  std::vector<double> best_;
  std::size_t done_ = 0;
  std::size_t running_ = 0;
  std::size_t planned_ = 0;
  double run_time_sum_s_ = 0.0;
  std::size_t timed_runs_ = 0;
};

// A point evaluated on every target at `seeds` seeds: the per-seed output vectors (the noise
// model's layout, all targets concatenated) and their mean, or why it has none.
struct EvaluatedPoint {
  std::vector<double> values;  // physical
  Eigen::VectorXd z;           // in the unit cube
  bool ok = false;
  std::string error;  // "target 'NAME' (seed S): reason" of the last failure
  std::vector<Eigen::VectorXd> per_seed;
  Eigen::VectorXd mean;
};

// Evaluates points: seeds first_seed ... first_seed + seeds - 1 on every target; a run that fails
// is retried twice at first_seed + kRetrySeedOffset * attempt + its offset before the point counts
// as failed.
std::vector<EvaluatedPoint> evaluate_points(TrialRuns& runs,
                                            const NoiseModel& noise,
                                            const FitConfig& config,
                                            const std::vector<std::vector<double>>& points,
                                            std::uint64_t first_seed,
                                            int seeds,
                                            const std::string& phase);

// Physical values <-> the unit cube of the config's parameters.
Eigen::VectorXd to_unit_cube(const FitConfig& config, const std::vector<double>& values);
std::vector<double> from_unit_cube(const FitConfig& config, const Eigen::VectorXd& z);

// "restitution = 0.7, friction = 0.2"
std::string describe(const FitConfig& config, const std::vector<double>& values);

}  // namespace damprig::dem_fit::detail

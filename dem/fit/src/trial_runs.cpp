// The DEM runs of a fit: the trial case, its simulation and reduction (TrialSimulator), and the
// bookkeeping of every run (TrialRuns: cache, retries, progress).
#include "trial_runs.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/parallel_jobs.hpp"
#include "damprig/core/version.hpp"
#include "damprig/dem/procedure.hpp"
#include "damprig/dem_recording/run_recording.hpp"

namespace damprig::dem_fit {
namespace {

using damprig::detail::message;
using Clock = std::chrono::steady_clock;

constexpr int kRetries = 2;

}  // namespace

struct TrialSimulator::Beds {
  struct Entry {
    std::once_flag once;
    dem::BedState bed;
    std::string error;
  };
  std::mutex mutex;
  std::map<std::pair<std::size_t, std::uint64_t>, std::unique_ptr<Entry>> entries;
};

TrialSimulator::TrialSimulator(const FitConfig& config,
                               const std::vector<PreparedTarget>& targets,
                               rig::ReductionSettings settings)
    : config_(config),
      targets_(targets),
      settings_(std::move(settings)),
      beds_(std::make_unique<Beds>()) {}

TrialSimulator::~TrialSimulator() = default;

// One run: simulate, write as a recording in memory, reduce as the measurement was.
SimulatedDecay TrialSimulator::simulate(const RunRequest& r) const {
  SimulatedDecay s;
  s.target = r.target;
  s.parameters = r.values;
  s.seed = r.seed;
  const PreparedTarget& t = targets_.at(r.target);
  const auto started = Clock::now();
  try {
    const dem::DemCase c = trial_case(config_, t, r.values, r.seed);
    dem::DemRunResult run;
    if (config_.solver.reuse_settled_bed) {
      Beds::Entry* entry = nullptr;
      {
        std::lock_guard<std::mutex> lock(beds_->mutex);
        auto& slot = beds_->entries[{r.target, r.seed}];
        if (!slot) slot = std::make_unique<Beds::Entry>();
        entry = slot.get();
      }
      std::call_once(entry->once, [&] {
        std::vector<double> start;
        for (const auto& p : config_.parameters) start.push_back(p.start);
        try {
          entry->bed = dem::settle_bed(trial_case(config_, t, start, r.seed)).bed;
        } catch (const std::exception& e) {
          entry->error = message("settling the bed (seed ", r.seed, ") failed: ", e.what());
        }
      });
      if (!entry->error.empty()) throw Error(entry->error);
      const dem::BedPhase held = dem::ramp_bed(c, entry->bed);
      run = dem::record_release(c, held.bed);
      run.steps += held.steps;
    } else {
      run = dem::run_dem_case(c);
    }
    const SimulatedDecay reduced =
        reduce_run(c, run, settings_, t.target.configuration, t.case_sha256);
    s.ok = reduced.ok;
    s.error = reduced.error;
    s.steps = reduced.steps;
    s.amplitude_m = reduced.amplitude_m;
    s.frequency_hz = reduced.frequency_hz;
    s.damping_ratio = reduced.damping_ratio;
  } catch (const std::exception& e) {
    s.ok = false;
    s.error = e.what();
  }
  s.wall_time_s = std::chrono::duration<double>(Clock::now() - started).count();
  return s;
}

SimulatedDecay reduce_run(const dem::DemCase& c,
                          const dem::DemRunResult& run,
                          const rig::ReductionSettings& settings,
                          const std::string& configuration,
                          const std::string& case_sha256) {
  SimulatedDecay s;
  s.steps = run.steps;
  dem_recording::RunProvenance provenance;
  provenance.tool = "damprig dem fit";
  provenance.version = damprig::version();
  provenance.commit = damprig::git_commit();
  provenance.case_sha256 = case_sha256;
  // Recorded as the rig records a release: the cam's hold before it, so that the segmentation
  // accepts the run as it accepts the campaign's record of the same run.
  const rig::Recording recording = dem_recording::with_lead_in(
      dem_recording::run_recording(c, run, provenance), kReleaseLeadInS);
  const rig::RecordingReduction reduced = rig::reduce_recording(recording, settings, configuration);
  const rig::DecayResult* decay = nullptr;
  std::string why = "the reduction found no decay";
  for (const auto& d : reduced.decays) {
    if (d.accepted && d.curve.size() >= 2) {
      decay = &d;
      break;
    }
    if (!d.reason.empty()) why = "the decay was rejected: " + d.reason;
  }
  if (decay == nullptr) {
    s.ok = false;
    s.error = why;
    return s;
  }
  for (const auto& p : decay->curve) {
    if (!std::isfinite(p.amplitude_m) || !std::isfinite(p.natural_frequency_hz) ||
        !std::isfinite(p.damping_ratio))
      continue;
    s.amplitude_m.push_back(p.amplitude_m);
    s.frequency_hz.push_back(p.natural_frequency_hz);
    s.damping_ratio.push_back(p.damping_ratio);
  }
  s.ok = s.amplitude_m.size() >= 2;
  if (!s.ok) s.error = "the simulated decay has fewer than two usable cycles";
  return s;
}

dem::DemCase trial_case(const FitConfig& config,
                        const PreparedTarget& target,
                        const std::vector<double>& values,
                        std::uint64_t seed) {
  dem::DemCase c = target.base;
  for (std::size_t k = 0; k < values.size(); ++k) {
    for (const auto& key : config.parameters[k].keys)
      apply_parameter(c, key, values[k], target.base);
  }
  c.seed = seed;
  // A trial is judged by its motion alone: the contacts' energy books (about 7 % of a step) are
  // left out, which changes no number of the motion.
  c.energy_books = false;
  return c;
}

double trial_steps(const FitConfig& config,
                   const PreparedTarget& target,
                   const std::vector<double>& values) {
  const dem::DemCase c = trial_case(config, target, values, 1);
  const double simulated_s = c.ramp_s + c.hold_max_s + c.decay_s;
  return simulated_s / dem::case_time_step_s(c);
}

namespace detail {

std::string describe(const FitConfig& config, const std::vector<double>& values) {
  std::ostringstream out;
  out.precision(6);
  for (std::size_t k = 0; k < values.size(); ++k)
    out << (k ? ", " : "") << config.parameters[k].name << " = " << values[k];
  return out.str();
}

Eigen::VectorXd to_unit_cube(const FitConfig& config, const std::vector<double>& values) {
  Eigen::VectorXd z(static_cast<Eigen::Index>(values.size()));
  for (std::size_t k = 0; k < values.size(); ++k)
    z(static_cast<Eigen::Index>(k)) = to_unit(config.parameters[k], values[k]);
  return z;
}

std::vector<double> from_unit_cube(const FitConfig& config, const Eigen::VectorXd& z) {
  std::vector<double> v(static_cast<std::size_t>(z.size()));
  for (std::size_t k = 0; k < v.size(); ++k)
    v[k] = from_unit(config.parameters[k], std::clamp(z(static_cast<Eigen::Index>(k)), 0.0, 1.0));
  return v;
}

TrialRuns::TrialRuns(const FitConfig& config,
                     const std::vector<PreparedTarget>& targets,
                     const FitOptions& options,
                     const TrialSimulator& simulator)
    : config_(config),
      targets_(targets),
      options_(options),
      simulator_(simulator),
      cache_(options.cache),
      start_(Clock::now()) {
  for (const auto& p : config_.parameters) start_values_.push_back(p.start);
  best_ = start_values_;
}

std::string TrialRuns::key_of(const RunRequest& r) const {
  const PreparedTarget& t = targets_[r.target];
  std::ostringstream k;
  k << "damprig fit run 2\nversion " << damprig::version() << " commit " << damprig::git_commit()
    << "\ncase " << t.case_sha256 << "\nspeed " << exact(t.base.rotation_speed_rev_s) << " m_e "
    << exact(t.base.equivalent_mass_kg) << " f_n " << exact(t.base.natural_frequency_hz) << " zeta "
    << exact(t.base.damping_ratio) << "\nseed " << r.seed << "\n";
  for (std::size_t p = 0; p < r.values.size(); ++p) {
    for (const auto& key : config_.parameters[p].keys)
      k << key << " = " << exact(r.values[p]) << "\n";
  }
  const rig::ReductionSettings& settings = simulator_.settings();
  k << "reduction " << settings.rotation_orders << ' ' << exact(settings.noise_floor_factor)
    << "\nlead-in " << exact(kReleaseLeadInS) << "\n";
  if (config_.solver.reuse_settled_bed) {
    k << "settled with";
    for (double v : start_values_) k << ' ' << exact(v);
    k << "\n";
  }
  return damprig::sha256_text(k.str());
}

std::vector<SimulatedDecay> TrialRuns::run(const std::vector<RunRequest>& requests,
                                           const std::string& phase) {
  std::vector<SimulatedDecay> out(requests.size());
  std::vector<std::size_t> missing;
  for (std::size_t k = 0; k < requests.size(); ++k) {
    const std::string key = key_of(requests[k]);
    if (const auto it = known_.find(key); it != known_.end()) {
      out[k] = it->second;
      out[k].from_cache = true;
    } else if (auto hit = cache_.find(key)) {
      out[k] = *hit;
      known_[key] = out[k];
    } else {
      missing.push_back(k);
    }
    out[k].key = key;
  }
  // The same request twice in one batch is one run.
  std::vector<std::size_t> unique;
  for (std::size_t k : missing) {
    const bool seen = std::any_of(
        unique.begin(), unique.end(), [&](std::size_t u) { return out[u].key == out[k].key; });
    if (!seen) unique.push_back(k);
  }
  std::vector<RunRequest> batch;
  for (std::size_t k : unique) batch.push_back(requests[k]);
  std::vector<SimulatedDecay> results(batch.size());
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = batch.size();
    report_progress();
  }
  // Each run is kept (and cached on disk) the moment it ends: a killed fit loses only the runs
  // still going.
  const auto done = [&](std::size_t j) {
    SimulatedDecay& s = results[j];
    s.key = out[unique[j]].key;
    cache_.store(s);
    std::lock_guard<std::mutex> lock(mutex_);
    run_time_sum_s_ += s.wall_time_s;
    ++timed_runs_;
    --running_;
    ++done_;
    report_progress();
  };
  if (options_.runner) {
    options_.runner(batch, results, done);
  } else {
    damprig::run_jobs(batch.size(), options_.threads, [&](std::size_t j) {
      results[j] = simulator_.simulate(batch[j]);
      done(j);
    });
  }
  for (std::size_t j = 0; j < unique.size(); ++j) {
    results[j].key = out[unique[j]].key;
    known_[results[j].key] = results[j];
  }
  for (std::size_t k : missing) {
    const std::string key = out[k].key;
    out[k] = known_.at(key);
    // A later copy of a request in the batch shares the first one's run.
    out[k].from_cache = std::find(unique.begin(), unique.end(), k) == unique.end();
  }
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k].target = requests[k].target;
    out[k].parameters = requests[k].values;
    out[k].seed = requests[k].seed;
    out[k].phase = phase;
    log_.push_back(out[k]);
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = 0;
  }
  return out;
}

void TrialRuns::set_phase(const std::string& phase, int round, const std::vector<double>& best) {
  std::lock_guard<std::mutex> lock(mutex_);
  phase_ = phase;
  round_ = round;
  best_ = best;
  report_progress();
}

double TrialRuns::mean_run_time_s() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return timed_runs_ == 0 ? 0.0 : run_time_sum_s_ / static_cast<double>(timed_runs_);
}

void TrialRuns::report_progress() const {
  if (!options_.progress) return;
  FitProgress p;
  p.phase = phase_;
  p.round = round_;
  p.parameters = best_;
  p.runs_done = done_;
  p.runs_running = running_;
  p.runs_planned = std::max(planned_, log_.size() + running_);
  p.elapsed_s = std::chrono::duration<double>(Clock::now() - start_).count();
  const double per_run =
      timed_runs_ == 0 ? 0.0 : run_time_sum_s_ / static_cast<double>(timed_runs_);
  const double left = static_cast<double>(p.runs_planned) - static_cast<double>(log_.size());
  p.left_s = std::max(0.0, left) * per_run / std::max(1, options_.threads);
  options_.progress(p);
}

std::vector<EvaluatedPoint> evaluate_points(TrialRuns& runs,
                                            const NoiseModel& noise,
                                            const FitConfig& config,
                                            const std::vector<std::vector<double>>& points,
                                            std::uint64_t first_seed,
                                            int seeds,
                                            const std::string& phase) {
  const std::size_t targets = noise.targets();
  const auto per_point = targets * static_cast<std::size_t>(seeds);
  std::vector<EvaluatedPoint> out(points.size());
  // runs_of[p][t * seeds + k]: the run of point p, target t, seed slot k.
  std::vector<std::vector<SimulatedDecay>> runs_of(points.size(),
                                                   std::vector<SimulatedDecay>(per_point));
  std::vector<std::vector<std::string>> failures(points.size());
  std::vector<std::array<std::size_t, 3>> pending;  // point, target, slot
  for (std::size_t p = 0; p < points.size(); ++p) {
    for (std::size_t t = 0; t < targets; ++t) {
      for (int k = 0; k < seeds; ++k) pending.push_back({p, t, static_cast<std::size_t>(k)});
    }
  }
  for (int attempt = 0; attempt <= kRetries && !pending.empty(); ++attempt) {
    std::vector<RunRequest> requests;
    for (const auto& [p, t, k] : pending) {
      const std::uint64_t seed =
          first_seed + kRetrySeedOffset * static_cast<std::uint64_t>(attempt) + k;
      requests.push_back({t, points[p], seed});
    }
    const auto results = runs.run(requests, phase);
    std::vector<std::array<std::size_t, 3>> again;
    for (std::size_t i = 0; i < pending.size(); ++i) {
      const auto& [p, t, k] = pending[i];
      if (results[i].ok) {
        runs_of[p][t * static_cast<std::size_t>(seeds) + k] = results[i];
      } else {
        failures[p].push_back(message("target '",
                                      (t < config.targets.size() ? config.targets[t].name : ""),
                                      "' (seed ",
                                      results[i].seed,
                                      "): ",
                                      results[i].error));
        again.push_back(pending[i]);
      }
    }
    pending = std::move(again);
  }
  std::vector<bool> failed(points.size(), false);
  for (const auto& [p, t, k] : pending) failed[p] = true;
  const auto m = static_cast<Eigen::Index>(noise.size());
  for (std::size_t p = 0; p < points.size(); ++p) {
    EvaluatedPoint& e = out[p];
    e.values = points[p];
    e.z = to_unit_cube(config, points[p]);
    e.ok = !failed[p];
    if (!e.ok) {
      e.error = failures[p].back();
      continue;
    }
    e.mean = Eigen::VectorXd::Zero(m);
    for (int k = 0; k < seeds; ++k) {
      Eigen::VectorXd v(m);
      for (std::size_t t = 0; t < targets; ++t) {
        v.segment(static_cast<Eigen::Index>(noise.offset(t)),
                  static_cast<Eigen::Index>(noise.target_size(t))) =
            noise.outputs(
                t, runs_of[p][t * static_cast<std::size_t>(seeds) + static_cast<std::size_t>(k)]);
      }
      e.mean += v / static_cast<double>(seeds);
      e.per_seed.push_back(std::move(v));
    }
  }
  return out;
}

}  // namespace detail

}  // namespace damprig::dem_fit

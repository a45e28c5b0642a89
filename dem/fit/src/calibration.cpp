#include "damprig/dem_fit/calibration.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <boost/random/sobol.hpp>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/parallel_jobs.hpp"
#include "damprig/core/version.hpp"
#include "damprig/dem/procedure.hpp"
#include "damprig/dem_recording/run_recording.hpp"
#include "damprig/rig/results.hpp"
#include "damprig/rig/system_characterization.hpp"
#include "run_cache.hpp"

namespace damprig::dem_fit {
namespace {

namespace fs = std::filesystem;
using damprig::detail::message;
using Clock = std::chrono::steady_clock;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Below these a whitening sigma would be a division by (almost) zero: a bin whose points agree to
// machine precision says nothing about the noise.
constexpr double kDampingSigmaFloor = 1e-6;
constexpr double kFrequencySigmaFloor = 1e-6;

std::string describe(const FitConfig& config, const std::vector<double>& values) {
  std::ostringstream out;
  for (std::size_t k = 0; k < values.size(); ++k)
    out << (k ? ", " : "") << config.parameters[k].name << " = " << values[k];
  return out.str();
}

double number_from(const nlohmann::json& j, const char* key, double fallback) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

rig::ReductionSettings settings_from(const rig::ResultsFile& results) {
  rig::ReductionSettings s;
  const auto it = results.provenance.find("parameters");
  if (it != results.provenance.end() && std::holds_alternative<std::string>(it->second)) {
    try {
      const auto j = nlohmann::json::parse(std::get<std::string>(it->second));
      s.rotation_orders = static_cast<int>(number_from(j, "rotation_orders", s.rotation_orders));
      s.noise_floor_factor = number_from(j, "noise_floor_factor", s.noise_floor_factor);
    } catch (const std::exception&) {
      // an older results file: the defaults
    }
  }
  return s;
}

double mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double standard_deviation(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

using Request = RunRequest;

// Runs, caches and logs the DEM simulations of a fit and turns them into residuals.
class Evaluator {
 public:
  Evaluator(const FitConfig& config,
            std::vector<PreparedTarget>& targets,
            const FitOptions& options,
            const TrialSimulator& simulator)
      : config_(config),
        targets_(targets),
        options_(options),
        simulator_(simulator),
        cache_(options.cache),
        start_(Clock::now()) {
    for (const auto& p : config_.parameters) start_values_.push_back(p.start);
  }

  std::size_t residual_count() const {
    std::size_t m = 0;
    for (const auto& t : targets_) m += t.used_bins.size() * kinds();
    return m;
  }

  // The runs asked for, in order; those not yet known are run `threads` at a time.
  std::vector<SimulatedDecay> run(const std::vector<Request>& requests) {
    std::vector<SimulatedDecay> out(requests.size());
    std::vector<std::size_t> missing;
    for (std::size_t k = 0; k < requests.size(); ++k) {
      const std::string key = key_of(requests[k]);
      if (const auto it = known_.find(key); it != known_.end()) {
        out[k] = it->second;
        out[k].from_cache = true;
      } else if (auto hit = cache_.find(key)) {
        out[k] = *hit;
      } else {
        out[k].key = key;
        missing.push_back(k);
      }
      out[k].target = requests[k].target;
      out[k].parameters = requests[k].values;
      out[k].seed = requests[k].seed;
    }
    // The same point twice in one batch is one run.
    std::vector<std::size_t> unique;
    for (std::size_t k : missing) {
      const bool seen = std::any_of(
          unique.begin(), unique.end(), [&](std::size_t u) { return out[u].key == out[k].key; });
      if (!seen) unique.push_back(k);
    }
    running_ = unique.size();
    report_progress();
    std::vector<RunRequest> batch;
    for (std::size_t k : unique) batch.push_back(requests[k]);
    std::vector<SimulatedDecay> results(batch.size());
    const auto done = [&] {
      std::lock_guard<std::mutex> lock(progress_mutex_);
      --running_;
      ++done_;
      report_progress();
    };
    if (options_.runner) {
      options_.runner(batch, results, done);
    } else {
      damprig::run_jobs(batch.size(), options_.threads, [&](std::size_t j) {
        results[j] = simulator_.simulate(batch[j]);
        done();
      });
    }
    for (std::size_t j = 0; j < unique.size(); ++j) {
      const std::string key = out[unique[j]].key;
      out[unique[j]] = std::move(results[j]);
      out[unique[j]].key = key;
      out[unique[j]].target = requests[unique[j]].target;
      out[unique[j]].parameters = requests[unique[j]].values;
      out[unique[j]].seed = requests[unique[j]].seed;
    }
    running_ = 0;
    for (std::size_t k : unique) {
      cache_.store(out[k]);
      known_[out[k].key] = out[k];
    }
    for (std::size_t k : missing) {
      if (std::find(unique.begin(), unique.end(), k) != unique.end()) continue;
      const auto& first = known_.at(out[k].key);
      out[k].ok = first.ok;
      out[k].error = first.error;
      out[k].amplitude_m = first.amplitude_m;
      out[k].frequency_hz = first.frequency_hz;
      out[k].damping_ratio = first.damping_ratio;
      out[k].steps = first.steps;
      out[k].wall_time_s = first.wall_time_s;
      out[k].from_cache = true;
    }
    for (const auto& s : out) log_.push_back(s);
    return out;
  }

  // The whitened residuals of every target at each point, each simulated value the mean over the
  // point's seeds_per_point seeds from `seed` on; errors[p] says why point p has none.
  bool residuals(const std::vector<std::vector<double>>& points,
                 std::uint64_t seed,
                 std::vector<std::vector<double>>& residuals_out,
                 std::vector<std::string>& errors) {
    const std::size_t seeds = static_cast<std::size_t>(config_.solver.seeds_per_point);
    std::vector<Request> requests;
    for (const auto& v : points) {
      for (std::size_t t = 0; t < targets_.size(); ++t) {
        for (std::size_t k = 0; k < seeds; ++k) requests.push_back({t, v, seed + k});
      }
    }
    const auto runs = run(requests);
    residuals_out.assign(points.size(), {});
    errors.assign(points.size(), "");
    bool all = true;
    for (std::size_t p = 0; p < points.size(); ++p) {
      for (std::size_t t = 0; t < targets_.size() && errors[p].empty(); ++t) {
        std::vector<const SimulatedDecay*> group;
        for (std::size_t k = 0; k < seeds; ++k) {
          const SimulatedDecay& s = runs[(p * targets_.size() + t) * seeds + k];
          if (!s.ok) {
            errors[p] = message(targets_[t].target.name, " (seed ", s.seed, "): ", s.error);
            break;
          }
          group.push_back(&s);
        }
        if (!errors[p].empty()) break;
        const auto r = whiten(t, simulated_vector(t, group));
        residuals_out[p].insert(residuals_out[p].end(), r.begin(), r.end());
      }
      if (!errors[p].empty()) {
        residuals_out[p].clear();
        all = false;
      }
    }
    return all;
  }

  // The simulated side of a target's residual vector, the mean over `runs`: per used bin zeta (when
  // its weight is not 0), then f / f_meas - 1 (likewise).
  std::vector<double> simulated_vector(std::size_t t,
                                       const std::vector<const SimulatedDecay*>& runs) const {
    const PreparedTarget& target = targets_[t];
    std::vector<double> v(target.used_bins.size() * kinds(), 0.0);
    for (const SimulatedDecay* s : runs) {
      const auto on = simulated_on_bins(
          s->amplitude_m, s->frequency_hz, s->damping_ratio, target.measured.edges_m);
      std::size_t i = 0;
      for (std::size_t b : target.used_bins) {
        if (config_.residuals.damping_weight > 0.0) v[i++] += on.damping_ratio[b];
        if (config_.residuals.frequency_weight > 0.0)
          v[i++] += on.frequency_hz[b] / target.measured.frequency_hz[b] - 1.0;
      }
    }
    for (double& x : v) x /= static_cast<double>(runs.size());
    return v;
  }

  // The measured side in the same layout (the relative frequency difference is 0 there).
  std::vector<double> measured_vector(std::size_t t) const {
    const PreparedTarget& target = targets_[t];
    std::vector<double> v;
    for (std::size_t b : target.used_bins) {
      if (config_.residuals.damping_weight > 0.0) v.push_back(target.measured.damping_ratio[b]);
      if (config_.residuals.frequency_weight > 0.0) v.push_back(0.0);
    }
    return v;
  }

  // The measured variances in the same layout, each with its floor.
  std::vector<double> measured_variance(std::size_t t) const {
    const PreparedTarget& target = targets_[t];
    std::vector<double> v;
    for (std::size_t b : target.used_bins) {
      if (config_.residuals.damping_weight > 0.0)
        v.push_back(std::pow(target.measured.damping_scatter[b], 2) +
                    kDampingSigmaFloor * kDampingSigmaFloor);
      if (config_.residuals.frequency_weight > 0.0)
        v.push_back(std::pow(target.measured.frequency_scatter[b], 2) +
                    kFrequencySigmaFloor * kFrequencySigmaFloor);
    }
    return v;
  }

  // The weight of each entry of the layout.
  std::vector<double> weights(std::size_t t) const {
    std::vector<double> w;
    for (std::size_t i = 0; i < targets_[t].used_bins.size(); ++i) {
      if (config_.residuals.damping_weight > 0.0) w.push_back(config_.residuals.damping_weight);
      if (config_.residuals.frequency_weight > 0.0) w.push_back(config_.residuals.frequency_weight);
    }
    return w;
  }

  // r = L^-1 (sim - meas) with L L^T the target's noise covariance over the weights.
  std::vector<double> whiten(std::size_t t, const std::vector<double>& simulated) const {
    const PreparedTarget& target = targets_[t];
    const auto k = static_cast<Eigen::Index>(simulated.size());
    const std::vector<double> measured = measured_vector(t);
    Eigen::VectorXd d(k);
    for (Eigen::Index i = 0; i < k; ++i)
      d(i) = simulated[static_cast<std::size_t>(i)] - measured[static_cast<std::size_t>(i)];
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
        l(target.noise_cholesky.data(), k, k);
    const Eigen::VectorXd r = l.triangularView<Eigen::Lower>().solve(d);
    return {r.data(), r.data() + r.size()};
  }

  // The noise covariance of a target from the seed repeats at one point: the measurement's variance
  // on the diagonal and the DEM's sample covariance over the seeds, divided by the seeds a point
  // averages, each entry over the product of its two weights; its Cholesky factor whitens.
  void set_noise(std::size_t t, const std::vector<std::vector<double>>& repeats) {
    PreparedTarget& target = targets_[t];
    const std::size_t k = target.used_bins.size() * kinds();
    const std::vector<double> var = measured_variance(t);
    const std::vector<double> w = weights(t);
    Eigen::MatrixXd dem =
        Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k));
    std::vector<double> m(k, 0.0);
    for (const auto& v : repeats) {
      for (std::size_t i = 0; i < k; ++i) m[i] += v[i] / static_cast<double>(repeats.size());
    }
    for (const auto& v : repeats) {
      if (repeats.size() < 2) break;
      for (std::size_t i = 0; i < k; ++i) {
        for (std::size_t j = 0; j < k; ++j) {
          dem(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) +=
              (v[i] - m[i]) * (v[j] - m[j]) / static_cast<double>(repeats.size() - 1);
        }
      }
    }
    dem /= static_cast<double>(config_.solver.seeds_per_point);
    Eigen::MatrixXd c = dem;
    for (std::size_t i = 0; i < k; ++i)
      c(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i)) += var[i];
    for (std::size_t i = 0; i < k; ++i) {
      for (std::size_t j = 0; j < k; ++j) {
        const auto a = static_cast<Eigen::Index>(i);
        const auto b = static_cast<Eigen::Index>(j);
        c(a, b) /= w[i] * w[j];
        dem(a, b) /= w[i] * w[j];
      }
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(c);
    DAMPRIG_CHECK(llt.info() == Eigen::Success,
                  "the residuals' noise covariance is not positive definite");
    const Eigen::MatrixXd l = llt.matrixL();
    target.noise_cholesky.assign(k * k, 0.0);
    target.noise_sigma.assign(k, 0.0);
    target.dem_sigma.assign(k, 0.0);
    for (std::size_t i = 0; i < k; ++i) {
      const auto a = static_cast<Eigen::Index>(i);
      for (std::size_t j = 0; j < k; ++j)
        target.noise_cholesky[i * k + j] = l(a, static_cast<Eigen::Index>(j));
      target.noise_sigma[i] = std::sqrt(c(a, a)) * w[i];
      target.dem_sigma[i] = std::sqrt(dem(a, a)) * w[i];
    }
    // The DEM's part after whitening, N = L^-1 S L^-T: what two runs at one point differ by.
    const Eigen::MatrixXd half = llt.matrixL().solve(dem);
    const Eigen::MatrixXd n = llt.matrixL().solve(half.transpose());
    target.dem_whitened_noise.assign(n.data(),
                                     n.data() + n.size());  // symmetric: the order does not matter
  }

  // The expected norm of the difference of the whitened residuals of two nearby points that differ
  // by the DEM's chaos alone: sqrt(2 trace N) over all targets.
  double difference_noise() const {
    double trace = 0.0;
    for (const auto& t : targets_) {
      const std::size_t k = t.noise_sigma.size();
      for (std::size_t i = 0; i < k; ++i) trace += t.dem_whitened_noise[i * k + i];
    }
    return std::sqrt(2.0 * trace);
  }

  // The standard deviation of the difference in cost between two nearby points with residuals r
  // that the DEM's chaos gives: sqrt(2 r^T N r).
  double cost_noise(const std::vector<double>& r) const {
    double s = 0.0;
    std::size_t offset = 0;
    for (const auto& t : targets_) {
      const std::size_t k = t.noise_sigma.size();
      for (std::size_t i = 0; i < k; ++i) {
        for (std::size_t j = 0; j < k; ++j)
          s += r[offset + i] * t.dem_whitened_noise[i * k + j] * r[offset + j];
      }
      offset += k;
    }
    return std::sqrt(2.0 * s);
  }

  const PreparedTarget& target(std::size_t t) const { return targets_[t]; }

  void set_phase(const std::string& phase,
                 int iteration,
                 double cost,
                 const std::vector<double>& values) {
    std::lock_guard<std::mutex> lock(progress_mutex_);
    phase_ = phase;
    iteration_ = iteration;
    cost_ = cost;
    values_ = values;
    report_progress();
  }

  const std::vector<SimulatedDecay>& log() const { return log_; }
  std::size_t kinds() const {
    return (config_.residuals.damping_weight > 0.0 ? 1u : 0u) +
           (config_.residuals.frequency_weight > 0.0 ? 1u : 0u);
  }

 private:
  std::string key_of(const Request& r) const {
    const PreparedTarget& t = targets_[r.target];
    std::ostringstream k;
    k << "damprig fit run 1\nversion " << damprig::version() << " commit " << damprig::git_commit()
      << "\ncase " << t.case_sha256 << "\nspeed " << detail::exact(t.base.rotation_speed_rev_s)
      << " m_e " << detail::exact(t.base.equivalent_mass_kg) << " f_n "
      << detail::exact(t.base.natural_frequency_hz) << " zeta "
      << detail::exact(t.base.damping_ratio) << "\nseed " << r.seed << "\n";
    for (std::size_t p = 0; p < r.values.size(); ++p) {
      for (const auto& key : config_.parameters[p].keys)
        k << key << " = " << detail::exact(r.values[p]) << "\n";
    }
    const rig::ReductionSettings& settings = simulator_.settings();
    k << "reduction " << settings.rotation_orders << ' '
      << detail::exact(settings.noise_floor_factor) << "\n";
    if (config_.solver.reuse_settled_bed) {
      k << "settled with";
      for (double v : start_values_) k << ' ' << detail::exact(v);
      k << "\n";
    }
    return damprig::sha256_text(k.str());
  }

  void report_progress() const {
    if (!options_.progress) return;
    FitProgress p;
    p.phase = phase_;
    p.iteration = iteration_;
    p.cost = cost_;
    p.parameters = values_;
    p.simulations_done = done_;
    p.simulations_running = running_;
    p.elapsed_s = std::chrono::duration<double>(Clock::now() - start_).count();
    options_.progress(p);
  }

  const FitConfig& config_;
  std::vector<PreparedTarget>& targets_;
  const FitOptions& options_;
  const TrialSimulator& simulator_;
  detail::RunCache cache_;
  Clock::time_point start_;
  std::vector<double> start_values_;
  std::map<std::string, SimulatedDecay> known_;
  std::vector<SimulatedDecay> log_;
  std::mutex progress_mutex_;
  std::string phase_ = "noise";
  int iteration_ = 0;
  double cost_ = 0.0;
  std::vector<double> values_;
  std::size_t done_ = 0;
  std::size_t running_ = 0;
};

// The box in u: ln lower .. ln upper for moduli and scales, unbounded for coefficients (the logit).
struct UnboundedBox {
  std::vector<double> lower;
  std::vector<double> upper;
};
UnboundedBox unbounded_box(const FitConfig& config) {
  const std::size_t n = config.parameters.size();
  UnboundedBox box{std::vector<double>(n, -kInfinity), std::vector<double>(n, kInfinity)};
  for (std::size_t k = 0; k < n; ++k) {
    if (config.parameters[k].transform == Transform::kLog) {
      box.lower[k] = std::log(config.parameters[k].lower);
      box.upper[k] = std::log(config.parameters[k].upper);
    }
  }
  return box;
}

std::vector<double> to_values(const FitConfig& config, const double* u) {
  std::vector<double> v(config.parameters.size());
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = from_unbounded(config.parameters[k], u[k]);
  return v;
}

double half_sum_of_squares(const std::vector<double>& r) {
  double s = 0.0;
  for (double x : r) s += x * x;
  return 0.5 * s;
}

// The DEM objective for Ceres: residuals at u, and the forward-difference Jacobian whose 1 + n runs
// go out together; a step whose change the DEM's noise could explain is taken again, longer.
class DemCost final : public ceres::CostFunction {
 public:
  DemCost(const FitConfig& config,
          Evaluator& evaluator,
          std::uint64_t seed,
          const std::vector<double>& u_lower,
          const std::vector<double>& u_upper)
      : config_(config), evaluator_(evaluator), seed_(seed), lower_(u_lower), upper_(u_upper) {
    set_num_residuals(static_cast<int>(evaluator.residual_count()));
    mutable_parameter_block_sizes()->push_back(static_cast<std::int32_t>(config.parameters.size()));
  }

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    const std::size_t n = config_.parameters.size();
    const std::size_t m = static_cast<std::size_t>(num_residuals());
    const double* u = parameters[0];
    const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    std::vector<std::vector<double>> points{to_values(config_, u)};
    std::vector<double> steps(n, 0.0);
    if (want_jacobian) {
      for (std::size_t j = 0; j < n; ++j) {
        steps[j] = step_for(u, j, config_.solver.jacobian_step);
        points.push_back(shifted(u, j, steps[j]));
      }
    }
    std::vector<std::vector<double>> r;
    std::vector<std::string> errors;
    evaluator_.residuals(points, seed_, r, errors);
    if (!errors[0].empty()) return false;  // Ceres steps back from a point whose run failed
    std::copy(r[0].begin(), r[0].end(), residuals);
    if (!want_jacobian) return true;
    for (std::size_t j = 0; j < n; ++j) {
      if (!errors[j + 1].empty()) return false;
    }
    // Two runs at nearby points differ by the DEM's chaos as well as by the slope: a column whose
    // change is within twice what that noise gives is measured again with a step three times as
    // long, at most twice (a chaotic slope would otherwise pass for a precise one).
    const double noise = evaluator_.difference_noise();
    double h = config_.solver.jacobian_step;
    for (int round = 0; round < 2; ++round) {
      std::vector<std::size_t> again;
      for (std::size_t j = 0; j < n; ++j) {
        if (change(r[0], r[j + 1]) < 2.0 * noise) again.push_back(j);
      }
      h = std::min(3.0 * h, 2.0);
      if (again.empty() || std::abs(steps[again.front()]) >= 2.0) break;
      std::vector<std::vector<double>> longer;
      for (std::size_t j : again) {
        steps[j] = step_for(u, j, h);
        longer.push_back(shifted(u, j, steps[j]));
      }
      std::vector<std::vector<double>> r2;
      evaluator_.residuals(longer, seed_, r2, errors);
      for (std::size_t i = 0; i < again.size(); ++i) {
        if (!errors[i].empty()) return false;
        r[again[i] + 1] = r2[i];
      }
    }
    for (std::size_t i = 0; i < m; ++i) {
      for (std::size_t j = 0; j < n; ++j)
        jacobians[0][i * n + j] = (r[j + 1][i] - r[0][i]) / steps[j];
    }
    return true;
  }

 private:
  // A forward step, backwards where it would leave the box of a bounded (log) parameter.
  double step_for(const double* u, std::size_t j, double h) const {
    return u[j] + h > upper_[j] ? -h : h;
  }
  std::vector<double> shifted(const double* u, std::size_t j, double h) const {
    std::vector<double> v(u, u + config_.parameters.size());
    v[j] += h;
    return to_values(config_, v.data());
  }
  static double change(const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
    return std::sqrt(s);
  }

  const FitConfig& config_;
  Evaluator& evaluator_;
  std::uint64_t seed_;
  std::vector<double> lower_;
  std::vector<double> upper_;
};

// Stops the search at the noise floor, and reports each iteration: once the fit is as good as the
// noise allows (chi^2 / dof consistent with 1) and a step is rejected or gains less than the DEM's
// chaos could give between two nearby points (or less than 1 in chi^2).
class NoiseFloor final : public ceres::IterationCallback {
 public:
  NoiseFloor(const FitConfig& config, Evaluator& evaluator, const double* u, std::uint64_t seed)
      : config_(config), evaluator_(evaluator), u_(u), seed_(seed) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    const std::vector<double> values = to_values(config_, u_);
    evaluator_.set_phase("solve", s.iteration, s.cost, values);
    if (s.iteration == 0) return ceres::SOLVER_CONTINUE;
    std::vector<std::vector<double>> r;
    std::vector<std::string> errors;
    evaluator_.residuals({values}, seed_, r, errors);  // known by now: costs no run
    const double noise = errors[0].empty() ? std::max(0.5, evaluator_.cost_noise(r[0])) : 0.5;
    // Only a fit the noise could explain is at the floor: chi^2 / dof within 3 of its standard
    // deviations (sqrt(2 / dof)) above 1. A worse one goes on (a rejected step shrinks the region).
    const double dof = static_cast<double>(evaluator_.residual_count() - config_.parameters.size());
    // (For a rejected step Ceres reports the rejected point's cost; the current one is that plus
    // the change.)
    const double current = s.step_is_successful ? s.cost : s.cost + s.cost_change;
    const bool explained = 2.0 * current / dof <= 1.0 + 3.0 * std::sqrt(2.0 / dof);
    // There, a rejected step is no information: the point it left may have been a lucky draw of
    // the noise (every accepted point is, a little), so a step from it is rejected by chance.
    if (explained && (!s.step_is_successful || s.cost_change < noise)) {
      reached = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }
  bool reached = false;

 private:
  const FitConfig& config_;
  Evaluator& evaluator_;
  const double* u_;
  std::uint64_t seed_;
};

struct Solve {
  std::vector<double> u;
  double cost = 0.0;
  int iterations = 0;
  std::string status;
  std::string report;
  std::vector<double> iteration_cost;
  std::vector<double> covariance;  // n x n in u
  bool covariance_ok = false;
};

Solve solve(const FitConfig& config,
            Evaluator& evaluator,
            std::vector<double> u,
            std::uint64_t seed,
            bool with_covariance) {
  const std::size_t n = config.parameters.size();
  const UnboundedBox box = unbounded_box(config);
  const std::vector<double>& lower = box.lower;
  const std::vector<double>& upper = box.upper;
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  problem.AddResidualBlock(new DemCost(config, evaluator, seed, lower, upper), nullptr, u.data());
  for (std::size_t k = 0; k < n; ++k) {
    if (config.parameters[k].transform == Transform::kLog) {
      problem.SetParameterLowerBound(u.data(), static_cast<int>(k), lower[k]);
      problem.SetParameterUpperBound(u.data(), static_cast<int>(k), upper[k]);
    }
  }
  ceres::Solver::Options options;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = config.solver.max_iterations;
  options.num_threads = 1;  // the DEM runs are the parallel part
  options.function_tolerance = 1e-8;
  options.parameter_tolerance = 1e-6;
  options.logging_type = ceres::SILENT;
  options.update_state_every_iteration = true;
  NoiseFloor floor(config, evaluator, u.data(), seed);
  options.callbacks.push_back(&floor);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  Solve out;
  out.u = u;
  out.cost = summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  // The brief report and the iterations, without Ceres' timings: the same fit gives the same text.
  std::ostringstream report;
  report << summary.BriefReport() << "\n" << summary.message << "\n";
  for (const auto& it : summary.iterations) {
    report << "iteration " << it.iteration << ": cost " << it.cost
           << " (of the point tried), change " << it.cost_change << ", |step| " << it.step_norm
           << ", radius " << it.trust_region_radius << (it.step_is_successful ? "" : " (rejected)")
           << "\n";
    out.iteration_cost.push_back(it.cost);
  }
  out.report = report.str();
  if (summary.termination_type == ceres::FAILURE) {
    throw Error(message(config.source.string(),
                        ": the solver failed at ",
                        describe(config, to_values(config, u.data())),
                        ": ",
                        summary.message));
  }
  out.status = floor.reached ? "noise_floor"
               : summary.termination_type == ceres::CONVERGENCE ||
                       summary.termination_type == ceres::USER_SUCCESS
                   ? "converged"
                   : "no_convergence";
  if (with_covariance) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank =
        -1;  // a combination the data cannot identify gets an infinite error, not a failure
    co.min_reciprocal_condition_number = 1e-14;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> blocks{{u.data(), u.data()}};
    out.covariance.assign(n * n, std::numeric_limits<double>::quiet_NaN());
    if (covariance.Compute(blocks, &problem)) {
      out.covariance_ok = covariance.GetCovarianceBlock(u.data(), u.data(), out.covariance.data());
    }
  }
  return out;
}

// Points of a Sobol design in the box: uniform for coefficients, log-uniform for moduli and scales,
// kept 1 % of the box inside its faces.
std::vector<std::vector<double>> sobol_design(const FitConfig& config, std::size_t count) {
  const std::size_t n = config.parameters.size();
  boost::random::sobol engine(n);
  std::vector<std::vector<double>> points;
  const double scale =
      1.0 / (static_cast<double>(engine.max()) - static_cast<double>(engine.min()) + 1.0);
  for (std::size_t i = 0; i < count; ++i) {
    std::vector<double> v(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double s = 0.01 + 0.98 * (static_cast<double>(engine() - engine.min()) * scale);
      const FitParameter& p = config.parameters[k];
      v[k] = p.transform == Transform::kLog ? p.lower * std::pow(p.upper / p.lower, s)
                                            : p.lower + s * (p.upper - p.lower);
    }
    points.push_back(std::move(v));
  }
  return points;
}

// The share of the explored cost's variance that a quadratic in each parameter alone explains.
std::vector<double> sensitivity(const FitConfig& config,
                                const std::vector<ExploredPoint>& explored) {
  std::vector<const ExploredPoint*> finite;
  for (const auto& e : explored) {
    if (std::isfinite(e.cost)) finite.push_back(&e);
  }
  const std::size_t n = config.parameters.size();
  std::vector<double> out(n, std::numeric_limits<double>::quiet_NaN());
  if (finite.size() < 4) return out;
  Eigen::VectorXd y(static_cast<Eigen::Index>(finite.size()));
  for (std::size_t i = 0; i < finite.size(); ++i)
    y(static_cast<Eigen::Index>(i)) = std::log1p(finite[i]->cost);
  const double total = (y.array() - y.mean()).square().sum();
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::MatrixXd a(y.size(), 3);
    for (std::size_t i = 0; i < finite.size(); ++i) {
      const double x = to_unbounded(config.parameters[k], finite[i]->parameters[k]);
      a.row(static_cast<Eigen::Index>(i)) << 1.0, x, x * x;
    }
    const Eigen::VectorXd c = a.colPivHouseholderQr().solve(y);
    const double left = (y - a * c).squaredNorm();
    out[k] = total > 0.0 ? std::clamp(1.0 - left / total, 0.0, 1.0) : 0.0;
  }
  return out;
}

void require_all(const std::vector<std::string>& errors,
                 const FitConfig& config,
                 const std::vector<std::vector<double>>& points,
                 const std::string& where) {
  for (std::size_t p = 0; p < errors.size(); ++p) {
    if (!errors[p].empty()) {
      throw Error(message(config.source.string(),
                          ": ",
                          where,
                          ": the DEM run at ",
                          describe(config, points[p]),
                          " failed (",
                          errors[p],
                          ")"));
    }
  }
}

}  // namespace

rig::SystemPoint system_at(const rig::SystemCharacterization& s,
                           double omega,
                           const std::string& where) {
  const auto& p = s.points;
  if (p.empty()) throw Error(message(where, ": the system file has no points"));
  if (p.size() == 1) {
    if (std::abs(p.front().rotation_speed_rev_s - omega) > 0.02 * std::max(1.0, omega)) {
      throw Error(message(where,
                          ": the system file has only the speed ",
                          p.front().rotation_speed_rev_s,
                          " rev/s, not ",
                          omega));
    }
    return p.front();
  }
  const double span = p.back().rotation_speed_rev_s - p.front().rotation_speed_rev_s;
  if (omega < p.front().rotation_speed_rev_s - 0.02 * span ||
      omega > p.back().rotation_speed_rev_s + 0.02 * span) {
    throw Error(message(where,
                        ": rotation speed ",
                        omega,
                        " rev/s lies outside the system file's ",
                        p.front().rotation_speed_rev_s,
                        " to ",
                        p.back().rotation_speed_rev_s,
                        " rev/s"));
  }
  std::size_t k = 1;
  while (k + 1 < p.size() && p[k].rotation_speed_rev_s < omega) ++k;
  const auto& a = p[k - 1];
  const auto& b = p[k];
  const double w = std::clamp(
      (omega - a.rotation_speed_rev_s) / (b.rotation_speed_rev_s - a.rotation_speed_rev_s),
      0.0,
      1.0);
  rig::SystemPoint out = a;
  out.rotation_speed_rev_s = omega;
  out.natural_frequency_hz =
      a.natural_frequency_hz + w * (b.natural_frequency_hz - a.natural_frequency_hz);
  out.damping_ratio = a.damping_ratio + w * (b.damping_ratio - a.damping_ratio);
  out.equivalent_mass_kg = a.equivalent_mass_kg + w * (b.equivalent_mass_kg - a.equivalent_mass_kg);
  return out;
}

void apply_system_beam(dem::DemCase& c,
                       const rig::SystemCharacterization& system,
                       const std::string& where) {
  const rig::SystemPoint s = system_at(system, c.rotation_speed_rev_s, where);
  c.beam_table.clear();
  c.equivalent_mass_kg = s.equivalent_mass_kg;
  c.natural_frequency_hz = s.natural_frequency_hz;
  c.damping_ratio = s.damping_ratio;
}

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
    s.steps = run.steps;
    dem_recording::RunProvenance provenance;
    provenance.tool = "damprig dem fit";
    provenance.version = damprig::version();
    provenance.commit = damprig::git_commit();
    provenance.case_sha256 = t.case_sha256;
    const rig::Recording recording = dem_recording::run_recording(c, run, provenance);
    const rig::RecordingReduction reduced =
        rig::reduce_recording(recording, settings_, t.target.configuration);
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
    } else {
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
    }
  } catch (const std::exception& e) {
    s.ok = false;
    s.error = e.what();
  }
  s.wall_time_s = std::chrono::duration<double>(Clock::now() - started).count();
  return s;
}

rig::ReductionSettings reduction_settings(const FitConfig& config) {
  return settings_from(rig::read_results(config.results));
}

std::vector<PreparedTarget> prepare_targets(const FitConfig& config) {
  const std::string file = config.source.string();
  const rig::ResultsFile results = rig::read_results(config.results);
  std::optional<rig::SystemCharacterization> system;
  if (!config.system.empty()) system = rig::read_system(config.system);
  std::vector<PreparedTarget> out;
  for (const FitTarget& target : config.targets) {
    const std::string where = message(file, ":", target.line, ": target '", target.name, "'");
    PreparedTarget p;
    p.target = target;
    std::vector<const rig::DecayResult*> decays;
    for (const auto& d : results.decays) {
      if (!d.accepted) continue;
      const bool match = target.rotation_speed_rev_s >= 0.0
                             ? d.configuration == target.configuration &&
                                   std::abs(d.rotation_speed_rev_s - target.rotation_speed_rev_s) <=
                                       0.02 * std::max(target.rotation_speed_rev_s, 0.05)
                             : d.recording == target.recording && d.index == target.decay;
      if (match) decays.push_back(&d);
    }
    if (decays.empty()) {
      throw Error(message(
          where,
          ": ",
          config.results.string(),
          " holds no accepted decay ",
          target.rotation_speed_rev_s >= 0.0
              ? message("of ", target.configuration, " at ", target.rotation_speed_rev_s, " rev/s")
              : message(target.recording, " #", target.decay)));
    }
    double speed = 0.0;
    for (const auto* d : decays) {
      speed += d->rotation_speed_rev_s;
      p.measured_points.insert(p.measured_points.end(), d->curve.begin(), d->curve.end());
    }
    p.measured_decays = decays.size();
    p.rotation_speed_rev_s = speed / static_cast<double>(decays.size());
    if (p.target.configuration.empty()) p.target.configuration = decays.front()->configuration;

    dem::DemCase c = dem::read_dem_case(target.case_file);
    c.rotation_speed_rev_s = p.rotation_speed_rev_s;
    c.threads = 1;
    if (system) {
      apply_system_beam(c, *system, where);
    } else {
      c = dem::beam_at_speed(c);
    }
    dem::validate_dem_case(c);
    p.base = c;
    p.case_sha256 = damprig::sha256_file(target.case_file);

    double lo = config.residuals.amplitude_min_m;
    double hi = config.residuals.amplitude_max_m;
    if (hi <= 0.0) {
      lo = kInfinity;
      hi = 0.0;
      for (const auto& q : p.measured_points) {
        if (q.amplitude_m > 0.0 && std::isfinite(q.amplitude_m)) {
          lo = std::min(lo, q.amplitude_m);
          hi = std::max(hi, q.amplitude_m);
        }
      }
      hi *= 1.0001;  // the largest point inside the last bin
    }
    if (!(lo > 0.0 && hi > lo))
      throw Error(message(where, ": the measured decay has no amplitude range to fit"));
    p.measured = bin_measured_curve(p.measured_points,
                                    amplitude_bin_edges(lo, hi, config.residuals.bins),
                                    config.residuals.min_points_per_bin);
    for (std::size_t b = 0; b < p.measured.points.size(); ++b) {
      if (std::isfinite(p.measured.damping_ratio[b])) p.used_bins.push_back(b);
    }
    if (p.used_bins.empty()) {
      throw Error(message(where,
                          ": no amplitude bin holds ",
                          config.residuals.min_points_per_bin,
                          " measured cycles; widen [residuals] or use fewer bins"));
    }
    out.push_back(std::move(p));
  }
  return out;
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

FitResult run_fit(const FitConfig& config, const FitOptions& options) {
  const auto started = Clock::now();
  std::vector<PreparedTarget> targets = prepare_targets(config);
  const TrialSimulator simulator(config, targets, reduction_settings(config));
  Evaluator evaluator(config, targets, options, simulator);
  const std::size_t n = config.parameters.size();
  FitResult result;
  for (const auto& p : config.parameters) {
    result.names.push_back(p.name);
    result.start.push_back(p.start);
  }
  if (evaluator.residual_count() <= n) {
    throw Error(message(config.source.string(),
                        ": ",
                        evaluator.residual_count(),
                        " residuals cannot determine ",
                        n,
                        " parameters; add targets or amplitude bins"));
  }

  // 1. Exploration: a Sobol design over the box, the start point beside it, whitened by the
  // measurement's scatter alone (the DEM's is measured next, where the search starts).
  for (std::size_t t = 0; t < targets.size(); ++t) evaluator.set_noise(t, {});
  std::vector<double> u0(n);
  std::vector<std::vector<double>> starts;  // the best explored points, best first
  {
    std::vector<std::vector<double>> points{result.start};
    const std::size_t count =
        static_cast<std::size_t>(config.solver.explore_points_per_parameter) * n;
    for (auto& p : sobol_design(config, count)) points.push_back(std::move(p));
    evaluator.set_phase("explore", 0, 0.0, result.start);
    std::vector<std::vector<double>> r;
    std::vector<std::string> errors;
    evaluator.residuals(points, config.seed, r, errors);
    if (!errors[0].empty()) require_all({errors[0]}, config, {points[0]}, "the start point");
    std::vector<std::pair<double, std::size_t>> ranked;
    for (std::size_t p = 0; p < points.size(); ++p) {
      const double cost = errors[p].empty() ? half_sum_of_squares(r[p]) : kInfinity;
      if (p > 0) result.explored.push_back({points[p], cost});
      if (std::isfinite(cost)) ranked.emplace_back(cost, p);
    }
    std::stable_sort(ranked.begin(), ranked.end());
    for (std::size_t i = 0; i < ranked.size() && static_cast<int>(i) < config.solver.starts; ++i) {
      std::vector<double> u(n);
      for (std::size_t k = 0; k < n; ++k)
        u[k] = to_unbounded(config.parameters[k], points[ranked[i].second][k]);
      starts.push_back(std::move(u));
    }
    u0 = starts.front();
    if (!result.explored.empty()) result.sensitivity = sensitivity(config, result.explored);
  }

  // 2. The DEM's own scatter: noise_repeats insertion seeds at the point the search starts from.
  const std::vector<double> origin = to_values(config, u0.data());
  evaluator.set_phase("noise", 0, 0.0, origin);
  {
    std::vector<Request> requests;
    for (int k = 0; k < config.solver.noise_repeats; ++k) {
      for (std::size_t t = 0; t < targets.size(); ++t) {
        requests.push_back({t, origin, config.seed + static_cast<std::uint64_t>(k)});
      }
    }
    const auto runs = evaluator.run(requests);
    for (std::size_t t = 0; t < targets.size(); ++t) {
      std::vector<std::vector<double>> repeats;
      for (int k = 0; k < config.solver.noise_repeats; ++k) {
        const SimulatedDecay& s = runs[static_cast<std::size_t>(k) * targets.size() + t];
        if (!s.ok) {
          throw Error(message(config.source.string(),
                              ": target '",
                              targets[t].target.name,
                              "': the DEM run at the search's start (",
                              describe(config, origin),
                              ", seed ",
                              s.seed,
                              ") failed: ",
                              s.error));
        }
        repeats.push_back(evaluator.simulated_vector(t, {&s}));
      }
      evaluator.set_noise(t, repeats);
    }
  }

  // 3. Levenberg-Marquardt from the best `starts` points (a chaotic objective has local minima of
  // its own), the lowest final cost kept, with the covariance at its solution.
  Solve fit;
  fit.cost = kInfinity;
  for (const auto& u : starts) {
    Solve candidate = solve(config, evaluator, u, config.seed, true);
    if (candidate.cost < fit.cost) fit = std::move(candidate);
  }
  result.values = to_values(config, fit.u.data());
  result.cost = fit.cost;
  result.iterations = fit.iterations;
  result.status = fit.status;
  result.solver_report = fit.report;
  result.iteration_cost = fit.iteration_cost;
  const std::size_t m = evaluator.residual_count();
  result.reduced_chi_square = 2.0 * fit.cost / static_cast<double>(m - n);
  result.consistent_with_noise =
      result.reduced_chi_square <= 1.0 + 3.0 * std::sqrt(2.0 / static_cast<double>(m - n));

  // The whitened Jacobian at the solution (its runs are known by now) and its singular values.
  evaluator.set_phase("uncertainty", result.iterations, fit.cost, result.values);
  {
    const UnboundedBox box = unbounded_box(config);
    DemCost cost(config, evaluator, config.seed, box.lower, box.upper);
    std::vector<double> r(m);
    std::vector<double> jac(m * n);
    const double* blocks[] = {fit.u.data()};
    double* jacobians[] = {jac.data()};
    if (!cost.Evaluate(blocks, r.data(), jacobians)) {
      throw Error(message(config.source.string(),
                          ": the DEM runs at the solution (",
                          describe(config, result.values),
                          ") failed"));
    }
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
        j(jac.data(), static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(n));
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeThinV);
    for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k)
      result.singular_values.push_back(svd.singularValues()(k));
    for (Eigen::Index row = 0; row < static_cast<Eigen::Index>(n); ++row) {
      for (Eigen::Index col = 0; col < static_cast<Eigen::Index>(n); ++col)
        result.right_singular_vectors.push_back(svd.matrixV()(row, col));
    }
  }
  // Standard errors: the covariance of u (whitened residuals: (J^T J)^-1), scaled by the reduced
  // chi-square when the fit is worse than the noise says, carried to p by dp/du.
  const double scale = std::max(1.0, result.reduced_chi_square);
  result.std_errors.assign(n, std::numeric_limits<double>::quiet_NaN());
  result.correlation.assign(n * n, std::numeric_limits<double>::quiet_NaN());
  if (fit.covariance_ok) {
    for (std::size_t a = 0; a < n; ++a) {
      const double var = fit.covariance[a * n + a] * scale;
      result.std_errors[a] =
          std::sqrt(std::max(0.0, var)) * derivative_from_unbounded(config.parameters[a], fit.u[a]);
      for (std::size_t b = 0; b < n; ++b) {
        const double d = std::sqrt(fit.covariance[a * n + a] * fit.covariance[b * n + b]);
        result.correlation[a * n + b] =
            d > 0.0 ? fit.covariance[a * n + b] / d : std::numeric_limits<double>::quiet_NaN();
      }
    }
  }

  // 4. Refits with other seeds: the fitted parameters' own scatter.
  if (config.solver.seed_refits > 0) {
    std::vector<std::vector<double>> fits{result.values};
    for (int k = 1; k <= config.solver.seed_refits; ++k) {
      const Solve refit = solve(config,
                                evaluator,
                                starts.front(),
                                config.seed + 1000u * static_cast<std::uint64_t>(k),
                                false);
      fits.push_back(to_values(config, refit.u.data()));
    }
    for (std::size_t a = 0; a < n; ++a) {
      std::vector<double> column;
      for (const auto& v : fits) column.push_back(v[a]);
      result.seed_scatter.push_back(standard_deviation(column));
    }
  }

  // Per-target residuals at the solution and the calibrated cases.
  {
    const std::size_t seeds = static_cast<std::size_t>(config.solver.seeds_per_point);
    std::vector<Request> requests;
    for (std::size_t t = 0; t < targets.size(); ++t) {
      for (std::size_t k = 0; k < seeds; ++k)
        requests.push_back({t, result.values, config.seed + k});
    }
    const auto runs = evaluator.run(requests);
    const bool damping = config.residuals.damping_weight > 0.0;
    const bool frequency = config.residuals.frequency_weight > 0.0;
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t t = 0; t < targets.size(); ++t) {
      const PreparedTarget& target = targets[t];
      TargetResiduals tr;
      tr.name = target.target.name;
      std::vector<const SimulatedDecay*> group;
      std::vector<double> zeta(target.measured.amplitude_m.size(), 0.0);
      std::vector<double> f(target.measured.amplitude_m.size(), 0.0);
      for (std::size_t k = 0; k < seeds; ++k) {
        const SimulatedDecay& s = runs[t * seeds + k];
        if (!s.ok) {
          throw Error(message(config.source.string(),
                              ": target '",
                              target.target.name,
                              "': the DEM run at the solution (",
                              describe(config, result.values),
                              ", seed ",
                              s.seed,
                              ") failed: ",
                              s.error));
        }
        group.push_back(&s);
        const auto on = simulated_on_bins(
            s.amplitude_m, s.frequency_hz, s.damping_ratio, target.measured.edges_m);
        for (std::size_t b = 0; b < zeta.size(); ++b) {
          zeta[b] += on.damping_ratio[b] / static_cast<double>(seeds);
          f[b] += on.frequency_hz[b] / static_cast<double>(seeds);
        }
      }
      std::size_t i = 0;
      for (std::size_t b : target.used_bins) {
        tr.amplitude_m.push_back(target.measured.amplitude_m[b]);
        tr.measured_damping_ratio.push_back(target.measured.damping_ratio[b]);
        tr.simulated_damping_ratio.push_back(zeta[b]);
        tr.measured_frequency_hz.push_back(target.measured.frequency_hz[b]);
        tr.simulated_frequency_hz.push_back(f[b]);
        tr.damping_sigma.push_back(damping ? target.noise_sigma[i] : kNaN);
        tr.dem_damping_sigma.push_back(damping ? target.dem_sigma[i] : kNaN);
        if (damping) ++i;
        tr.frequency_sigma.push_back(frequency ? target.noise_sigma[i] : kNaN);
        tr.dem_frequency_sigma.push_back(frequency ? target.dem_sigma[i] : kNaN);
        if (frequency) ++i;
      }
      tr.residuals = evaluator.whiten(t, evaluator.simulated_vector(t, group));
      result.targets.push_back(std::move(tr));
      result.calibrated_cases.push_back(calibrated_case_text(config, target, result.values));
    }
  }
  result.simulations = evaluator.log();
  for (auto& s : result.simulations) {
    s.cost = s.ok ? half_sum_of_squares(
                        evaluator.whiten(s.target, evaluator.simulated_vector(s.target, {&s})))
                  : kInfinity;
  }
  result.wall_time_s = std::chrono::duration<double>(Clock::now() - started).count();
  return result;
}

}  // namespace damprig::dem_fit

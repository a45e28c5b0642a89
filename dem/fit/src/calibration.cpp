// run_fit: the calibration as its phases (docs/dem-fit.md, "The solver"). The parts live beside it:
// targets.cpp (the measured decays and the cases), trial_runs.cpp (the DEM runs, their cache and
// retries), noise_model.cpp (the outputs and their noise), exploration.cpp (the Sobol design),
// search.cpp (the emulator, the posterior and the rounds), and below the summary of the posterior.
#include "damprig/dem_fit/calibration.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>

#include "damprig/core/error.hpp"
#include "exploration.hpp"
#include "noise_model.hpp"
#include "search.hpp"
#include "trial_runs.hpp"

namespace damprig::dem_fit {
namespace {

using damprig::detail::message;
using detail::EmulatedLikelihood;
using detail::EvaluatedPoint;
using detail::NoiseModel;
using detail::TrialRuns;
using Clock = std::chrono::steady_clock;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A box whose slowest corner needs more steps than this many runs at the start is refused.
constexpr double kMaxCornerFactor = 100.0;
// The temperature of the posterior that places a round's points.
constexpr double kAcquisitionTemperature = 4.0;
// Checks of the best point at most, and the seed step between them.
constexpr int kMaxChecks = 3;
constexpr std::uint64_t kCheckSeedStep = 100;

// 0.5 (mean - y)^T C^-1 (mean - y).
double half_chi_square(const Eigen::VectorXd& mean,
                       const Eigen::VectorXd& measured,
                       const Eigen::MatrixXd& covariance) {
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  if (llt.info() != Eigen::Success) return kNaN;
  return 0.5 * llt.matrixL().solve(mean - measured).squaredNorm();
}

// Ceres logs through glog, which before its initialisation prints a warning of its own and after
// it writes log files; a fit reports what matters itself, so glog is initialised once with only
// fatal messages let through.
void quiet_solver_logging() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (!google::IsGoogleLoggingInitialized()) google::InitGoogleLogging("damprig");
    FLAGS_minloglevel = google::GLOG_FATAL;
    FLAGS_logtostderr = false;
    FLAGS_alsologtostderr = false;
  });
}

// Before any run: the box's slowest corner against the start point, in time steps per run. A
// corner beyond kMaxCornerFactor is refused, naming the parameters at it.
double slowest_corner(const FitConfig& config, const std::vector<PreparedTarget>& targets) {
  const std::size_t n = config.parameters.size();
  std::vector<double> start;
  for (const auto& p : config.parameters) start.push_back(p.start);
  double worst = 1.0;
  for (std::size_t t = 0; t < targets.size(); ++t) {
    const double at_start = trial_steps(config, targets[t], start);
    for (std::size_t corner = 0; corner < (std::size_t{1} << std::min<std::size_t>(n, 16));
         ++corner) {
      std::vector<double> v(n);
      for (std::size_t k = 0; k < n; ++k)
        v[k] = (corner >> k) & 1 ? config.parameters[k].upper : config.parameters[k].lower;
      const double factor = trial_steps(config, targets[t], v) / at_start;
      if (factor > kMaxCornerFactor) {
        throw Error(message(config.source.string(),
                            ": a DEM run at the box's corner (",
                            detail::describe(config, v),
                            ") takes about ",
                            std::round(factor),
                            " times the time steps of one at the start (target '",
                            targets[t].target.name,
                            "'); narrow the bounds so that no corner exceeds ",
                            kMaxCornerFactor,
                            " times"));
      }
      worst = std::max(worst, factor);
    }
  }
  return worst;
}

// The posterior's summary in physical values: marginal intervals, mean, standard deviation,
// correlation, and the points themselves for FIT.h5.
void summarise_posterior(const FitConfig& config, const WeightedPoints& p, FitResult& r) {
  const std::size_t n = config.parameters.size();
  const auto points = p.z.rows();
  Eigen::MatrixXd x(points, static_cast<Eigen::Index>(n));
  for (Eigen::Index i = 0; i < points; ++i) {
    for (std::size_t k = 0; k < n; ++k)
      x(i, static_cast<Eigen::Index>(k)) =
          from_unit(config.parameters[k], p.z(i, static_cast<Eigen::Index>(k)));
  }
  const Eigen::VectorXd mean = x.transpose() * p.weight;
  const Eigen::MatrixXd centred = x.rowwise() - mean.transpose();
  const Eigen::MatrixXd cov = centred.transpose() * p.weight.asDiagonal() * centred;
  r.posterior_mean.assign(mean.data(), mean.data() + mean.size());
  r.std_errors.clear();
  r.lower_95.clear();
  r.upper_95.clear();
  r.lower_68.clear();
  r.upper_68.clear();
  r.correlation.assign(n * n, kNaN);
  for (std::size_t k = 0; k < n; ++k) {
    const auto a = static_cast<Eigen::Index>(k);
    // The transform is monotone: the quantiles of z are those of the parameter.
    const MarginalSummary m = marginal(p, k);
    const FitParameter& par = config.parameters[k];
    r.std_errors.push_back(std::sqrt(std::max(0.0, cov(a, a))));
    r.lower_95.push_back(from_unit(par, m.q025));
    r.upper_95.push_back(from_unit(par, m.q975));
    r.lower_68.push_back(from_unit(par, m.q160));
    r.upper_68.push_back(from_unit(par, m.q840));
    for (std::size_t j = 0; j < n; ++j) {
      const auto b = static_cast<Eigen::Index>(j);
      const double d = std::sqrt(cov(a, a) * cov(b, b));
      r.correlation[k * n + j] = d > 0.0 ? cov(a, b) / d : (k == j ? 1.0 : 0.0);
    }
  }
  PosteriorPoints& out = r.posterior;
  out.parameters.assign(x.size(), 0.0);
  for (Eigen::Index i = 0; i < points; ++i) {
    for (std::size_t k = 0; k < n; ++k)
      out.parameters[static_cast<std::size_t>(i) * n + k] = x(i, static_cast<Eigen::Index>(k));
  }
  out.log_density.assign(p.log_density.data(), p.log_density.data() + p.log_density.size());
  out.weight.assign(p.weight.data(), p.weight.data() + p.weight.size());
  out.grid = n <= 2;
  out.grid_size = out.grid ? PosteriorSettings{}.grid_points_per_axis : 0;
  out.level_68 = highest_density_level(p, 0.68);
  out.level_95 = highest_density_level(p, 0.95);
}

// The singular values and right singular vectors of the emulator's whitened Jacobian in z at the
// best point (central differences on the emulator's mean): a small one names a combination of
// parameters the data cannot tell apart.
void jacobian_singular_values(const EmulatedLikelihood& likelihood,
                              const Eigen::VectorXd& z,
                              FitResult& r) {
  const auto n = z.size();
  const Eigen::VectorXd r0 = likelihood.whitened_mean_residual(z);
  Eigen::MatrixXd j(r0.size(), n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double h = 1e-4;
    Eigen::VectorXd a = z;
    Eigen::VectorXd b = z;
    a(k) = std::min(1.0, z(k) + h);
    b(k) = std::max(0.0, z(k) - h);
    j.col(k) = (likelihood.whitened_mean_residual(a) - likelihood.whitened_mean_residual(b)) /
               (a(k) - b(k));
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeThinV);
  r.singular_values.assign(svd.singularValues().data(),
                           svd.singularValues().data() + svd.singularValues().size());
  r.right_singular_vectors.clear();
  for (Eigen::Index row = 0; row < n; ++row) {
    for (Eigen::Index col = 0; col < n; ++col)
      r.right_singular_vectors.push_back(svd.matrixV()(row, col));
  }
}

// The per-target report at the best point: measured and simulated curves on the used bins, the
// likelihood's sigmas and the whitened residuals of the check's seed mean.
std::vector<TargetResiduals> target_report(const std::vector<PreparedTarget>& targets,
                                           const NoiseModel& noise,
                                           const EvaluatedPoint& check,
                                           int seeds) {
  const Eigen::MatrixXd data = noise.data_covariance(check.z);
  const Eigen::MatrixXd cov = noise.check_covariance(check.z, seeds);
  const Eigen::MatrixXd dem_cov = noise.dem_covariance(check.z);
  const Eigen::LLT<Eigen::MatrixXd> llt(cov);
  Eigen::VectorXd whitened =
      Eigen::VectorXd::Constant(static_cast<Eigen::Index>(noise.size()), kNaN);
  if (check.ok && llt.info() == Eigen::Success)
    whitened = llt.matrixL().solve(check.mean - noise.measured());
  const Eigen::VectorXd& w = noise.weights();
  std::vector<TargetResiduals> out;
  for (std::size_t t = 0; t < targets.size(); ++t) {
    const PreparedTarget& target = targets[t];
    TargetResiduals tr;
    tr.name = target.target.name;
    tr.bins = target.bins;
    auto i = static_cast<Eigen::Index>(noise.offset(t));
    for (std::size_t b : target.used_bins) {
      tr.amplitude_m.push_back(target.measured.amplitude_m[b]);
      tr.measured_damping_ratio.push_back(target.measured.damping_ratio[b]);
      tr.measured_frequency_hz.push_back(target.measured.frequency_hz[b]);
      const auto sigma = [&](Eigen::Index e) { return std::sqrt(data(e, e)) * w(e); };
      const auto dem = [&](Eigen::Index e) { return std::sqrt(dem_cov(e, e)); };
      if (noise.damping_used()) {
        tr.simulated_damping_ratio.push_back(check.ok ? check.mean(i) : kNaN);
        tr.damping_sigma.push_back(sigma(i));
        tr.dem_damping_sigma.push_back(dem(i));
        tr.residuals.push_back(whitened(i));
        ++i;
      } else {
        tr.simulated_damping_ratio.push_back(kNaN);
        tr.damping_sigma.push_back(kNaN);
        tr.dem_damping_sigma.push_back(kNaN);
      }
      if (noise.frequency_used()) {
        tr.simulated_frequency_hz.push_back(
            check.ok ? (check.mean(i) + 1.0) * target.measured.frequency_hz[b] : kNaN);
        tr.frequency_sigma.push_back(sigma(i));
        tr.dem_frequency_sigma.push_back(dem(i));
        tr.residuals.push_back(whitened(i));
        ++i;
      } else {
        tr.simulated_frequency_hz.push_back(kNaN);
        tr.frequency_sigma.push_back(kNaN);
        tr.dem_frequency_sigma.push_back(kNaN);
      }
    }
    out.push_back(std::move(tr));
  }
  return out;
}

}  // namespace

FitResult run_fit(const FitConfig& config, const FitOptions& options) {
  const auto started = Clock::now();
  quiet_solver_logging();
  const std::size_t n = config.parameters.size();
  const int seeds = config.solver.seeds_per_point;
  const std::size_t batch = config.solver.batch_points > 0
                                ? static_cast<std::size_t>(config.solver.batch_points)
                                : std::max<std::size_t>(4, 2 * n);
  // The targets, the noise model's layout and the box's cost, all before any run.
  const std::vector<PreparedTarget> targets = prepare_targets(config);
  const NoiseModel layout_check(config, targets);
  if (layout_check.size() <= n) {
    throw Error(message(config.source.string(),
                        ": ",
                        layout_check.size(),
                        " residuals cannot determine ",
                        n,
                        " parameters; add targets or amplitude bins"));
  }
  const double corner_factor = slowest_corner(config, targets);
  const TrialSimulator simulator(config, targets, reduction_settings(config));
  TrialRuns runs(config, targets, options, simulator);
  NoiseModel noise(config, targets);
  FitResult result;
  result.residual_count = noise.size();
  std::vector<double> start;
  for (const auto& p : config.parameters) {
    result.names.push_back(p.name);
    start.push_back(p.start);
  }
  result.start = start;
  std::vector<EvaluatedPoint> points;
  const auto log_points =
      [&](const std::vector<EvaluatedPoint>& added, const std::string& phase, int round) {
        for (const auto& e : added) {
          points.push_back(e);
          result.design.push_back({e.values, phase, round, e.ok, e.error, kInfinity});
        }
      };
  const auto finish = [&](const std::string& status, const std::string& why) {
    result.status = status;
    result.message = why;
    // Each point's cost under the final noise, its DEM part over the point's seeds.
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!points[i].ok) continue;
      result.design[i].cost = half_chi_square(
          points[i].mean,
          noise.measured(),
          noise.check_covariance(points[i].z, static_cast<int>(points[i].per_seed.size())));
    }
    std::vector<Eigen::VectorXd> explored_z;
    std::vector<double> explored_cost;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (result.design[i].phase != "explore") continue;
      explored_z.push_back(points[i].z);
      explored_cost.push_back(result.design[i].cost);
    }
    result.sensitivity = detail::sensitivity(explored_z, explored_cost);
    result.simulations = runs.log();
    for (auto& s : result.simulations) {
      if (!s.ok) {
        s.cost = kInfinity;
        continue;
      }
      const Eigen::VectorXd o = noise.outputs(s.target, s);
      const Eigen::VectorXd z = detail::to_unit_cube(config, s.parameters);
      const auto off = static_cast<Eigen::Index>(noise.offset(s.target));
      const auto k = static_cast<Eigen::Index>(noise.target_size(s.target));
      s.cost = half_chi_square(
          o, noise.measured().segment(off, k), noise.check_covariance(z, 1).block(off, off, k, k));
    }
    result.wall_time_s = std::chrono::duration<double>(Clock::now() - started).count();
    return result;
  };

  // 1. The start point: its runs time the fit, which says what it will cost before it goes on.
  const std::size_t per_point = targets.size() * static_cast<std::size_t>(seeds);
  const std::size_t explore =
      static_cast<std::size_t>(config.solver.explore_points_per_parameter) * n;
  const std::size_t check_seeds = static_cast<std::size_t>(std::max(2, seeds));
  const std::size_t planned = std::min<std::size_t>(
      static_cast<std::size_t>(config.solver.max_runs),
      (1 + explore + static_cast<std::size_t>(config.solver.max_rounds) * batch) * per_point +
          static_cast<std::size_t>(std::max(0, config.solver.noise_repeats - seeds)) *
              targets.size() +
          check_seeds * targets.size());
  runs.set_planned(planned);
  runs.set_phase("start", 0, start);
  log_points(detail::evaluate_points(runs, noise, config, {start}, config.seed, seeds, "explore"),
             "explore",
             0);
  if (options.estimate) {
    FitEstimate e;
    e.runs_planned = planned;
    e.seconds_per_run = runs.mean_run_time_s();
    e.estimated_wall_s =
        static_cast<double>(planned) * e.seconds_per_run / std::max(1, options.threads);
    e.slowest_corner_factor = corner_factor;
    options.estimate(e);
  }

  // 2. Exploration: a Sobol design over the box.
  runs.set_phase("explore", 0, start);
  {
    std::vector<std::vector<double>> design;
    for (const Eigen::VectorXd& z : detail::sobol_design(n, explore))
      design.push_back(detail::from_unit_cube(config, z));
    log_points(detail::evaluate_points(runs, noise, config, design, config.seed, seeds, "explore"),
               "explore",
               0);
  }

  // 3. The DEM's own scatter: the noise repeats at the best explored point (by the measurement's
  // scatter alone), pooled with every point's own seeds.
  const auto pool_noise = [&] {
    std::vector<Eigen::VectorXd> z;
    std::vector<std::vector<Eigen::VectorXd>> groups;
    for (const auto& p : detail::distinct_points(points)) {
      if (!p.ok) continue;
      z.push_back(p.z);
      groups.push_back(p.per_seed);
    }
    return noise.set_dem_scatter(z, groups, options.threads);
  };
  {
    const Eigen::MatrixXd measured_only = noise.measurement_covariance();
    const EvaluatedPoint* best = nullptr;
    double best_cost = kInfinity;
    for (const auto& p : points) {
      if (!p.ok) continue;
      const double c = half_chi_square(p.mean, noise.measured(), measured_only);
      if (c < best_cost) {
        best_cost = c;
        best = &p;
      }
    }
    std::size_t ok = 0;
    for (const auto& p : points) ok += p.ok ? 1 : 0;
    if (best == nullptr || ok < n + 2) {
      std::string why = "no explored point ran";
      for (const auto& p : points) {
        if (!p.ok) why = message("at ", detail::describe(config, p.values), ", ", p.error);
      }
      return finish("failed",
                    message(config.source.string(),
                            ": only ",
                            ok,
                            " of ",
                            points.size(),
                            " explored points ran, fewer than the ",
                            n + 2,
                            " the emulator needs; the last failure: ",
                            why));
    }
    runs.set_phase("noise", 0, best->values);
    const std::vector<double> origin = best->values;
    log_points(
        detail::evaluate_points(
            runs, noise, config, {origin}, config.seed, config.solver.noise_repeats, "noise"),
        "noise",
        0);
    pool_noise();
  }

  // 4. Rounds: the emulator, its posterior, and new points where the posterior needs them; then
  // 5. the best point, the emulator's least-squares fit from the posterior's mode, run again at
  // fresh seeds. A check whose misfit the noise does not explain says the emulator is wrong where
  // it put the best point: its runs join the design and the rounds go on (at most kMaxChecks
  // checks, within the budget).
  std::string status = "budget";
  Emulator emulator;
  std::unique_ptr<EmulatedLikelihood> likelihood;
  WeightedPoints posterior;
  EvaluatedPoint check;
  Eigen::VectorXd best_z;
  const double dof = static_cast<double>(noise.size() - n);
  const auto runs_left = [&] {
    const std::size_t used = runs.log().size() + check_seeds * targets.size();
    const auto budget = static_cast<std::size_t>(config.solver.max_runs);
    return used <= budget ? budget - used : std::size_t{0};
  };
  int round = 1;
  for (int attempt = 0;; ++attempt) {
    for (bool refine_once = attempt > 0;; ++round) {
      emulator = detail::fit_emulator(detail::distinct_points(points), noise, options.threads);
      likelihood = std::make_unique<EmulatedLikelihood>(emulator, noise, 1.0);
      posterior = detail::emulated_posterior(*likelihood, n, options.threads);
      result.emulator_share = detail::posterior_emulator_share(*likelihood, posterior);
      result.rounds = round - 1;
      const std::vector<double> mode = detail::from_unit_cube(config, posterior_mode(posterior));
      if (!refine_once && round - 1 >= config.solver.min_rounds &&
          result.emulator_share < config.solver.emulator_tolerance) {
        status = "converged";
        break;
      }
      const std::size_t affordable = std::min(batch, runs_left() / per_point);
      if (round > config.solver.max_rounds || affordable == 0) {
        status = "budget";
        break;
      }
      refine_once = false;
      runs.set_phase("refine", round, mode);
      // New points where a tempered posterior lies: along the whole of a valley the data allow, so
      // that an emulator wrong outside the posterior's core is found out there.
      const WeightedPoints wide =
          detail::emulated_posterior(*likelihood, n, options.threads, kAcquisitionTemperature);
      std::vector<Eigen::VectorXd> design;
      for (const auto& p : points) design.push_back(p.z);
      std::vector<std::vector<double>> next;
      for (const Eigen::VectorXd& z :
           detail::next_points(wide, *likelihood, emulator, design, affordable))
        next.push_back(detail::from_unit_cube(config, z));
      log_points(detail::evaluate_points(runs, noise, config, next, config.seed, seeds, "refine"),
                 "refine",
                 round);
      pool_noise();
    }
    best_z = detail::best_fit_point(*likelihood, posterior_mode(posterior));
    result.values = detail::from_unit_cube(config, best_z);
    runs.set_phase("check", result.rounds, result.values);
    check = detail::evaluate_points(runs,
                                    noise,
                                    config,
                                    {result.values},
                                    config.seed + kCheckSeedOffset +
                                        kCheckSeedStep * static_cast<std::uint64_t>(attempt),
                                    static_cast<int>(check_seeds),
                                    "check")
                .front();
    log_points({check}, "check", result.rounds);
    const bool explained =
        check.ok &&
        2.0 *
                half_chi_square(check.mean,
                                noise.measured(),
                                noise.check_covariance(check.z, static_cast<int>(check_seeds))) /
                dof <=
            1.0 + 3.0 * std::sqrt(2.0 / dof);
    if (explained || attempt + 1 >= kMaxChecks || status == "budget" ||
        runs_left() < per_point * batch + check_seeds * targets.size())
      break;
    pool_noise();
  }

  if (check.ok) {
    result.cost = half_chi_square(check.mean,
                                  noise.measured(),
                                  noise.check_covariance(check.z, static_cast<int>(check_seeds)));
    result.reduced_chi_square = 2.0 * result.cost / dof;
    result.consistent_with_noise = result.reduced_chi_square <= 1.0 + 3.0 * std::sqrt(2.0 / dof);
    result.discrepancy_scale = std::max(1.0, result.reduced_chi_square);
  } else {
    // A best point whose check does not run is no point to vouch for: its intervals stand, the
    // misfit is unknown.
    result.cost = kNaN;
    result.reduced_chi_square = kNaN;
    result.consistent_with_noise = false;
    result.message = message("the check at the best point failed: ", check.error);
  }
  if (result.discrepancy_scale > 1.0) {
    likelihood = std::make_unique<EmulatedLikelihood>(emulator, noise, result.discrepancy_scale);
    posterior = detail::emulated_posterior(*likelihood, n, options.threads);
  }
  summarise_posterior(config, posterior, result);
  jacobian_singular_values(*likelihood, best_z, result);
  result.targets = target_report(targets, noise, check, static_cast<int>(check_seeds));
  for (const auto& t : targets)
    result.calibrated_cases.push_back(calibrated_case_text(config, t, result.values));
  const std::string why = result.message;
  return finish(status, why);
}

}  // namespace damprig::dem_fit

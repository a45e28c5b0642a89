#include "damprig/reduce/viscous_decay_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include "damprig/core/error.hpp"
#include "viscous_decay_cost.hpp"

namespace damprig::reduce {
namespace detail {

ViscousDecayCost::ViscousDecayCost(std::span<const double> y,
                                   std::size_t first,
                                   std::size_t count,
                                   double dt,
                                   std::vector<double> line_basis,
                                   int lines)
    : y_(y),
      first_(first),
      count_(count),
      dt_(dt),
      line_basis_(std::move(line_basis)),
      lines_(lines) {
  set_num_residuals(static_cast<int>(count));
  mutable_parameter_block_sizes()->push_back(5 + 2 * lines);
}

bool ViscousDecayCost::Evaluate(double const* const* parameters,
                                double* residuals,
                                double** jacobians) const {
  const double* p = parameters[0];
  const double sigma = p[0], omega = p[1], a = p[2], b = p[3], c = p[4];
  const std::size_t width = static_cast<std::size_t>(5 + 2 * lines_);
  double* jac = (jacobians != nullptr) ? jacobians[0] : nullptr;

  // e^{(-sigma + i omega) t} by recurrence from the exact value at the block's first sample.
  const double t0 = static_cast<double>(first_) * dt_;
  // A trial step with a large negative decay rate overflows e^{-sigma t}: report the evaluation as
  // failed, so that Ceres shortens the step (non-finite residuals would make it log a warning).
  const double t_end = t0 + static_cast<double>(count_) * dt_;
  if (!(std::abs(sigma) * t_end < 300.0) || !std::isfinite(omega)) return false;
  std::complex<double> phasor = std::exp(std::complex<double>(-sigma * t0, omega * t0));
  const std::complex<double> step = std::exp(std::complex<double>(-sigma * dt_, omega * dt_));
  for (std::size_t k = 0; k < count_; ++k) {
    const double t = t0 + static_cast<double>(k) * dt_;
    const double ec = phasor.real();  // e^{-sigma t} cos(omega t)
    const double es = phasor.imag();  // e^{-sigma t} sin(omega t)
    const double decay = a * ec + b * es;
    double model = decay + c;
    const double* basis = line_basis_.data() + k * static_cast<std::size_t>(2 * lines_);
    for (int j = 0; j < lines_; ++j)
      model += p[5 + 2 * j] * basis[2 * j] + p[6 + 2 * j] * basis[2 * j + 1];
    residuals[k] = model - y_[first_ + k];
    if (jac != nullptr) {
      double* row = jac + k * width;
      row[0] = -t * decay;
      row[1] = t * (-a * es + b * ec);
      row[2] = ec;
      row[3] = es;
      row[4] = 1.0;
      for (int j = 0; j < 2 * lines_; ++j) row[5 + j] = basis[j];
    }
    phasor *= step;
  }
  return true;
}

}  // namespace detail

namespace {

constexpr std::size_t kBlockSamples = 2048;

// Linear least squares for a, b, c and the lines at fixed sigma and omega: the starting point.
Eigen::VectorXd linear_coefficients(std::span<const double> x,
                                    double dt,
                                    double sigma,
                                    double omega,
                                    std::span<const double> lines_hz) {
  const auto n = static_cast<Eigen::Index>(x.size());
  const auto lines = static_cast<Eigen::Index>(lines_hz.size());
  Eigen::MatrixXd design(n, 3 + 2 * lines);
  // e^{(-sigma + i omega) t} by recurrence, set exactly every 1024 samples.
  const std::complex<double> step = std::exp(std::complex<double>(-sigma * dt, omega * dt));
  std::complex<double> z;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (k % 1024 == 0) {
      const double t = static_cast<double>(k) * dt;
      z = std::exp(std::complex<double>(-sigma * t, omega * t));
    }
    design(k, 0) = z.real();
    design(k, 1) = z.imag();
    design(k, 2) = 1.0;
    z *= step;
  }
  for (Eigen::Index j = 0; j < lines; ++j) {
    const double w = 2.0 * std::numbers::pi * lines_hz[static_cast<std::size_t>(j)] * dt;
    const std::complex<double> rotation{std::cos(w), std::sin(w)};
    std::complex<double> phasor;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (k % 1024 == 0)
        phasor = {std::cos(w * static_cast<double>(k)), std::sin(w * static_cast<double>(k))};
      design(k, 3 + 2 * j) = phasor.real();
      design(k, 4 + 2 * j) = phasor.imag();
      phasor *= rotation;
    }
  }
  const Eigen::Map<const Eigen::VectorXd> y(x.data(), n);
  return design.colPivHouseholderQr().solve(y);
}

}  // namespace

ViscousDecayFit fit_viscous_decay(std::span<const double> x,
                                  double sample_rate_hz,
                                  const ViscousDecayGuess& guess,
                                  std::span<const double> line_frequency_hz) {
  DAMPRIG_CHECK(sample_rate_hz > 0.0, "sample rate ", sample_rate_hz, " Hz must be positive");
  const int lines = static_cast<int>(line_frequency_hz.size());
  DAMPRIG_CHECK(x.size() >= static_cast<std::size_t>(8 + 2 * lines),
                "record of ",
                x.size(),
                " samples too short for the viscous fit");
  const double dt = 1.0 / sample_rate_hz;

  std::vector<double> parameters(static_cast<std::size_t>(5 + 2 * lines));
  parameters[0] = guess.decay_rate_1_s;
  parameters[1] = 2.0 * std::numbers::pi * guess.damped_frequency_hz;
  const Eigen::VectorXd start =
      linear_coefficients(x, dt, parameters[0], parameters[1], line_frequency_hz);
  for (Eigen::Index j = 0; j < start.size(); ++j)
    parameters[static_cast<std::size_t>(2 + j)] = start(j);

  ceres::Problem problem;
  for (std::size_t first = 0; first < x.size(); first += kBlockSamples) {
    const std::size_t count = std::min(kBlockSamples, x.size() - first);
    std::vector<double> basis(count * static_cast<std::size_t>(2 * lines));
    for (int j = 0; j < lines; ++j) {
      const double w = 2.0 * std::numbers::pi * line_frequency_hz[static_cast<std::size_t>(j)] * dt;
      const std::complex<double> rotation{std::cos(w), std::sin(w)};
      std::complex<double> phasor{std::cos(w * static_cast<double>(first)),
                                  std::sin(w * static_cast<double>(first))};
      for (std::size_t k = 0; k < count; ++k) {
        basis[k * static_cast<std::size_t>(2 * lines) + static_cast<std::size_t>(2 * j)] =
            phasor.real();
        basis[k * static_cast<std::size_t>(2 * lines) + static_cast<std::size_t>(2 * j + 1)] =
            phasor.imag();
        phasor *= rotation;
      }
    }
    problem.AddResidualBlock(
        new detail::ViscousDecayCost(x, first, count, dt, std::move(basis), lines),
        nullptr,
        parameters.data());
  }
  ceres::Solver::Options options;
  // J is tall and thin (samples x 5 + 2L): the normal equations are tiny and well conditioned here.
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.gradient_tolerance = 1e-14;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  ViscousDecayFit fit;
  fit.message = summary.BriefReport();
  fit.iterations = static_cast<int>(summary.iterations.size());
  switch (summary.termination_type) {
    case ceres::CONVERGENCE:
      fit.status = FitStatus::kConverged;
      break;
    case ceres::NO_CONVERGENCE:
      fit.status = FitStatus::kNotConverged;
      break;
    default:
      fit.status = FitStatus::kFailed;
      break;
  }
  fit.decay_rate_1_s = parameters[0];
  const double omega_d = std::abs(parameters[1]);
  fit.damped_frequency_hz = omega_d / (2.0 * std::numbers::pi);
  const double omega_n = std::hypot(omega_d, parameters[0]);
  fit.natural_frequency_hz = omega_n / (2.0 * std::numbers::pi);
  fit.damping_ratio = omega_n > 0.0 ? parameters[0] / omega_n : 0.0;
  fit.initial_amplitude = std::hypot(parameters[2], parameters[3]);
  fit.offset = parameters[4];
  fit.line_frequency_hz.assign(line_frequency_hz.begin(), line_frequency_hz.end());
  for (int j = 0; j < lines; ++j) {
    fit.line_cosine.push_back(parameters[static_cast<std::size_t>(5 + 2 * j)]);
    fit.line_sine.push_back(parameters[static_cast<std::size_t>(6 + 2 * j)]);
  }
  fit.rms_residual = std::sqrt(2.0 * summary.final_cost / static_cast<double>(x.size()));
  // a cos(-w t) + b sin(-w t) = a cos(w t) - b sin(w t): report omega_d > 0.
  fit.cosine_amplitude = parameters[2];
  fit.sine_amplitude = parameters[1] < 0.0 ? -parameters[3] : parameters[3];
  return fit;
}

ViscousDecayErrors viscous_decay_std_errors(std::span<const double> x,
                                            double sample_rate_hz,
                                            const ViscousDecayFit& fit,
                                            double noise_std) {
  const std::size_t n = x.size();
  const std::size_t lines = fit.line_frequency_hz.size();
  const auto p = static_cast<Eigen::Index>(5 + 2 * lines);
  if (fit.status == FitStatus::kFailed || n <= static_cast<std::size_t>(p) + 2) return {};
  const double sigma = fit.decay_rate_1_s;
  const double omega = 2.0 * std::numbers::pi * fit.damped_frequency_hz;
  const double a = fit.cosine_amplitude, b = fit.sine_amplitude;
  const double dt = 1.0 / sample_rate_hz;
  // e^{(-sigma + i omega) t} and the lines' phasors by recurrences, restarted from the closed form
  // every kBlockSamples samples (the rounding of a recurrence grows with its length).
  const std::complex<double> step = std::exp(std::complex<double>(-sigma * dt, omega * dt));
  std::vector<std::complex<double>> line_step(lines), line_phasor(lines);
  for (std::size_t j = 0; j < lines; ++j)
    line_step[j] = std::polar(1.0, 2.0 * std::numbers::pi * fit.line_frequency_hz[j] * dt);
  std::complex<double> phasor;
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(p, p);
  // J^T J accumulated a block of rows at a time.
  Eigen::MatrixXd block(static_cast<Eigen::Index>(kBlockSamples), p);
  double sum_r2 = 0.0;
  const bool residuals = !(noise_std > 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (k % kBlockSamples == 0) {
      phasor = std::exp(std::complex<double>(-sigma * t, omega * t));
      for (std::size_t j = 0; j < lines; ++j)
        line_phasor[j] = std::polar(1.0, 2.0 * std::numbers::pi * fit.line_frequency_hz[j] * t);
    }
    const double ec = phasor.real(), es = phasor.imag();  // e^{-sigma t} cos, sin (omega t)
    auto row = block.row(static_cast<Eigen::Index>(k % kBlockSamples));
    row(0) = -t * (a * ec + b * es);
    row(1) = t * (b * ec - a * es);
    row(2) = ec;
    row(3) = es;
    row(4) = 1.0;
    double model = a * ec + b * es + fit.offset;
    for (std::size_t j = 0; j < lines; ++j) {
      row(static_cast<Eigen::Index>(5 + 2 * j)) = line_phasor[j].real();
      row(static_cast<Eigen::Index>(6 + 2 * j)) = line_phasor[j].imag();
      model +=
          fit.line_cosine[j] * line_phasor[j].real() + fit.line_sine[j] * line_phasor[j].imag();
      line_phasor[j] *= line_step[j];
    }
    phasor *= step;
    if (k % kBlockSamples == kBlockSamples - 1 || k + 1 == n) {
      const auto rows = static_cast<Eigen::Index>(k % kBlockSamples + 1);
      normal.selfadjointView<Eigen::Lower>().rankUpdate(block.topRows(rows).transpose());
    }
    if (residuals) sum_r2 += (x[k] - model) * (x[k] - model);
  }
  const double variance = residuals ? sum_r2 / static_cast<double>(n - static_cast<std::size_t>(p))
                                    : noise_std * noise_std;
  if (!(variance > 0.0)) return {};
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(normal.selfadjointView<Eigen::Lower>());
  if (ldlt.info() != Eigen::Success) return {};
  const Eigen::MatrixXd covariance = variance * ldlt.solve(Eigen::MatrixXd::Identity(p, p));
  const Eigen::Matrix2d decay = covariance.topLeftCorner<2, 2>();
  // zeta = sigma / omega_n and omega_n = sqrt(sigma^2 + omega^2), differentiated in (sigma, omega).
  const double omega_n = std::hypot(sigma, omega);
  const Eigen::Vector2d d_zeta(omega * omega / (omega_n * omega_n * omega_n),
                               -sigma * omega / (omega_n * omega_n * omega_n));
  const Eigen::Vector2d d_omega_n(sigma / omega_n, omega / omega_n);
  const double v_zeta = d_zeta.dot(decay * d_zeta);
  const double v_omega = d_omega_n.dot(decay * d_omega_n);
  return {v_zeta > 0.0 ? std::sqrt(v_zeta) : 0.0,
          v_omega > 0.0 ? std::sqrt(v_omega) / (2.0 * std::numbers::pi) : 0.0};
}

std::vector<double> viscous_decay_model(const ViscousDecayFit& fit,
                                        double sample_rate_hz,
                                        std::size_t samples) {
  std::vector<double> y(samples);
  const double omega = 2.0 * std::numbers::pi * fit.damped_frequency_hz;
  for (std::size_t k = 0; k < samples; ++k) {
    const double t = static_cast<double>(k) / sample_rate_hz;
    double v = std::exp(-fit.decay_rate_1_s * t) * (fit.cosine_amplitude * std::cos(omega * t) +
                                                    fit.sine_amplitude * std::sin(omega * t)) +
               fit.offset;
    for (std::size_t j = 0; j < fit.line_frequency_hz.size(); ++j) {
      const double phase = 2.0 * std::numbers::pi * fit.line_frequency_hz[j] * t;
      v += fit.line_cosine[j] * std::cos(phase) + fit.line_sine[j] * std::sin(phase);
    }
    y[k] = v;
  }
  return y;
}

}  // namespace damprig::reduce

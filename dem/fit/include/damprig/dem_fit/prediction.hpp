// A calibrated DEM's prediction at other cases and speeds, with a 95 % predictive band
// (docs/dem-fit.md, "damprig dem predict").
//
// For every case and speed of a sweep: the best point of the fit at as many seeds as the fit
// averaged (its own seeds: FIT.toml's seed + kPredictSeedOffset on, never a measured campaign's),
// written as recordings with a campaign manifest that `damprig reduce` reads; and `draws`
// parameter sets drawn from the fit's posterior, one run each at further seeds of its own. Every
// run is reduced in memory as the fit reduces its trials and put on amplitude bins (the measured
// decays' range when a measurement is given, the best point's otherwise). Per bin the predicted
// value is the best point's seed mean and the band
//
//   mean +- t_{0.975, draws - 1} sqrt(s_draws^2 + s_meas^2),
//
// s_draws the scatter of the draws (the parameters' uncertainty and the DEM's seed-to-seed
// scatter of one release), s_meas the fit's measurement sigma (median over its bins), the t
// quantile for a scatter measured from `draws` runs. With a measurement, each measured bin is
// counted inside or outside the band.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "damprig/dem_fit/calibration.hpp"
#include "damprig/dem_recording/sweep.hpp"
#include "damprig/rig/gnuplot_plots.hpp"
#include "damprig/rig/results.hpp"

namespace damprig::dem_fit {

struct PredictionSettings {
  int draws = 8;  // posterior draws for the band (>= 3)
  int bins = 6;   // amplitude bins when no measurement gives them
  int threads = 1;
  const rig::SystemCharacterization* system = nullptr;  // the beam at each speed, when given
  const rig::ResultsFile* measured = nullptr;           // the held-out measurement, when given
  std::function<void(std::size_t done, std::size_t total)> progress;
};

struct PredictedCurve {
  std::string configuration;  // as the reduction names it ("T-3mm")
  std::filesystem::path case_file;
  double rotation_speed_rev_s = 0.0;
  double gamma_r = 0.0;             // R (2 pi Omega)^2 / g0
  std::vector<double> amplitude_m;  // bin centres [m]
  std::vector<double> gamma;        // A (2 pi f)^2 / g0 at the predicted f
  std::vector<double> damping_ratio;
  std::vector<double> damping_lower_95;
  std::vector<double> damping_upper_95;
  std::vector<double> frequency_hz;
  std::vector<double> frequency_lower_95_hz;
  std::vector<double> frequency_upper_95_hz;
  // With a measurement (NaN where a bin has too few measured cycles): its binned curve and
  // whether each of its bins lies inside the band (1 / 0; NaN without).
  std::vector<double> measured_damping_ratio;
  std::vector<double> measured_frequency_hz;
  std::vector<double> damping_inside;
  std::vector<double> frequency_inside;
  std::size_t measured_decays = 0;
  std::size_t runs = 0;
  std::size_t failed_runs = 0;
  std::string error;  // why no curve could be made ("" when there is one)
};

struct Prediction {
  std::vector<dem_recording::SweepRun> recordings;  // the best point's runs, written to disk
  std::vector<PredictedCurve> curves;
  std::size_t measured_bins = 0;  // measured bins compared (zeta and f counted apart)
  std::size_t inside = 0;         // of them inside the band
};

// Runs the prediction and writes the best point's recordings, `folder`/campaign.toml and
// `folder`/prediction.h5 (atomically, with provenance). Every case is checked with the fitted
// values before any run; bad input throws damprig::Error naming the file.
Prediction predict(const std::filesystem::path& fit_file,
                   const FitSummary& fit,
                   const dem_recording::Sweep& sweep,
                   const std::filesystem::path& folder,
                   const PredictionSettings& settings,
                   const std::string& version,
                   const std::string& commit);

// Reads a prediction.h5; throws damprig::Error naming the file when it is not one.
std::vector<PredictedCurve> read_prediction(const std::filesystem::path& path);

// The 95 % bands of zeta against Gamma/Gamma_R that the zones plot draws: the curves at the speeds
// where Gamma_R > 0 that hold points.
std::vector<rig::ZoneBand> zone_bands(const std::vector<PredictedCurve>& curves);

}  // namespace damprig::dem_fit

// Static strain-gauge calibration: known tip displacements against bridge voltage, at rest.
//
// Least-squares line y_tip = K V + b (Eigen, QR) with standard errors from the residual variance,
// R^2 and the residual standard deviation. Points are taken in the order measured, loading up to
// the largest displacement and unloading after it; the hysteresis is the largest difference in
// voltage between the two branches at the same displacement (interpolated), as a fraction of the
// full-scale voltage span. Non-linearity is judged by a quadratic fit: the response is flagged when
// the quadratic term changes the full-scale displacement by more than 1 %.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace damprig::rig {

struct StaticCalibration {
  double gain_m_per_v = 0.0;  // K [m/V]
  double offset_m = 0.0;      // b [m]
  double gain_standard_error_m_per_v = 0.0;
  double offset_standard_error_m = 0.0;
  double r_squared = 0.0;
  double residual_std_m = 0.0;       // [m]
  double hysteresis_fraction = 0.0;  // of the full-scale voltage span [-]
  double nonlinearity_fraction =
      0.0;                 // quadratic term at full scale over full-scale displacement [-]
  bool nonlinear = false;  // nonlinearity_fraction > 1 %
  std::size_t points = 0;
  std::vector<std::string> warnings;

  // The bridge voltage turned into a tip displacement at rest [m].
  double tip_displacement_m(double bridge_voltage_v) const {
    return gain_m_per_v * bridge_voltage_v + offset_m;
  }
};

// Fits points given in the order measured (at least 3). Throws damprig::Error for too few points or
// a constant voltage.
StaticCalibration fit_static_calibration(std::span<const double> tip_displacement_m,
                                         std::span<const double> bridge_voltage_v,
                                         const std::string& source);

// Reads CAL.csv (columns tip_displacement_m, bridge_voltage_v, the CSV rules of the signal files)
// and fits it.
StaticCalibration calibrate_from_file(const std::filesystem::path& csv);

// CAL.json written by `damprig calibrate static`, read back (keys gain_m_per_v, offset_m, ...).
StaticCalibration read_calibration_json(const std::filesystem::path& path);

// The calibration of a file that is either CAL.json (read) or the calibration CSV (fitted).
StaticCalibration load_calibration(const std::filesystem::path& path);

}  // namespace damprig::rig

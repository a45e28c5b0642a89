// The calibration file FIT.toml (documented key by key in docs/dem-fit.md): the measured decays to
// fit (a RESULTS.h5 of `damprig reduce`, one decay or one configuration and speed per target), the
// DEM case that models each target, the beam from a SYSTEM.h5 of `damprig characterize`, the
// contact parameters to fit with their bounds, the residuals' amplitude bins and weights, and the
// solver's settings.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "damprig/dem/dem_case.hpp"

namespace damprig::dem_fit {

// How a parameter's box is mapped onto the unit interval z in [0, 1] on which the fit's prior is
// uniform: coefficients linearly, z = (p - lower) / (upper - lower); moduli and scales
// logarithmically, z = ln(p / lower) / ln(upper / lower) (a prior uniform in ln p).
enum class Transform { kLinear, kLog };

// A fitted parameter: one value written to every key it ties (one restitution for ball-ball and
// ball-wall, say).
struct FitParameter {
  std::string name;
  std::vector<std::string> keys;  // case-file keys, "contact.restitution_ball_ball", ...
  double start = 0.0;
  double lower = 0.0;
  double upper = 0.0;
  Transform transform = Transform::kLinear;
  int line = 0;  // in FIT.toml, for messages
};

// A measured decay to reproduce: by configuration and speed (every accepted decay of the results
// file at that configuration and within 2 % of that speed) or by recording file name and decay
// index.
struct FitTarget {
  std::string name;
  std::filesystem::path case_file;
  std::string configuration;
  double rotation_speed_rev_s = -1.0;  // < 0: selected by recording and decay
  std::string recording;
  std::size_t decay = 0;  // 1-based
  int line = 0;
};

struct ResidualSettings {
  double amplitude_min_m = 0.0;
  double amplitude_max_m = 0.0;
  int bins = 8;                   // logarithmically spaced between the two amplitudes
  int min_points_per_bin = 3;     // measured cycles a bin needs to take part
  double damping_weight = 1.0;    // multiplies the whitened damping residuals
  double frequency_weight = 1.0;  // multiplies the whitened frequency residuals
};

// The search (docs/dem-fit.md, "The solver"): a Sobol exploration, then rounds that add points
// where the posterior on the emulator needs them, until the emulator's share of the likelihood's
// variance is small where the posterior lies, or a budget is spent.
struct SolverSettings {
  int explore_points_per_parameter = 10;  // Sobol design over the box (>= 1)
  int noise_repeats = 4;    // seeds at the best explored point for the DEM's scatter (>= 2)
  int seeds_per_point = 2;  // seeds each point averages (>= 1)
  int batch_points = 0;     // points a round adds (0: max(4, 2 n))
  int min_rounds = 2;       // rounds run whatever the emulator says
  int max_rounds = 12;      // rounds at most
  int max_runs = 3000;      // DEM runs at most (the budget; the last round is cut to fit)
  double emulator_tolerance = 0.03;  // stop when the emulator's variance is below this share of the
                                     // data's, averaged over the posterior
  bool reuse_settled_bed = true;     // settle once per target and seed with the start values
};

struct FitConfig {
  std::filesystem::path source;
  std::string name;
  std::filesystem::path results;  // RESULTS.h5
  std::filesystem::path system;   // SYSTEM.h5 ("" : the cases' own beams)
  std::uint64_t seed = 1;
  std::vector<FitTarget> targets;
  std::vector<FitParameter> parameters;
  ResidualSettings residuals;
  SolverSettings solver;
};

// Reads FIT.toml and checks it against itself and the file system (the results and system files
// exist, the cases read and validate, every key is fittable, lower < start < upper, ...) before any
// simulation; throws damprig::Error naming the file, line and key. `results_override`, when given,
// replaces the results file FIT.toml names (which then need not exist); `system_override` the same
// for the system file.
FitConfig read_fit_config(const std::filesystem::path& path,
                          const std::filesystem::path& results_override = {},
                          const std::filesystem::path& system_override = {});

// The keys a parameter may tie, and whether a key is a coefficient (linear) or a modulus (log).
// contact.youngs_modulus_scale multiplies the balls' and the walls' moduli of the case file.
bool is_fittable_key(const std::string& key);
Transform transform_of(const std::string& key);

// The case with `value` written to `key` (a fittable key); the case's own moduli are the base of
// contact.youngs_modulus_scale.
void apply_parameter(dem::DemCase& c,
                     const std::string& key,
                     double value,
                     const dem::DemCase& base);

// p -> z in [0, 1] and back, for a parameter's transform and box.
double to_unit(const FitParameter& p, double value);
double from_unit(const FitParameter& p, double z);

}  // namespace damprig::dem_fit

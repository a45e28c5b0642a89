// damprig decay FILE: natural frequency and damping of one free decay.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <span>

#include "cli_support.hpp"
#include "damprig/core/error.hpp"
#include "damprig/reduce/free_decay.hpp"
#include "damprig/rig/segmentation.hpp"

namespace damprig::tools {
namespace {

struct DecayCommandOptions {
  SignalInput input;
  reduce::FreeDecayOptions analysis;
  bool quantity_given = false;  // --quantity on the command line
  std::optional<double> start_s;
  std::optional<double> end_s;
  bool json = false;
  std::string curves;
};

const char* quantity_name(reduce::SignalQuantity q) {
  switch (q) {
    case reduce::SignalQuantity::kVelocity:
      return "velocity";
    case reduce::SignalQuantity::kAcceleration:
      return "acceleration";
    default:
      return "displacement";
  }
}

nlohmann::json to_json(const reduce::FreeDecayResult& r) {
  return {{"status", reduce::to_string(r.status)},
          {"message", r.message},
          {"natural_frequency_hz", r.natural_frequency_hz},
          {"damping_ratio", r.damping_ratio},
          {"natural_frequency_hz_logdec", r.natural_frequency_hz_logdec},
          {"damping_ratio_logdec", r.damping_ratio_logdec},
          {"natural_frequency_hz_freevib", r.natural_frequency_hz_freevib},
          {"damping_ratio_freevib", r.damping_ratio_freevib},
          {"damping_ratio_std_error", r.damping_ratio_std_error},
          {"damping_ratio_logdec_std_error", r.damping_ratio_logdec_std_error},
          {"damping_ratio_freevib_std_error", r.damping_ratio_freevib_std_error},
          {"estimator_spread", r.estimator_spread},
          {"warnings", r.warnings},
          {"start_time_s", r.start_time_s},
          {"end_time_s", r.end_time_s},
          {"cycles", r.cycles},
          {"dominant_frequency_hz", r.dominant_frequency_hz},
          {"initial_amplitude", r.initial_amplitude},
          {"noise_floor", r.noise_floor},
          {"rotation_lines_hz", r.line_frequency_hz},
          {"clipped_samples", r.clipped_samples},
          {"clipped_cycles", r.clipped_cycles},
          {"fit",
           {{"iterations", r.fit.iterations},
            {"rms_residual", r.fit.rms_residual},
            {"decay_rate_1_s", r.fit.decay_rate_1_s},
            {"offset", r.fit.offset}}}};
}

void print_summary(const reduce::FreeDecayResult& r, const std::string& path) {
  std::cout << "damprig decay: " << path << "\n";
  std::cout << "  status                " << reduce::to_string(r.status);
  if (!r.message.empty()) std::cout << " (" << r.message << ")";
  std::cout << "\n";
  if (r.status != reduce::DecayStatus::kOk && r.status != reduce::DecayStatus::kFitNotConverged)
    return;
  std::cout << std::setprecision(5);
  std::cout << "  decay                 " << r.start_time_s << " s to " << r.end_time_s << " s, "
            << r.cycles << " cycles\n";
  std::cout << "  natural frequency     " << r.natural_frequency_hz << " Hz (least squares), "
            << r.natural_frequency_hz_logdec << " Hz (peaks), " << r.natural_frequency_hz_freevib
            << " Hz (FREEVIB)\n";
  std::cout << "  damping ratio         " << r.damping_ratio << " (least squares), "
            << r.damping_ratio_logdec << " (log decrement), " << r.damping_ratio_freevib
            << " (FREEVIB)\n";
  std::cout << "  standard error        " << r.damping_ratio_std_error << ", "
            << r.damping_ratio_logdec_std_error << ", " << r.damping_ratio_freevib_std_error
            << " (spread " << std::round(1000.0 * r.estimator_spread) / 10.0 << " %)\n";
  for (const std::string& w : r.warnings) std::cout << "  warning               " << w << "\n";
  if (!r.line_frequency_hz.empty()) {
    std::cout << "  rotation lines [Hz]  ";
    for (double f : r.line_frequency_hz) std::cout << ' ' << f;
    std::cout << "\n";
  }
  if (r.clipped_samples > 0) {
    std::cout << "  clipped               " << r.clipped_samples
              << " samples at the record's extremes (the sensor's range): " << r.clipped_cycles
              << " cycles left out of the curves\n";
  }
}

// Every decay of the record, when it holds more than one (plucks, releases): the segmentation of
// `damprig reduce`, each accepted segment analysed on its own. A slow decay's tail wavers about the
// segmentation's threshold in noise: the short runs that gives (too few cycles above it, or no
// decay in them) are counted, not listed, and a record left with one decay is a record of one
// decay.
struct RecordDecay {
  rig::DecaySegment segment;
  reduce::FreeDecayResult result;
};

struct RecordDecays {
  std::vector<RecordDecay> decays;
  std::size_t short_runs = 0;
};

RecordDecays record_decays(const reduce::SampledSignal& s, const reduce::FreeDecayOptions& a) {
  RecordDecays out;
  const auto segments = rig::segment_decays(s.samples, s.sample_rate_hz);
  if (segments.size() < 2) return out;
  std::size_t analysed = 0;
  for (const rig::DecaySegment& g : segments) {
    RecordDecay d{g, {}};
    if (g.accepted) {
      const std::span<const double> part(s.samples.data() + g.first, g.last - g.first + 1);
      d.result = reduce::analyze_free_decay(
          part,
          s.sample_rate_hz,
          s.start_time_s + static_cast<double>(g.first) / s.sample_rate_hz,
          a);
      if (d.result.status == reduce::DecayStatus::kTooFewCycles ||
          d.result.status == reduce::DecayStatus::kNoDecayFound) {
        ++out.short_runs;
        continue;
      }
      ++analysed;
    } else if (g.reason.starts_with("only ")) {
      ++out.short_runs;
      continue;
    }
    out.decays.push_back(std::move(d));
  }
  if (analysed < 2) out = {};
  return out;
}

int run_decay(const DecayCommandOptions& options) {
  reduce::SampledSignal signal = options.input.load();
  // --start-s / --end-s: the part of the record analysed, on its own time base.
  if (options.start_s || options.end_s) {
    const double fs = signal.sample_rate_hz;
    const double t0 = signal.start_time_s;
    const double t_end = t0 + static_cast<double>(signal.samples.size()) / fs;
    const double from_s = options.start_s.value_or(t0);
    const double to_s = options.end_s.value_or(t_end);
    if (!(from_s < to_s) || to_s <= t0 || from_s >= t_end) {
      throw CLI::ValidationError("--start-s",
                                 damprig::detail::message("the part from ",
                                                          from_s,
                                                          " s to ",
                                                          to_s,
                                                          " s is empty or outside the record (",
                                                          t0,
                                                          " s to ",
                                                          t_end,
                                                          " s)"));
    }
    const auto first = static_cast<std::size_t>(std::max(0.0, std::ceil((from_s - t0) * fs)));
    const auto last =
        std::min(signal.samples.size(),
                 static_cast<std::size_t>(std::max(0.0, std::floor((to_s - t0) * fs))));
    signal.samples =
        std::vector<double>(signal.samples.begin() + static_cast<std::ptrdiff_t>(first),
                            signal.samples.begin() + static_cast<std::ptrdiff_t>(last));
    signal.start_time_s = t0 + static_cast<double>(first) / fs;
    if (signal.samples.size() < reduce::kMinimumSamples) {
      throw CLI::ValidationError("--start-s", "the part analysed holds too few samples");
    }
  }
  reduce::FreeDecayOptions a = options.analysis;
  // A recording's channel says what it measures: analysed as that, unless --quantity says
  // otherwise.
  if (const auto q = analysis_quantity(options.input.quantity); q && !options.quantity_given)
    a.quantity = *q;
  const reduce::FreeDecayResult r =
      reduce::analyze_free_decay(signal.samples, signal.sample_rate_hz, signal.start_time_s, a);
  const auto meta = provenance("decay",
                               {options.input.path},
                               {{"column", signal.name},
                                {"quantity", quantity_name(a.quantity)},
                                {"unit", options.input.unit},
                                {"sample_rate_hz", signal.sample_rate_hz},
                                {"rotation_speed_rev_s", a.rotation_speed_rev_s},
                                {"rotation_orders", a.rotation_orders},
                                {"noise_floor_factor", a.noise_floor_factor},
                                {"min_frequency_hz", a.min_frequency_hz},
                                {"max_frequency_hz", a.max_frequency_hz},
                                {"trim_cycles", a.trim_cycles},
                                {"window_cycles", a.window_cycles}});
  const bool usable =
      r.status == reduce::DecayStatus::kOk || r.status == reduce::DecayStatus::kFitNotConverged;
  if (!options.curves.empty() && usable) {
    write_output(options.curves, [&](std::ostream& out) {
      out << provenance_comment(meta);
      out << "t,cycle,amplitude,natural_frequency_hz,damping_ratio,natural_frequency_std_error_hz,"
             "damping_ratio_std_error\n";
      // A standard error the cycle method does not give is an empty field.
      const auto error = [](double v) {
        return std::isfinite(v) ? format_number(v) : std::string();
      };
      for (const auto& c : r.per_cycle) {
        out << format_number(c.time_s) << ',' << c.cycle << ',' << format_number(c.amplitude) << ','
            << format_number(c.natural_frequency_hz) << ',' << format_number(c.damping_ratio) << ','
            << error(c.natural_frequency_std_error_hz) << ',' << error(c.damping_ratio_std_error)
            << '\n';
      }
    });
  }
  const RecordDecays found = record_decays(signal, a);
  const std::vector<RecordDecay>& all = found.decays;
  if (options.json) {
    nlohmann::json report = to_json(r);
    if (!all.empty()) {
      nlohmann::json decays = nlohmann::json::array();
      for (const RecordDecay& d : all) {
        nlohmann::json one = {
            {"accepted", d.segment.accepted},
            {"reason", d.segment.reason},
            {"segment_start_s",
             signal.start_time_s + static_cast<double>(d.segment.first) / signal.sample_rate_hz},
            {"segment_end_s",
             signal.start_time_s + static_cast<double>(d.segment.last) / signal.sample_rate_hz}};
        if (d.segment.accepted) {
          one["status"] = reduce::to_string(d.result.status);
          one["natural_frequency_hz"] = d.result.natural_frequency_hz;
          one["damping_ratio"] = d.result.damping_ratio;
          one["cycles"] = d.result.cycles;
          one["clipped_cycles"] = d.result.clipped_cycles;
        }
        decays.push_back(one);
      }
      report["decays"] = decays;
      report["short_runs"] = found.short_runs;
    }
    report["provenance"] = meta;
    std::cout << report.dump(2) << '\n';
  } else {
    print_summary(r, options.input.path);
    if (!all.empty()) {
      std::cout << "  decays in the record  " << all.size() << " (the one above is the largest)";
      if (found.short_runs > 0)
        std::cout << "; " << found.short_runs << " short runs above the threshold not listed";
      std::cout << "\n";
      for (std::size_t k = 0; k < all.size(); ++k) {
        const RecordDecay& d = all[k];
        std::cout << "    " << k + 1 << ": from "
                  << signal.start_time_s +
                         static_cast<double>(d.segment.first) / signal.sample_rate_hz
                  << " s: ";
        if (!d.segment.accepted) {
          std::cout << d.segment.reason << "\n";
        } else {
          std::cout << reduce::to_string(d.result.status) << ", " << d.result.natural_frequency_hz
                    << " Hz, zeta " << d.result.damping_ratio << ", " << d.result.cycles
                    << " cycles\n";
        }
      }
    }
  }
  return r.status == reduce::DecayStatus::kOk ? kSuccess : kNumericalFailure;
}

}  // namespace

void register_decay_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<DecayCommandOptions>();
  CLI::App* command = app.add_subcommand(
      "decay",
      "Free-decay analysis: start and end, natural frequency [Hz] and damping ratio [-] by least "
      "squares, log decrement and FREEVIB, per-cycle backbone and damping curve");
  options->input.add_options(*command);
  auto& a = options->analysis;
  command
      ->add_option("--rotation-speed-rev-s",
                   a.rotation_speed_rev_s,
                   "Rotation speed [rev/s]; removes rotation orders 1..k before the analysis")
      ->check(finite_number_from(0.0, "rev/s"));
  command->add_option("--rotation-orders", a.rotation_orders, "Rotation orders removed (k)")
      ->capture_default_str()
      ->check(CLI::Range(1, 20));
  command
      ->add_option("--noise-floor-factor",
                   a.noise_floor_factor,
                   "The decay ends below this multiple of the noise floor")
      ->capture_default_str()
      ->check(finite_number(1.0, 1000.0, ""));
  command
      ->add_option(
          "--min-frequency-hz", a.min_frequency_hz, "Lower edge of the search for f_n [Hz]")
      ->check(finite_number_from(0.0, "Hz"));
  command
      ->add_option(
          "--max-frequency-hz", a.max_frequency_hz, "Upper edge of the search for f_n [Hz]")
      ->check(finite_number_from(0.0, "Hz"));
  command
      ->add_option("--window-cycles",
                   a.window_cycles,
                   "Per-cycle curves: length of the local damped-sinusoid fit window [periods]")
      ->capture_default_str()
      ->check(finite_number(0.5, 10.0, "periods"));
  const std::map<std::string, reduce::CycleMethod> methods = {
      {"local-fit", reduce::CycleMethod::kLocalFit},
      {"crests", reduce::CycleMethod::kCrests},
      {"freevib", reduce::CycleMethod::kFreevib}};
  command
      ->add_option("--cycle-method",
                   a.cycle_method,
                   "Estimator of the per-cycle curves (docs/algorithms.md)")
      ->transform(CLI::CheckedTransformer(methods, CLI::ignore_case))
      ->default_str("local-fit");
  const std::map<std::string, reduce::SignalQuantity> quantities = {
      {"displacement", reduce::SignalQuantity::kDisplacement},
      {"velocity", reduce::SignalQuantity::kVelocity},
      {"acceleration", reduce::SignalQuantity::kAcceleration}};
  CLI::Option* quantity =
      command
          ->add_option("--quantity",
                       a.quantity,
                       "What the signal measures; the analysed mode is the dominant one of the "
                       "displacement (default: a recording channel's own quantity, else "
                       "displacement)")
          ->transform(CLI::CheckedTransformer(quantities, CLI::ignore_case))
          ->default_str("displacement");
  command->add_option("--start-s", options->start_s, "Analyse the record from this time on [s]");
  command->add_option("--end-s", options->end_s, "Analyse the record up to this time [s]");
  command->add_flag("--json",
                    options->json,
                    "Print the result as JSON (docs/cli.md: the decay's keys, clipped_samples, "
                    "clipped_cycles, and decays when the record holds several)");
  command->add_option("--curves",
                      options->curves,
                      "Write per-cycle curves CSV: t [s], cycle (after the release, from 0), "
                      "amplitude, natural_frequency_hz [Hz], damping_ratio [-]");
  command->callback([options, quantity, &exit_code] {
    options->quantity_given = quantity->count() > 0;
    const auto& band = options->analysis;
    if (band.min_frequency_hz > 0.0 && band.max_frequency_hz > 0.0 &&
        band.min_frequency_hz >= band.max_frequency_hz) {
      throw CLI::ValidationError(
          "--min-frequency-hz",
          damprig::detail::message("the band [",
                                   band.min_frequency_hz,
                                   ", ",
                                   band.max_frequency_hz,
                                   "] Hz is empty: the lower edge must be below the upper"));
    }
    refuse_output_over_inputs({options->curves}, {options->input.path});
    exit_code = run_decay(*options);
  });
}

}  // namespace damprig::tools

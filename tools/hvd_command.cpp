// damprig hvd FILE --components N: Hilbert vibration decomposition of one signal.
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "damprig/reduce/hvd.hpp"

namespace damprig::tools {
namespace {

struct HvdCommandOptions {
  SignalInput input;
  int components = 1;
  double cutoff_hz = 0.0;
  std::string output;
  bool json = false;
};

constexpr std::size_t kSamplesPerComponent = 8;

int run_hvd(const HvdCommandOptions& options) {
  const reduce::SampledSignal signal = options.input.load();
  // A cut-off the user gave above what the low-pass takes was held there without a word.
  if (options.cutoff_hz > reduce::kHvdMaxCutoffFraction * signal.sample_rate_hz) {
    throw Error(damprig::detail::message(options.input.path,
                                         ": --cutoff-hz ",
                                         options.cutoff_hz,
                                         " Hz lies above 0.45 of the file's sample rate (",
                                         signal.sample_rate_hz,
                                         " Hz), the highest cut-off the low-pass takes"));
  }
  reduce::HvdOptions hvd_options;
  hvd_options.max_components = options.components;
  hvd_options.cutoff_hz = options.cutoff_hz;
  // A component needs some samples of its own: fewer than kSamplesPerComponent a component is no
  // decomposition.
  if (signal.samples.size() < kSamplesPerComponent * static_cast<std::size_t>(options.components)) {
    throw Error(damprig::detail::message(options.input.path,
                                         ": ",
                                         signal.samples.size(),
                                         " samples are too few for ",
                                         options.components,
                                         " components (at least ",
                                         kSamplesPerComponent,
                                         " a component)"));
  }
  // The record's mean (an accelerometer's offset, a bridge's zero) is no vibration: taken out
  // first, or the first component locks onto it; it is reported, and the residual holds it again.
  std::vector<double> centred = signal.samples;
  double offset = 0.0;
  for (double v : centred) offset += v;
  offset /= static_cast<double>(centred.size());
  for (double& v : centred) v -= offset;
  reduce::HvdResult result = reduce::hvd(centred, signal.sample_rate_hz, hvd_options);
  for (double& v : result.residual) v += offset;
  if (result.components.empty()) {
    std::cerr << "damprig hvd: " << options.input.path << ": no component found in "
              << signal.samples.size() << " samples (" << options.components << " asked for)\n";
    return kNumericalFailure;
  }
  const auto meta = provenance("hvd",
                               {options.input.path},
                               {{"column", signal.name},
                                {"sample_rate_hz", signal.sample_rate_hz},
                                {"components", options.components},
                                {"cutoff_hz", options.cutoff_hz}});
  if (!options.json || !options.output.empty()) {
    write_output(options.output, [&](std::ostream& out) {
      out << provenance_comment(meta);
      out << "t,residual";
      for (std::size_t j = 1; j <= result.components.size(); ++j) {
        out << ",c" << j << ",amplitude" << j << ",frequency_hz" << j;
      }
      out << '\n';
      for (std::size_t k = 0; k < signal.samples.size(); ++k) {
        out << format_number(signal.start_time_s + static_cast<double>(k) / signal.sample_rate_hz)
            << ',' << format_number(result.residual[k]);
        for (const auto& c : result.components) {
          out << ',' << format_number(c.signal[k]) << ',' << format_number(c.amplitude[k]) << ','
              << format_number(c.frequency_hz[k]);
        }
        out << '\n';
      }
    });
  }
  if (options.json) {
    nlohmann::json components = nlohmann::json::array();
    for (std::size_t j = 0; j < result.components.size(); ++j) {
      const auto& c = result.components[j];
      components.push_back({{"index", j + 1},
                            {"mean_frequency_hz", c.mean_frequency_hz},
                            {"energy_fraction", c.energy_fraction},
                            {"cutoff_hz", c.cutoff_hz}});
    }
    nlohmann::json report = {{"components", components}, {"offset", offset}, {"provenance", meta}};
    std::cout << report.dump(2) << '\n';
  }
  return kSuccess;
}

}  // namespace

void register_hvd_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<HvdCommandOptions>();
  CLI::App* command = app.add_subcommand("hvd",
                                         "Hilbert vibration decomposition: columns t [s], "
                                         "residual, then c<j>, amplitude<j>, frequency_hz<j> [Hz]");
  options->input.add_options(*command);
  command->add_option("--components", options->components, "Number of components to extract")
      ->required()
      ->check(CLI::Range(1, 64));
  command
      ->add_option("--cutoff-hz",
                   options->cutoff_hz,
                   "Low-pass cut-off [Hz] below the spacing of components (default: a quarter of "
                   "the residual's amplitude-weighted mean instantaneous frequency)")
      ->check(finite_number_from(0.0, "Hz", true));
  command->add_option("-o,--output", options->output, "Output CSV (default: standard output)");
  command->add_flag("--json",
                    options->json,
                    "Print as JSON the offset taken out and per component mean_frequency_hz [Hz] "
                    "(weighted by the amplitude squared), energy_fraction and cutoff_hz");
  command->callback([options, &exit_code] {
    refuse_output_over_inputs({options->output}, {options->input.path});
    exit_code = run_hvd(*options);
  });
}

}  // namespace damprig::tools

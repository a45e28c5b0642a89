// damprig hilbert FILE [-o OUT.csv]: analytic signal and instantaneous quantities of one signal.
#include <memory>

#include "cli_support.hpp"
#include "damprig/reduce/analytic_signal.hpp"

namespace damprig::tools {
namespace {

struct HilbertOptions {
  SignalInput input;
  std::string output;
  bool mirror = false;
};

int run_hilbert(const HilbertOptions& options) {
  const reduce::SampledSignal signal = options.input.load();
  const reduce::AnalyticSignalOptions analytic_options{
      options.mirror ? reduce::EndTreatment::kMirror : reduce::EndTreatment::kNone, 0};
  const auto analytic = reduce::analytic_signal(signal.samples, analytic_options);
  const auto amplitude = reduce::instantaneous_amplitude(analytic);
  const auto phase = reduce::unwrapped_phase(analytic);
  const auto frequency = reduce::instantaneous_frequency_hz(analytic, signal.sample_rate_hz);
  const auto meta = provenance("hilbert",
                               {options.input.path},
                               {{"column", signal.name},
                                {"sample_rate_hz", signal.sample_rate_hz},
                                {"end_treatment", options.mirror ? "mirror" : "none"}});
  write_output(options.output, [&](std::ostream& out) {
    out << provenance_comment(meta);
    out << "t,x,hilbert,amplitude,phase_rad,frequency_hz\n";
    for (std::size_t k = 0; k < analytic.size(); ++k) {
      const double t = signal.start_time_s + static_cast<double>(k) / signal.sample_rate_hz;
      out << format_number(t) << ',' << format_number(signal.samples[k]) << ','
          << format_number(analytic[k].imag()) << ',' << format_number(amplitude[k]) << ','
          << format_number(phase[k]) << ',' << format_number(frequency[k]) << '\n';
    }
  });
  return kSuccess;
}

}  // namespace

void register_hilbert_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<HilbertOptions>();
  CLI::App* command = app.add_subcommand(
      "hilbert",
      "Analytic signal: columns t [s], x, hilbert, amplitude, phase_rad [rad], frequency_hz [Hz]");
  options->input.add_options(*command);
  command->add_option("-o,--output", options->output, "Output CSV (default: standard output)");
  command->add_flag(
      "--mirror", options->mirror, "Mirror the record at both ends to reduce end effects");
  command->callback([options, &exit_code] {
    refuse_output_over_inputs({options->output}, {options->input.path});
    exit_code = run_hilbert(*options);
  });
}

}  // namespace damprig::tools

// damprig synth campaign -o DIR: writes the virtual rig's sample campaign (recordings, calibration,
// beam description, manifest). damprig synth dem-campaign CASE.toml --beam BEAM.toml -o DIR: a
// campaign whose ball-filled decays the DEM made, recorded through the virtual rig's instruments,
// with the empty-container runs and the static calibration that reduce and characterize need.
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_support.hpp"
#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/parallel_jobs.hpp"
#include "damprig/core/version.hpp"
#include "damprig/dem/procedure.hpp"
#include "damprig/dem_recording/dem_campaign.hpp"
#include "damprig/rig/beam_model.hpp"
#include "damprig/rig/virtual_rig.hpp"

namespace damprig::tools {
namespace {

using damprig::detail::message;

struct SynthOptions {
  std::string output;
  std::uint64_t seed = 1;
};

int run_synth(const SynthOptions& options) {
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  std::size_t count = 0;
  rig::write_sample_campaign(
      options.output, options.seed, [&](std::size_t done, std::size_t total) {
        count = total;
        if (terminal)
          std::cerr << "\rdamprig synth: " << done << "/" << total << " recordings" << std::flush;
      });
  if (terminal) std::cerr << "\n";
  std::cout << "damprig synth: " << count
            << " recordings, calibration.csv, beam.toml and campaign.toml in " << options.output
            << "\n";
  return kSuccess;
}

// The campaign's settings, with their defaults, are the library's spec; the paths stay as given.
struct DemCampaignOptions {
  std::string case_file;
  std::string beam;
  std::string output;
  dem_recording::DemCampaignSpec spec;
};

// The index of the first value that an earlier one repeats.
template <typename T>
std::optional<std::size_t> first_repeat(const std::vector<T>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (std::find(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(i), values[i]) !=
        values.begin() + static_cast<std::ptrdiff_t>(i))
      return i;
  }
  return std::nullopt;
}

int run_synth_dem_campaign(const DemCampaignOptions& o) {
  if (const auto k = first_repeat(o.spec.speeds_rev_s)) {
    throw CLI::ValidationError("--speeds",
                               "speed " + format_number(o.spec.speeds_rev_s[*k]) + " listed twice");
  }
  if (const auto k = first_repeat(o.spec.seeds)) {
    throw CLI::ValidationError("--seeds",
                               "seed " + std::to_string(o.spec.seeds[*k]) + " listed twice");
  }
  dem_recording::DemCampaignSpec spec = o.spec;
  spec.case_file = o.case_file;
  spec.beam_file = o.beam;
  const dem_recording::DemCampaignPlan plan = dem_recording::plan_dem_campaign(spec);
  const std::filesystem::path dir(o.output);
  refuse_output_over_inputs({o.output}, {o.case_file, o.beam});
  for (const auto& run : plan.runs)
    refuse_output_over_inputs({(dir / run.file).string()}, {o.case_file, o.beam});
  check_output_folder(dir);
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  dem_recording::write_dem_campaign(plan, dir, [&](std::size_t done, std::size_t total) {
    if (terminal)
      std::cerr << "\rdamprig synth dem-campaign: " << done << " of " << total << " DEM runs"
                << std::flush;
  });
  if (terminal) std::cerr << "\n";
  std::cout << "damprig synth dem-campaign: " << plan.runs.size() << " DEM decays and "
            << plan.empty_runs.size()
            << " empty-container runs, calibration.csv, campaign.toml and truth.json in "
            << dir.string() << "\n";
  return kSuccess;
}

}  // namespace

// Seeds from 1 to 10^15, checked on the text: a negative number would wrap round to 2^64 - k in
// an unsigned option, and a huge one would saturate.
CLI::Validator seed_range() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (ec != std::errc() || ptr != text.data() + text.size() || value < 1 ||
            value > 1000000000000000ULL) {
          return "a seed is a whole number from 1 to 10^15, not '" + text + "'";
        }
        return "";
      },
      "SEED in [1, 10^15]");
}

void register_synth_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<SynthOptions>();
  CLI::App* synth =
      app.add_subcommand("synth", "Synthetic recordings from the virtual rig (known truth)");
  CLI::App* campaign = synth->add_subcommand("campaign", "Write the sample campaign into a folder");
  synth->require_subcommand(1);
  campaign->add_option("-o,--output", options->output, "Output folder")->required();
  campaign->add_option("--seed", options->seed, "Noise seed (same seed, same files)")
      ->capture_default_str()
      ->check(seed_range());
  campaign->callback([options, &exit_code] { exit_code = run_synth(*options); });

  auto dem = std::make_shared<DemCampaignOptions>();
  CLI::App* dem_campaign = synth->add_subcommand("dem-campaign",
                                                 "A campaign of DEM decays recorded through the "
                                                 "virtual rig's instruments (known contact law)");
  dem_campaign
      ->add_option("CASE",
                   dem->case_file,
                   "CASE.toml of the ball-filled container (its contact values are the truth)")
      ->required();
  dem_campaign
      ->add_option("--beam", dem->beam, "BEAM.toml (SI units): the beam with the empty container")
      ->required();
  dem_campaign
      ->add_option("-o,--output",
                   dem->output,
                   "Output folder (recordings/, calibration.csv, campaign.toml, truth.json)")
      ->required();
  dem_campaign->add_option("--speeds", dem->spec.speeds_rev_s, "Rotation speeds [rev/s]")
      ->delimiter(',')
      ->check(finite_number_from(0.0, "rev/s"))
      ->capture_default_str();
  dem_campaign
      ->add_option("--seeds", dem->spec.seeds, "Insertion seeds: one DEM release each per speed")
      ->delimiter(',')
      ->capture_default_str()
      ->check(seed_range());
  dem_campaign
      ->add_option("--damping-ratio",
                   dem->spec.damping_ratio,
                   "Structural damping ratio of beam and empty container [-]")
      ->check(finite_number(0.0, 0.5, ""))
      ->capture_default_str();
  dem_campaign
      ->add_option("--lead-in-s",
                   dem->spec.lead_in_s,
                   "Time the cam holds the tip before the DEM's hold [s]")
      ->check(finite_number(0.0, 60.0, "s"))
      ->capture_default_str();
  dem_campaign
      ->add_option("--empty-decay-s",
                   dem->spec.empty_decay_s,
                   "Decay recorded in each empty-container run [s]")
      ->check(finite_number(0.1, 600.0, "s"))
      ->capture_default_str();
  dem_campaign->add_option("--threads", dem->spec.threads, "DEM runs in parallel")
      ->check(CLI::Range(1, 256));
  dem_campaign->add_option("--seed", dem->spec.noise_seed, "Noise seed (same seeds, same files)")
      ->capture_default_str()
      ->check(seed_range());
  dem_campaign->callback([dem, &exit_code] { exit_code = run_synth_dem_campaign(*dem); });
}

}  // namespace damprig::tools

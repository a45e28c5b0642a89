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
#include <mutex>
#include <optional>

#include "cli_support.hpp"
#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/parallel_jobs.hpp"
#include "damprig/core/version.hpp"
#include "damprig/dem/procedure.hpp"
#include "damprig/dem_recording/run_recording.hpp"
#include "damprig/rig/beam_model.hpp"
#include "damprig/rig/virtual_rig.hpp"

namespace damprig::tools {
namespace {

using damprig::detail::message;

struct SynthOptions {
  std::string output;
  std::uint64_t seed = 1;
};

void write_beam_toml(const std::filesystem::path& path, const rig::BeamDescription& b) {
  damprig::write_file_atomically(path, [&](std::ostream& out) {
    out << "# Beam description (all SI units), written by damprig synth\n";
    out << "length_m = " << format_number(b.length_m) << "\n";
    out << "hub_radius_m = " << format_number(b.hub_radius_m) << "\n";
    out << "bending_stiffness_n_m2 = " << format_number(b.bending_stiffness_n_m2) << "\n";
    out << "mass_per_length_kg_m = " << format_number(b.mass_per_length_kg_m) << "\n";
    out << "tip_mass_kg = " << format_number(b.tip_mass_kg) << "\n";
    out << "tip_mass_offset_m = " << format_number(b.tip_mass_offset_m) << "\n";
    out << "gauge_position_m = " << format_number(b.gauge_position_m) << "\n";
  });
}

void write_calibration_csv(const std::filesystem::path& path,
                           double gain_m_per_v,
                           double bridge_offset_v,
                           std::uint64_t seed) {
  const auto calibration =
      rig::synthesize_static_calibration(gain_m_per_v, bridge_offset_v, 5e-3, 10, 4e-3, 3e-4, seed);
  damprig::write_file_atomically(path, [&](std::ostream& out) {
    out << "# static calibration at rest, loading then unloading; true gain "
        << format_number(gain_m_per_v) << " m/V\n";
    out << "tip_displacement_m,bridge_voltage_v\n";
    for (const auto& [y, v] : calibration)
      out << format_number(y) << ',' << format_number(v) << '\n';
  });
}

int run_synth(const SynthOptions& options) {
  namespace fs = std::filesystem;
  const fs::path dir(options.output);
  fs::create_directories(dir / "recordings");
  const rig::VirtualCampaign campaign = rig::sample_campaign(options.seed);
  write_beam_toml(dir / "beam.toml", campaign.beam);
  write_calibration_csv(dir / "calibration.csv",
                        campaign.calibration_gain_m_per_v,
                        campaign.bridge_offset_v,
                        options.seed);
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  std::size_t done = 0;
  std::string manifest =
      "# Sample campaign of the damprig virtual rig\nname = \"virtual rig sample campaign\"\n"
      "calibration = \"calibration.csv\"\nbeam = \"beam.toml\"\n";
  for (const auto& run : campaign.runs) {
    rig::Recording recording = rig::synthesize_recording(campaign.beam, run.pd, run.test);
    rig::write_recording(dir / run.file, recording);
    manifest += "\n[[recording]]\nfile = \"" + run.file + "\"\n";
    if (terminal)
      std::cerr << "\rdamprig synth: " << ++done << "/" << campaign.runs.size() << " recordings"
                << std::flush;
  }
  if (terminal) std::cerr << "\n";
  damprig::write_file_atomically(dir / "campaign.toml",
                                 [&](std::ostream& out) { out << manifest; });
  std::cout << "damprig synth: " << campaign.runs.size()
            << " recordings, calibration.csv, beam.toml and campaign.toml in " << dir.string()
            << "\n";
  return kSuccess;
}

struct DemCampaignOptions {
  std::string case_file;
  std::string beam;
  std::string output;
  std::vector<double> speeds{0.0, 1.0, 2.0, 3.0};
  std::vector<std::uint64_t> seeds{7, 8};
  double damping_ratio = 0.003;
  double lead_in_s = 0.5;
  double empty_decay_s = 2.0;
  int threads = 1;
  std::uint64_t seed = 1;
};

std::string speed_tag(double speed) {
  char tag[32];
  std::snprintf(tag, sizeof tag, "%.2frps", speed);
  return tag;
}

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

// The contact values a DEM campaign is made with: its truth.
rig::Metadata contact_truth(const dem::DemCase& c) {
  return {{"restitution_ball_ball", c.ball_ball.restitution},
          {"restitution_ball_wall", c.ball_wall.restitution},
          {"friction_ball_ball", c.ball_ball.friction},
          {"friction_ball_wall", c.ball_wall.friction},
          {"rolling_friction_ball_ball", c.ball_ball.rolling_friction},
          {"rolling_friction_ball_wall", c.ball_wall.rolling_friction}};
}

// The DEM's tip displacement as the rig records it: the cam holds the tip for `lead_in_s` before
// the DEM's recorded hold begins (the segmentation wants a hold of a few periods, the DEM needs
// only a short one; lengthened at slow speeds, see below), then the instruments of the virtual rig.
// The DEM's metadata stays (its release time moved by the lead-in); its energy series and snapshots
// do not (they are not what a rig records).
rig::Recording instrumented(const rig::Recording& run,
                            const dem::DemCase& c,
                            const rig::BeamDescription& beam,
                            rig::VirtualTest test,
                            double lead_in_s,
                            const std::string& case_sha256,
                            const std::string& beam_sha256) {
  // The DEM samples at a whole number of its time steps, not exactly at 1 / output_interval_s.
  test.sample_rate_hz = run.sample_rate_hz;
  // At slow speeds the lead-in is lengthened so that the record spans three revolutions: the tacho
  // needs two pulses at least to give a speed.
  const double record_s =
      static_cast<double>(run.channel("tip_displacement").samples.size()) / run.sample_rate_hz;
  if (test.rotation_speed_rev_s > 0.0)
    lead_in_s = std::max(lead_in_s, 3.0 / test.rotation_speed_rev_s - record_s);
  const rig::Recording held = dem_recording::with_lead_in(run, lead_in_s);
  rig::Recording rec;
  rec.sample_rate_hz = run.sample_rate_hz;
  rec.start_time = "2026-12-17T10:00:00Z";
  rec.channels =
      rig::instrument_tip_displacement(beam, held.channel("tip_displacement").samples, test);
  rec.metadata = held.metadata;
  rec.metadata["rig_id"] = std::string("damprig-dem-virtual-rig");
  rec.metadata["operator_notes"] =
      std::string("DEM decay recorded through the virtual rig's strain bridge, tacho and noise");
  const rig::BeamState state = rig::BeamModel(beam).at(test.rotation_speed_rev_s);
  rec.truth = contact_truth(c);
  rec.truth.insert({{"equivalent_mass_kg", c.equivalent_mass_kg},
                    {"natural_frequency_hz", c.natural_frequency_hz},
                    {"damping_ratio", c.damping_ratio},
                    {"strain_to_tip_ratio", state.strain_to_tip_ratio},
                    {"static_tip_offset_m", state.static_tip_offset_m},
                    {"rotation_speed_rev_s", test.rotation_speed_rev_s},
                    {"calibration_gain_m_per_v", test.calibration_gain_m_per_v},
                    {"bridge_offset_v", test.bridge_offset_v},
                    {"strain_noise_v", test.strain_noise_v},
                    {"noise_seed", static_cast<double>(test.seed)}});
  rec.provenance = {{"tool", std::string("damprig synth dem-campaign")},
                    {"version", std::string(damprig::version())},
                    {"commit", std::string(damprig::git_commit())},
                    {"case_sha256", case_sha256},
                    {"beam_sha256", beam_sha256}};
  return rec;
}

int run_synth_dem_campaign(const DemCampaignOptions& o) {
  namespace fs = std::filesystem;
  const fs::path dir(o.output);
  const rig::BeamDescription beam = rig::read_beam_description(o.beam);
  const rig::BeamModel model(beam);
  const dem::DemCase base = dem::read_dem_case(o.case_file);
  if (base.motion != dem::ContainerMotion::kSdof) {
    throw Error(o.case_file +
                ": the campaign records the beam's tip, so [beam] motion must be \"sdof\"");
  }
  if (const auto k = first_repeat(o.speeds)) {
    throw CLI::ValidationError("--speeds",
                               "speed " + format_number(o.speeds[*k]) + " listed twice");
  }
  if (const auto k = first_repeat(o.seeds)) {
    throw CLI::ValidationError("--seeds", "seed " + std::to_string(o.seeds[*k]) + " listed twice");
  }
  const std::string case_sha256 = damprig::sha256_file(o.case_file);
  const std::string beam_sha256 = damprig::sha256_file(o.beam);

  // The beam of every run from the beam model at its speed (the empty container's m_e and f_n, as
  // characterize finds them) with the given structural damping, so that no number is typed twice.
  struct Run {
    dem::DemCase c;
    rig::VirtualTest test;
    fs::path file;
    rig::Recording recording;
  };
  std::vector<Run> runs;
  std::uint64_t noise_seed = o.seed;
  char ball[32];
  std::snprintf(ball, sizeof ball, "%gmm", std::round(base.ball_diameter_m * 1e4) / 10.0);
  for (double speed : o.speeds) {
    const rig::BeamState state = model.at(speed);
    for (std::uint64_t seed : o.seeds) {
      Run run;
      run.c = base;
      run.c.rotation_speed_rev_s = speed;
      run.c.seed = seed;
      run.c.beam_table.clear();
      run.c.equivalent_mass_kg = state.modal_mass_kg;
      run.c.natural_frequency_hz = state.natural_frequency_hz;
      run.c.damping_ratio = o.damping_ratio;
      run.c.threads = 1;
      dem::validate_dem_case(run.c);
      run.test.rotation_speed_rev_s = speed;
      run.test.seed = ++noise_seed;
      run.file = fs::path("recordings") / (base.container_id + "-" + ball + "_" + speed_tag(speed) +
                                           "_s" + std::to_string(seed) + ".h5");
      runs.push_back(std::move(run));
    }
  }
  refuse_output_over_inputs({o.output}, {o.case_file, o.beam});
  for (const Run& run : runs)
    refuse_output_over_inputs({(dir / run.file).string()}, {o.case_file, o.beam});
  check_output_folder(dir);

  // Every recording is made in memory before any is written: a run that fails leaves no campaign.
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  std::mutex print;
  damprig::run_jobs(
      runs.size(),
      std::max(1, o.threads),
      [&](std::size_t k) {
        Run& run = runs[k];
        try {
          const dem::DemRunResult r = dem::run_dem_case(run.c);
          dem_recording::RunProvenance p;
          p.tool = "damprig synth dem-campaign";
          p.version = damprig::version();
          p.commit = damprig::git_commit();
          p.case_sha256 = case_sha256;
          run.recording = instrumented(dem_recording::run_recording(run.c, r, p),
                                       run.c,
                                       beam,
                                       run.test,
                                       o.lead_in_s,
                                       case_sha256,
                                       beam_sha256);
        } catch (const std::exception& e) {
          throw Error(message(o.case_file,
                              " at ",
                              run.c.rotation_speed_rev_s,
                              " rev/s, seed ",
                              run.c.seed,
                              ": ",
                              e.what()));
        }
      },
      [&](std::size_t done, std::size_t total) {
        std::lock_guard<std::mutex> lock(print);
        if (terminal)
          std::cerr << "\rdamprig synth dem-campaign: " << done << " of " << total << " DEM runs"
                    << std::flush;
      });
  if (terminal) std::cerr << "\n";

  // The empty container at the same speeds (the virtual rig's linear oscillator on the same beam):
  // the reference runs of characterize and of the damping zones.
  std::vector<std::pair<fs::path, rig::Recording>> empty;
  for (double speed : o.speeds) {
    rig::ParticleDamperConfiguration pd;
    pd.container_id = base.container_id;
    pd.cavity_diameter_m = base.cavity_diameter_m;
    pd.cavity_depth_m = base.cavity_depth_m;
    pd.ball_diameter_m = 0.0;
    pd.radius_m = base.radius_m;
    pd.structural_damping_ratio = o.damping_ratio;
    rig::VirtualTest test;
    test.rotation_speed_rev_s = speed;
    test.sample_rate_hz = 1.0 / base.output_interval_s;
    test.releases = 1;
    test.first_release_s = o.lead_in_s;
    test.decay_s = o.empty_decay_s;
    test.duration_s = o.lead_in_s + o.empty_decay_s + 0.4;
    if (speed > 0.0)
      test.duration_s = std::max(test.duration_s, 3.0 / speed);  // three tacho pulses
    test.release_displacement_m = base.release_displacement_m;
    test.seed = ++noise_seed;
    empty.emplace_back(
        fs::path("recordings") / (base.container_id + "-empty_" + speed_tag(speed) + ".h5"),
        rig::synthesize_recording(beam, pd, test));
  }

  fs::create_directories(dir / "recordings");
  for (const Run& run : runs) rig::write_recording(dir / run.file, run.recording);
  for (const auto& [file, recording] : empty) rig::write_recording(dir / file, recording);
  const rig::VirtualTest instruments;
  write_calibration_csv(dir / "calibration.csv",
                        instruments.calibration_gain_m_per_v,
                        instruments.bridge_offset_v,
                        o.seed);
  const fs::path beam_from_dir = fs::proximate(fs::absolute(o.beam), fs::absolute(dir));
  const fs::path case_from_dir = fs::proximate(fs::absolute(o.case_file), fs::absolute(dir));
  damprig::write_file_atomically(dir / "campaign.toml", [&](std::ostream& out) {
    out << "# DEM campaign written by damprig synth dem-campaign from "
        << case_from_dir.generic_string() << " and " << beam_from_dir.generic_string()
        << " (paths from this folder)\n";
    out << "name = \"DEM campaign: " << base.container_id << ", " << base.count << " x " << ball
        << " balls\"\n";
    out << "calibration = \"calibration.csv\"\nbeam = \"" << beam_from_dir.generic_string()
        << "\"\n";
    for (const auto& [file, recording] : empty)
      out << "\n[[recording]]\nfile = \"" << file.generic_string() << "\"\n";
    for (const Run& run : runs)
      out << "\n[[recording]]\nfile = \"" << run.file.generic_string() << "\"\n";
  });
  nlohmann::json truth = {{"case", case_from_dir.generic_string()},
                          {"beam", beam_from_dir.generic_string()},
                          {"damping_ratio", o.damping_ratio},
                          {"calibration_gain_m_per_v", instruments.calibration_gain_m_per_v}};
  for (const auto& [key, value] : contact_truth(base)) truth[key] = std::get<double>(value);
  nlohmann::json table = nlohmann::json::array();
  for (double speed : o.speeds) {
    const rig::BeamState state = model.at(speed);
    table.push_back({{"rotation_speed_rev_s", speed},
                     {"equivalent_mass_kg", state.modal_mass_kg},
                     {"natural_frequency_hz", state.natural_frequency_hz},
                     {"strain_to_tip_ratio", state.strain_to_tip_ratio}});
  }
  truth["beam_table"] = table;
  damprig::write_file_atomically(dir / "truth.json",
                                 [&](std::ostream& out) { out << truth.dump(2) << "\n"; });
  std::cout << "damprig synth dem-campaign: " << runs.size() << " DEM decays and " << empty.size()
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
  dem_campaign->add_option("--speeds", dem->speeds, "Rotation speeds [rev/s]")
      ->delimiter(',')
      ->check(finite_number_from(0.0, "rev/s"))
      ->capture_default_str();
  dem_campaign->add_option("--seeds", dem->seeds, "Insertion seeds: one DEM release each per speed")
      ->delimiter(',')
      ->capture_default_str()
      ->check(seed_range());
  dem_campaign
      ->add_option("--damping-ratio",
                   dem->damping_ratio,
                   "Structural damping ratio of beam and empty container [-]")
      ->check(finite_number(0.0, 0.5, ""))
      ->capture_default_str();
  dem_campaign
      ->add_option(
          "--lead-in-s", dem->lead_in_s, "Time the cam holds the tip before the DEM's hold [s]")
      ->check(finite_number(0.0, 60.0, "s"))
      ->capture_default_str();
  dem_campaign
      ->add_option(
          "--empty-decay-s", dem->empty_decay_s, "Decay recorded in each empty-container run [s]")
      ->check(finite_number(0.1, 600.0, "s"))
      ->capture_default_str();
  dem_campaign->add_option("--threads", dem->threads, "DEM runs in parallel")
      ->check(CLI::Range(1, 256));
  dem_campaign->add_option("--seed", dem->seed, "Noise seed (same seeds, same files)")
      ->capture_default_str()
      ->check(seed_range());
  dem_campaign->callback([dem, &exit_code] { exit_code = run_synth_dem_campaign(*dem); });
}

}  // namespace damprig::tools

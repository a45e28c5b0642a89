#include "damprig/dem_recording/dem_campaign.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/parallel_jobs.hpp"
#include "damprig/core/version.hpp"
#include "damprig/dem_recording/run_recording.hpp"

namespace damprig::dem_recording {
namespace {

using detail::message;
namespace fs = std::filesystem;

std::string speed_tag(double speed) {
  char tag[32];
  std::snprintf(tag, sizeof tag, "%.2frps", speed);
  return tag;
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
  const rig::Recording held = with_lead_in(run, lead_in_s);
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

std::string ball_tag(const dem::DemCase& c) {
  char ball[32];
  std::snprintf(ball, sizeof ball, "%gmm", std::round(c.ball_diameter_m * 1e4) / 10.0);
  return ball;
}

}  // namespace

DemCampaignPlan plan_dem_campaign(const DemCampaignSpec& spec) {
  DemCampaignPlan plan;
  plan.spec = spec;
  plan.beam = rig::read_beam_description(spec.beam_file);
  const rig::BeamModel model(plan.beam);
  plan.base = dem::read_dem_case(spec.case_file);
  const dem::DemCase& base = plan.base;
  if (base.motion != dem::ContainerMotion::kSdof) {
    throw Error(spec.case_file.string() +
                ": the campaign records the beam's tip, so [beam] motion must be \"sdof\"");
  }
  // The beam of every run from the beam model at its speed (the empty container's m_e and f_n, as
  // characterize finds them) with the given structural damping, so that no number is typed twice.
  std::uint64_t noise_seed = spec.noise_seed;
  const std::string ball = ball_tag(base);
  for (double speed : spec.speeds_rev_s) {
    const rig::BeamState state = model.at(speed);
    for (std::uint64_t seed : spec.seeds) {
      DemCampaignPlan::Run run;
      run.c = base;
      run.c.rotation_speed_rev_s = speed;
      run.c.seed = seed;
      run.c.beam_table.clear();
      run.c.equivalent_mass_kg = state.modal_mass_kg;
      run.c.natural_frequency_hz = state.natural_frequency_hz;
      run.c.damping_ratio = spec.damping_ratio;
      run.c.threads = 1;
      dem::validate_dem_case(run.c);
      run.test.rotation_speed_rev_s = speed;
      run.test.seed = ++noise_seed;
      run.file = fs::path("recordings") / (base.container_id + "-" + ball + "_" + speed_tag(speed) +
                                           "_s" + std::to_string(seed) + ".h5");
      plan.runs.push_back(std::move(run));
    }
  }
  // The empty container at the same speeds (the virtual rig's linear oscillator on the same beam):
  // the reference runs of characterize and of the damping zones.
  for (double speed : spec.speeds_rev_s) {
    DemCampaignPlan::EmptyRun empty;
    empty.file =
        fs::path("recordings") / (base.container_id + "-empty_" + speed_tag(speed) + ".h5");
    empty.pd.container_id = base.container_id;
    empty.pd.cavity_diameter_m = base.cavity_diameter_m;
    empty.pd.cavity_depth_m = base.cavity_depth_m;
    empty.pd.ball_diameter_m = 0.0;
    empty.pd.radius_m = base.radius_m;
    empty.pd.structural_damping_ratio = spec.damping_ratio;
    rig::VirtualTest& test = empty.test;
    test.rotation_speed_rev_s = speed;
    test.sample_rate_hz = 1.0 / base.output_interval_s;
    test.releases = 1;
    test.first_release_s = spec.lead_in_s;
    test.decay_s = spec.empty_decay_s;
    test.duration_s = spec.lead_in_s + spec.empty_decay_s + 0.4;
    if (speed > 0.0) test.duration_s = std::max(test.duration_s, 3.0 / speed);  // three pulses
    test.release_displacement_m = base.release_displacement_m;
    test.seed = ++noise_seed;
    plan.empty_runs.push_back(std::move(empty));
  }
  return plan;
}

void write_dem_campaign(const DemCampaignPlan& plan,
                        const fs::path& folder,
                        const std::function<void(std::size_t, std::size_t)>& progress) {
  const DemCampaignSpec& spec = plan.spec;
  const std::string case_sha256 = damprig::sha256_file(spec.case_file);
  const std::string beam_sha256 = damprig::sha256_file(spec.beam_file);
  std::vector<rig::Recording> recordings(plan.runs.size());
  damprig::run_jobs(
      plan.runs.size(),
      std::max(1, spec.threads),
      [&](std::size_t k) {
        const DemCampaignPlan::Run& run = plan.runs[k];
        try {
          const dem::DemRunResult r = dem::run_dem_case(run.c);
          RunProvenance p;
          p.tool = "damprig synth dem-campaign";
          p.version = damprig::version();
          p.commit = damprig::git_commit();
          p.case_sha256 = case_sha256;
          recordings[k] = instrumented(run_recording(run.c, r, p),
                                       run.c,
                                       plan.beam,
                                       run.test,
                                       spec.lead_in_s,
                                       case_sha256,
                                       beam_sha256);
        } catch (const std::exception& e) {
          throw Error(message(spec.case_file.string(),
                              " at ",
                              run.c.rotation_speed_rev_s,
                              " rev/s, seed ",
                              run.c.seed,
                              ": ",
                              e.what()));
        }
      },
      [&](std::size_t done, std::size_t total) {
        if (progress) progress(done, total);
      });
  std::vector<rig::Recording> empty;
  for (const auto& run : plan.empty_runs)
    empty.push_back(rig::synthesize_recording(plan.beam, run.pd, run.test));

  fs::create_directories(folder / "recordings");
  for (std::size_t k = 0; k < plan.runs.size(); ++k)
    rig::write_recording(folder / plan.runs[k].file, recordings[k]);
  for (std::size_t k = 0; k < plan.empty_runs.size(); ++k)
    rig::write_recording(folder / plan.empty_runs[k].file, empty[k]);
  const rig::VirtualTest instruments;
  rig::write_static_calibration_csv(folder / "calibration.csv",
                                    instruments.calibration_gain_m_per_v,
                                    instruments.bridge_offset_v,
                                    spec.noise_seed);
  const fs::path beam_from_dir = fs::proximate(fs::absolute(spec.beam_file), fs::absolute(folder));
  const fs::path case_from_dir = fs::proximate(fs::absolute(spec.case_file), fs::absolute(folder));
  const dem::DemCase& base = plan.base;
  damprig::write_file_atomically(folder / "campaign.toml", [&](std::ostream& out) {
    out << "# DEM campaign written by damprig synth dem-campaign from "
        << case_from_dir.generic_string() << " and " << beam_from_dir.generic_string()
        << " (paths from this folder)\n";
    out << "name = \"DEM campaign: " << base.container_id << ", " << base.count << " x "
        << ball_tag(base) << " balls\"\n";
    out << "calibration = \"calibration.csv\"\nbeam = \"" << beam_from_dir.generic_string()
        << "\"\n";
    for (const auto& run : plan.empty_runs)
      out << "\n[[recording]]\nfile = \"" << run.file.generic_string() << "\"\n";
    for (const auto& run : plan.runs)
      out << "\n[[recording]]\nfile = \"" << run.file.generic_string() << "\"\n";
  });
  nlohmann::json truth = {{"case", case_from_dir.generic_string()},
                          {"beam", beam_from_dir.generic_string()},
                          {"damping_ratio", spec.damping_ratio},
                          {"calibration_gain_m_per_v", instruments.calibration_gain_m_per_v}};
  for (const auto& [key, value] : contact_truth(base)) truth[key] = std::get<double>(value);
  nlohmann::json table = nlohmann::json::array();
  const rig::BeamModel model(plan.beam);
  for (double speed : spec.speeds_rev_s) {
    const rig::BeamState state = model.at(speed);
    table.push_back({{"rotation_speed_rev_s", speed},
                     {"equivalent_mass_kg", state.modal_mass_kg},
                     {"natural_frequency_hz", state.natural_frequency_hz},
                     {"strain_to_tip_ratio", state.strain_to_tip_ratio}});
  }
  truth["beam_table"] = table;
  damprig::write_file_atomically(folder / "truth.json",
                                 [&](std::ostream& out) { out << truth.dump(2) << "\n"; });
}

}  // namespace damprig::dem_recording

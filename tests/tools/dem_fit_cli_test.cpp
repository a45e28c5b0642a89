// damprig dem fit and damprig dem predict on the DEM sample campaign (data/dem-campaign): the JSON
// report against FIT.h5 read with the HDF5 C API itself, bad inputs refused with exit 2 before any
// run and without an output, and a prediction that damprig reduce reads.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "support/hdf5_peek.hpp"
#include "support/process.hpp"

namespace damprig::testing {
namespace {

namespace fs = std::filesystem;

// A folder per test: ctest runs the tests of this file as separate processes, side by side.
fs::path scratch(const std::string& name) {
  return scratch_path(std::string("dem_fit_cli_test_") +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name(),
                      name);
}

// The sample campaign reduced, as the README's demo does.
fs::path sample_results() {
  const fs::path out = scratch("results.h5");
  const auto r =
      run_damprig({"reduce", data_path("dem-campaign-one-ball/campaign.toml"), "-o", out.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return out;
}

// A small fit: the restitution alone, from the decays at rest.
fs::path small_fit(const std::string& extra = "") {
  const fs::path p = scratch("fit.toml");
  std::ofstream(p)
      << "results = \"results.h5\"\n"
      << extra << "[[target]]\ncase = \"" << data_path("dem-campaign-one-ball/T_1ball.toml")
      << "\"\nconfiguration = \"T-3mm\"\nrotation_speed_rev_s = 0.0\n"
      << "[[parameter]]\nname = \"restitution\"\n"
      << "keys = [\"contact.restitution_ball_ball\", \"contact.restitution_ball_wall\"]\n"
      << "start = 0.65\nlower = 0.5\nupper = 0.97\n[residuals]\nbins = 4\n"
      << "[solver]\nexplore_points_per_parameter = 3\nnoise_repeats = 3\nseeds_per_point = "
         "2\nmin_rounds = 1\nmax_rounds = 1\n";
  return p;
}

// The beam model of the DEM sample campaign at a speed, from `damprig beam --json`.
nlohmann::json beam_at(double speed) {
  const auto r = run_damprig({"beam",
                              data_path("dem-campaign-one-ball/beam.toml"),
                              "--rotation-speed-rev-s",
                              std::to_string(speed),
                              "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

// The sample case at one speed and seed with the beam `beam_section` instead of its table.
fs::path sample_case_with(const std::string& name,
                          double speed,
                          int seed,
                          const std::string& beam_section) {
  std::ifstream in(data_path("dem-campaign-one-ball/T_1ball.toml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto beam = text.find("[beam]");
  const auto procedure = text.find("[procedure]");
  text = text.substr(0, beam) + beam_section + "\n" + text.substr(procedure);
  const std::string speed_key = "rotation_speed_rev_s = 0.0";
  text.replace(
      text.find(speed_key), speed_key.size(), "rotation_speed_rev_s = " + std::to_string(speed));
  text.replace(text.find("seed = 7"), 8, "seed = " + std::to_string(seed));
  const fs::path p = scratch(name);
  std::ofstream(p) << text;
  return p;
}

TEST(CliDemFit, FitsTheSampleCampaignAndWritesFitH5) {
  sample_results();
  const fs::path out = scratch("fit.h5");
  fs::remove(out);
  const auto r = run_damprig(
      {"dem", "fit", small_fit().string(), "-o", out.string(), "--json", "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // Every key --help names is there, and --help names every key there.
  const auto help = run_damprig({"dem", "fit", "--help"});
  for (const auto& [key, value] : j.items()) {
    EXPECT_NE(help.out.find(key), std::string::npos) << key << " is not listed in --help";
  }
  for (const char* key : {"status",
                          "parameters",
                          "correlation",
                          "reduced_chi_square",
                          "discrepancy_scale",
                          "rounds",
                          "simulations",
                          "wall_time_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  const auto& e = j["parameters"]["restitution"];
  const double value = e["value"].get<double>();
  EXPECT_LE(e["lower_95"].get<double>(), e["lower_68"].get<double>());
  EXPECT_LE(e["upper_68"].get<double>(), e["upper_95"].get<double>());
  EXPECT_GT(e["std_error"].get<double>(), 0.0);
  EXPECT_GT(j["simulations"].get<int>(), 0);
  // FIT.h5, read independently: the same numbers, bit for bit.
  ASSERT_TRUE(fs::exists(out));
  EXPECT_EQ(read_number_attribute(out, "/", "format_version"), 2.0);
  EXPECT_EQ(read_number_attribute(out, "/parameters/p000", "value"), value);
  EXPECT_EQ(read_number_attribute(out, "/parameters/p000", "lower_95"),
            e["lower_95"].get<double>());
  EXPECT_EQ(read_number_attribute(out, "/", "simulations"), j["simulations"].get<double>());
  // plot fit draws it (gnuplot), and refuses a file that is not a FIT.h5.
  const fs::path image = scratch("fit.svg");
  fs::remove(image);
  const auto plot = run_damprig({"plot", "fit", out.string(), "-o", image.string()});
  ASSERT_EQ(plot.exit_code, 0) << plot.err;
  std::ifstream svg(image);
  const std::string head((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  EXPECT_NE(head.find("<svg"), std::string::npos);
  EXPECT_NE(head.find("restitution"), std::string::npos);
  const auto refused = run_damprig(
      {"plot", "fit", scratch("results.h5").string(), "-o", scratch("bad.svg").string()});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("not a FIT.h5"), std::string::npos) << refused.err;
  // Without --json: the parameters with their intervals, and no raw solver log line.
  const auto text = run_damprig({"dem", "fit", small_fit().string(), "-o", out.string()});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("restitution = "), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("95 % interval ["), std::string::npos) << text.out;
  EXPECT_EQ(text.err.find("WARNING"), std::string::npos) << text.err;
  EXPECT_EQ(text.err.find("InitGoogleLogging"), std::string::npos) << text.err;
}

TEST(CliDemFit, AFitThatCannotRunExitsThreeWithWhatRanInFitH5) {
  sample_results();
  // 0.02 s of decay: no run gives a decay.
  const fs::path short_case = scratch("short.toml");
  {
    std::ifstream in(data_path("dem-campaign-one-ball/T_1ball.toml"));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("decay_s = 0.8"), 13, "decay_s = 0.02");
    std::ofstream(short_case) << text;
  }
  const fs::path p = scratch("fit.toml");
  std::ofstream(p) << "results = \"results.h5\"\n[[target]]\nname = \"at rest\"\ncase = \""
                   << short_case.string()
                   << "\"\nconfiguration = \"T-3mm\"\nrotation_speed_rev_s = 0.0\n"
                   << "[[parameter]]\nname = \"restitution\"\n"
                   << "keys = [\"contact.restitution_ball_ball\"]\n"
                   << "start = 0.65\nlower = 0.5\nupper = 0.97\n[residuals]\nbins = 4\n"
                   << "[solver]\nexplore_points_per_parameter = 2\n";
  const fs::path out = scratch("failed.h5");
  fs::remove(out);
  const auto r = run_damprig({"dem", "fit", p.string(), "-o", out.string()});
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("fit.toml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'at rest'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("restitution = "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("WARNING"), std::string::npos) << r.err;
  ASSERT_TRUE(fs::exists(out));
  EXPECT_GT(read_number_attribute(out, "/", "simulations"), 0.0);
}

TEST(CliDemFit, BadInputsAreRefusedBeforeAnyRunWithoutOutput) {
  sample_results();
  const fs::path out = scratch("fit.h5");
  fs::remove(out);
  // An unknown key: named with the file and line.
  auto r = run_damprig({"dem", "fit", small_fit("bins = 4\n").string(), "-o", out.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("fit.toml:2: unknown key 'bins'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // A results file that is not there.
  r = run_damprig({"dem",
                   "fit",
                   small_fit().string(),
                   "--results",
                   scratch("nowhere.h5").string(),
                   "-o",
                   out.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nowhere.h5: no such results file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // A results file that is not a results file.
  r = run_damprig({"dem",
                   "fit",
                   small_fit().string(),
                   "--results",
                   data_path("dem-campaign-one-ball/T_1ball.toml"),
                   "-o",
                   out.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // The output over an input.
  r = run_damprig({"dem", "fit", small_fit().string(), "-o", scratch("results.h5").string()});
  EXPECT_NE(r.exit_code, 0);
  // --cache naming -o's file, or the folder -o writes into: refused before any run (exit 1).
  for (const fs::path& cache : {out, out.parent_path()}) {
    r = run_damprig(
        {"dem", "fit", small_fit().string(), "-o", out.string(), "--cache", cache.string()});
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("--cache"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  // predict from a file that is not a FIT.h5: no output folder appears.
  const fs::path folder = scratch("predicted");
  fs::remove_all(folder);
  r = run_damprig({"dem",
                   "predict",
                   scratch("results.h5").string(),
                   data_path("dem-campaign-one-ball/sweep.toml"),
                   "-o",
                   folder.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a FIT.h5"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(folder));
}

TEST(CliDemFit, PredictRunsTheSweepAtSeedsOfItsOwnWithABandAndACampaign) {
  sample_results();
  const fs::path fit = scratch("fit.h5");
  const auto fitted = run_damprig(
      {"dem", "fit", small_fit().string(), "-o", fit.string(), "--json", "--threads", "2"});
  ASSERT_EQ(fitted.exit_code, 0) << fitted.err;
  const double value =
      nlohmann::json::parse(fitted.out)["parameters"]["restitution"]["value"].get<double>();
  const fs::path folder = scratch("predicted");
  fs::remove_all(folder);
  auto r = run_damprig({"dem",
                        "predict",
                        fit.string(),
                        data_path("dem-campaign-one-ball/sweep.toml"),
                        "-o",
                        folder.string(),
                        "--results",
                        scratch("results.h5").string(),
                        "--draws",
                        "4",
                        "--json",
                        "--threads",
                        "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // Two speeds at the fit's two seeds per point.
  EXPECT_EQ(j["runs"].get<int>(), 4);
  EXPECT_TRUE(j["parameters"].contains("contact.restitution_ball_wall"));
  EXPECT_GT(j["coverage"]["bins"].get<int>(), 0);
  // The runs carry the fitted restitution and seeds of the prediction's own (FIT.toml's seed 1 +
  // 2000000 on), never the campaign's 7 and 8.
  for (const char* file : {"T_1ball_01.00rps_s2000001.h5",
                           "T_1ball_01.00rps_s2000002.h5",
                           "T_1ball_03.00rps_s2000001.h5",
                           "T_1ball_03.00rps_s2000002.h5"}) {
    ASSERT_TRUE(fs::exists(folder / file)) << file;
    EXPECT_EQ(read_number_attribute(folder / file, "/metadata", "dem_restitution_ball_ball"), value)
        << file;
    EXPECT_GE(read_number_attribute(folder / file, "/metadata", "dem_seed"), 2000001.0) << file;
  }
  EXPECT_EQ(read_number_attribute(folder / "prediction.h5", "/", "format_version"), 1.0);
  EXPECT_EQ(read_number_attribute(folder / "prediction.h5", "/", "draws"), 4.0);
  r = run_damprig({"reduce",
                   (folder / "campaign.toml").string(),
                   "-o",
                   (folder / "results.h5").string(),
                   "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto reduced = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  ASSERT_EQ(reduced["decays"].size(), 4u);
  for (const auto& d : reduced["decays"]) EXPECT_TRUE(d["accepted"].get<bool>()) << d.dump();
  // plot zones draws the band beside the measurement.
  const fs::path image = scratch("zones.svg");
  r = run_damprig({"plot",
                   "zones",
                   scratch("results.h5").string(),
                   "--beside",
                   (folder / "results.h5").string(),
                   "--band",
                   (folder / "prediction.h5").string(),
                   "-o",
                   image.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream gp(fs::path(image).replace_extension(".gp"));
  const std::string script((std::istreambuf_iterator<char>(gp)), std::istreambuf_iterator<char>());
  EXPECT_NE(script.find("filledcurves"), std::string::npos);
}

TEST(CliDemFit, PredictRefusesAFolderHoldingAnInputAndAFitOfAnotherVersion) {
  sample_results();
  const fs::path fit = scratch("fit.h5");
  ASSERT_EQ(run_damprig({"dem", "fit", small_fit().string(), "-o", fit.string(), "--threads", "2"})
                .exit_code,
            0);
  // -o is the folder FIT.h5 lies in: its runs could replace an input.
  auto r = run_damprig({"dem",
                        "predict",
                        fit.string(),
                        data_path("dem-campaign-one-ball/sweep.toml"),
                        "-o",
                        fit.parent_path().string()});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("holds the input"), std::string::npos) << r.err;
  // A FIT.h5 of a format version this build does not write.
  const fs::path old = scratch("old.h5");
  fs::copy_file(fit, old, fs::copy_options::overwrite_existing);
  write_number_attribute(old, "/", "format_version", 1.0);
  const fs::path folder = scratch("predicted_old");
  fs::remove_all(folder);
  r = run_damprig({"dem",
                   "predict",
                   old.string(),
                   data_path("dem-campaign-one-ball/sweep.toml"),
                   "-o",
                   folder.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("format_version 1"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(folder));
}

// damprig synth dem-campaign: the strain channel is the DEM's tip seen through the bridge (checked
// against `damprig dem run` of the same case and `damprig beam`'s ratio and sag), the tacho gives
// the speed, and characterize finds the beam model's f0 and Southwell coefficient in the empty
// runs.
TEST(CliDemCampaign, TheRigRecordsTheDemTipThroughTheBridgeAndCharacterizeFindsTheBeam) {
  const fs::path dir = scratch("campaign");
  fs::remove_all(dir);
  auto r = run_damprig({"synth",
                        "dem-campaign",
                        data_path("dem-campaign-one-ball/T_1ball.toml"),
                        "--beam",
                        data_path("dem-campaign-one-ball/beam.toml"),
                        "-o",
                        dir.string(),
                        "--speeds",
                        "0,1,2",
                        "--seeds",
                        "7",
                        "--threads",
                        "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"recordings/T-3mm_0.00rps_s7.h5",
                        "recordings/T-3mm_2.00rps_s7.h5",
                        "recordings/T-empty_1.00rps.h5",
                        "calibration.csv",
                        "campaign.toml",
                        "truth.json"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }

  // The same case run by `dem run`, its beam the model's values at rest (printed exactly by JSON).
  const auto b0 = beam_at(0.0);
  const fs::path rest = sample_case_with(
      "rest.toml",
      0.0,
      7,
      "[beam]\nmotion = \"sdof\"\nequivalent_mass_kg = " + b0["modal_mass_kg"].dump() +
          "\nnatural_frequency_hz = " + b0["natural_frequency_hz"].dump() +
          "\ndamping_ratio = 0.003\n");
  r = run_damprig({"dem", "run", rest.string(), "-o", scratch("rest.h5").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<hsize_t> shape;
  const std::vector<double> tip =
      read_dataset(scratch("rest.h5"), "channels/tip_displacement", shape);
  const fs::path recording = dir / "recordings/T-3mm_0.00rps_s7.h5";
  const std::vector<double> strain = read_dataset(recording, "channels/strain", shape);
  const double gain = read_number_attribute(recording, "/truth", "calibration_gain_m_per_v");
  const double offset = read_number_attribute(recording, "/truth", "bridge_offset_v");
  const auto lead = static_cast<std::size_t>(
      std::llround(read_number_attribute(recording, "/metadata", "dem_lead_in_s") *
                   read_number_attribute(recording, "/", "sample_rate_hz")));
  ASSERT_GT(lead, 0u);
  ASSERT_EQ(strain.size(), tip.size() + lead);
  const double ratio = b0["strain_to_tip_ratio"].get<double>();
  const double sag = b0["static_tip_offset_m"].get<double>();
  // The bridge noise is 2e-4 V, 0.5 um at 2.5 mm/V: six deviations.
  double largest = 0.0;
  for (std::size_t k = 0; k < strain.size(); ++k) {
    const double y = tip[k < lead ? 0 : k - lead];
    ASSERT_NEAR((strain[k] - offset) * gain, ratio * y + sag, 3e-6) << "sample " << k;
    largest = std::max(largest, std::abs(y));
  }
  EXPECT_GT(largest, 2.5e-3);  // the 3 mm release is in it

  // reduce: the speed from the tacho; characterize: the beam model's f0 and S from the empty runs.
  r = run_damprig(
      {"reduce", (dir / "campaign.toml").string(), "-o", (dir / "results.h5").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto reduced = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  ASSERT_EQ(reduced["decays"].size(), 6u);
  for (const auto& d : reduced["decays"]) {
    EXPECT_TRUE(d["accepted"].get<bool>()) << d.dump();
    const double nominal = std::round(d["rotation_speed_rev_s"].get<double>());
    EXPECT_NEAR(d["rotation_speed_rev_s"].get<double>(), nominal, 0.005 * std::max(1.0, nominal))
        << d.dump();
  }
  r = run_damprig({"characterize",
                   (dir / "campaign.toml").string(),
                   "-o",
                   (dir / "system.h5").string(),
                   "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto system = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_NEAR(system["natural_frequency_at_rest_hz"].get<double>(),
              b0["natural_frequency_hz"].get<double>(),
              1e-3 * b0["natural_frequency_hz"].get<double>());
  EXPECT_NEAR(system["southwell_coefficient"].get<double>(),
              b0["southwell_coefficient"].get<double>(),
              0.02 * b0["southwell_coefficient"].get<double>());
  for (const auto& p : system["points"])
    EXPECT_NEAR(p["damping_ratio"].get<double>(), 0.003, 3e-4) << p.dump();
}

TEST(CliDemCampaign, RefusesAHeldContainerRepeatedSpeedsAndAMissingBeamWithoutOutput) {
  const fs::path dir = scratch("campaign");
  fs::remove_all(dir);
  const fs::path held = sample_case_with("held.toml", 0.0, 7, "[beam]\nmotion = \"fixed\"\n");
  auto r = run_damprig({"synth",
                        "dem-campaign",
                        held.string(),
                        "--beam",
                        data_path("dem-campaign-one-ball/beam.toml"),
                        "-o",
                        dir.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(
      r.err.find(
          "held.toml: the campaign records the beam's tip, so [beam] motion must be \"sdof\""),
      std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir));
  r = run_damprig({"synth",
                   "dem-campaign",
                   data_path("dem-campaign-one-ball/T_1ball.toml"),
                   "--beam",
                   data_path("dem-campaign-one-ball/beam.toml"),
                   "-o",
                   dir.string(),
                   "--speeds",
                   "0,1,0"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("speed 0 listed twice"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir));
  r = run_damprig({"synth",
                   "dem-campaign",
                   data_path("dem-campaign-one-ball/T_1ball.toml"),
                   "--beam",
                   scratch("nowhere.toml").string(),
                   "-o",
                   dir.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nowhere.toml"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir));
}

TEST(CliDemFit, MpirunWithThreeRanksGivesTheThreadedResult) {
#ifndef DAMPRIG_HAVE_MPI
  GTEST_SKIP() << "built without MPI";
#else
  sample_results();
  const auto threaded = run_damprig({"dem",
                                     "fit",
                                     small_fit().string(),
                                     "-o",
                                     scratch("threads.h5").string(),
                                     "--json",
                                     "--threads",
                                     "2"});
  ASSERT_EQ(threaded.exit_code, 0) << threaded.err;
  // Rank 0 fits, ranks 1 and 2 simulate. The sanitizer build's leak check would count Open MPI's
  // own allocations at exit, so it is off for the ranks.
  ::setenv("ASAN_OPTIONS", "detect_leaks=0", 1);
  const auto ranks = run_program({"mpirun",
                                  "--allow-run-as-root",
                                  "--oversubscribe",
                                  "-x",
                                  "ASAN_OPTIONS",
                                  "-np",
                                  "3",
                                  DAMPRIG_EXECUTABLE,
                                  "dem",
                                  "fit",
                                  small_fit().string(),
                                  "-o",
                                  scratch("mpi.h5").string(),
                                  "--json"});
  ASSERT_EQ(ranks.exit_code, 0) << ranks.err;
  const auto a = nlohmann::json::parse(threaded.out);
  const auto b = nlohmann::json::parse(ranks.out);  // rank 0 alone prints
  EXPECT_EQ(b["ranks"].get<int>(), 3);
  EXPECT_EQ(a["parameters"], b["parameters"]);
  EXPECT_EQ(a["cost"].get<double>(), b["cost"].get<double>());
  EXPECT_EQ(a["simulations"], b["simulations"]);
  // The same FIT.h5, byte for byte.
  std::ifstream fa(scratch("threads.h5"), std::ios::binary);
  std::ifstream fb(scratch("mpi.h5"), std::ios::binary);
  const std::string ca((std::istreambuf_iterator<char>(fa)), std::istreambuf_iterator<char>());
  const std::string cb((std::istreambuf_iterator<char>(fb)), std::istreambuf_iterator<char>());
  EXPECT_EQ(ca, cb);
#endif
}

}  // namespace
}  // namespace damprig::testing

// The rig commands of the real damprig binary on the sample campaign in data/campaign/.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "damprig/core/output_file.hpp"
#include "damprig/rig/recording.hpp"
#include "support/process.hpp"

namespace damprig::testing {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) { return scratch_path("damprig_rig_cli_test", name); }

TEST(CliCalibrate, RecoversTheVirtualGain) {
  const auto out = scratch("cal.json");
  const auto r = run_damprig(
      {"calibrate", "static", data_path("campaign/calibration.csv"), "-o", out.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // The virtual rig's true gain (virtual_rig.hpp: 2.5 mm/V), to 4 standard errors.
  EXPECT_NEAR(j["gain_m_per_v"].get<double>(),
              2.5e-3,
              4.0 * j["gain_standard_error_m_per_v"].get<double>());
  EXPECT_GT(j["r_squared"].get<double>(), 0.9999);
  EXPECT_TRUE(fs::exists(out));
}

TEST(CliBeam, PrintsTheDocumentedKeys) {
  const auto r = run_damprig(
      {"beam", data_path("campaign/beam.toml"), "--rotation-speed-rev-s", "2", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"natural_frequency_hz",
                          "strain_to_tip_ratio",
                          "static_tip_offset_m",
                          "southwell_coefficient"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  // Centrifugal stiffening: faster than at rest.
  const auto rest =
      nlohmann::json::parse(run_damprig({"beam", data_path("campaign/beam.toml"), "--json"}).out);
  EXPECT_GT(j["natural_frequency_hz"].get<double>(), rest["natural_frequency_hz"].get<double>());
}

TEST(CliReduce, CampaignGivesZonesLeavesRawFilesUntouchedAndIsDeterministic) {
  const fs::path recordings = data_path("campaign/recordings");
  std::map<std::string, std::string> before;
  for (const auto& entry : fs::directory_iterator(recordings))
    before[entry.path().string()] = damprig::sha256_file(entry.path());

  const auto out1 = scratch("results1.h5"), out2 = scratch("results2.h5");
  const auto a = run_damprig({"reduce",
                              data_path("campaign/campaign.toml"),
                              "-o",
                              out1.string(),
                              "--json",
                              "--threads",
                              "2"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto b = run_damprig({"reduce",
                              data_path("campaign/campaign.toml"),
                              "-o",
                              out2.string(),
                              "--json",
                              "--threads",
                              "1"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(a.out, b.out) << "the thread count must not change the numbers";
  // The same command twice: byte-identical results (the thread count is a recorded parameter).
  const auto out3 = scratch("results3.h5");
  ASSERT_EQ(
      run_damprig(
          {"reduce", data_path("campaign/campaign.toml"), "-o", out3.string(), "--threads", "1"})
          .exit_code,
      0);
  EXPECT_EQ(damprig::sha256_file(out2), damprig::sha256_file(out3))
      << "results files must be identical";
  for (const auto& [path, sha] : before)
    EXPECT_EQ(damprig::sha256_file(path), sha) << path << " was modified";

  const auto j = nlohmann::json::parse(a.out);
  ASSERT_GT(j["decays"].size(), 40u);
  for (const char* key : {"recording",
                          "index",
                          "start_time_s",
                          "rotation_speed_rev_s",
                          "gamma_r",
                          "natural_frequency_hz",
                          "damping_ratio",
                          "status"}) {
    EXPECT_TRUE(j["decays"][0].contains(key)) << key;
  }
  ASSERT_EQ(j["zones"].size(), 2u);
  // Virtual truth: tau = 1.3 (2 mm) and 0.8 (4 mm); 15 % as in reduction_test.
  for (const auto& z : j["zones"]) {
    const double tau = z["configuration"] == "B-2mm" ? 1.3 : 0.8;
    EXPECT_NEAR(z["transition_gamma_ratio"].get<double>(), tau, 0.15 * tau) << z["configuration"];
  }
}

TEST(CliReduce, OneBadRecordingIsReportedAndTheOthersAreReduced) {
  const auto dir = scratch("bad_campaign");
  fs::create_directories(dir);
  std::ofstream(dir / "corrupt.h5") << "this is not HDF5";
  std::ofstream(dir / "campaign.toml")
      << "calibration = '" << data_path("campaign/calibration.csv") << "'\n"
      << "beam = '" << data_path("campaign/beam.toml") << "'\n"
      << "[[recording]]\nfile = 'corrupt.h5'\n"
      << "[[recording]]\nfile = '" << data_path("campaign/recordings/B-4mm_01.40rps.h5") << "'\n";
  const auto out = scratch("bad_results.h5");
  fs::remove(out);
  const auto r =
      run_damprig({"reduce", (dir / "campaign.toml").string(), "-o", out.string(), "--json"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("corrupt.h5: not an HDF5 file"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["failed_recordings"], 1);
  EXPECT_GE(j["decays"].size(), 2u);
  EXPECT_TRUE(fs::exists(out));
}

// The text summary: a configuration without zones (one recording at standstill: its decays have
// Gamma_R = 0 and are left out of the zones) says why instead of printing zeros, and a zone limit
// that was not found is named, not printed as nan. A recording whose bridge never left zero has no
// decay at all (its constant tip offset made one of rounding noise), and plotting one says so.
TEST(CliReduce, SummarySaysWhyAConfigurationHasNoZones) {
  const auto calibration = data_path("campaign/calibration.csv");
  const auto beam = data_path("campaign/beam.toml");
  const auto still = run_damprig({"reduce",
                                  data_path("campaign/recordings/B-4mm_00.00rps.h5"),
                                  "--calibration",
                                  calibration,
                                  "--beam",
                                  beam,
                                  "-o",
                                  scratch("still_results.h5").string()});
  EXPECT_EQ(still.exit_code, 0) << still.err;
  EXPECT_NE(still.out.find("B-4mm: no damping zones ("), std::string::npos)
      << still.out << still.err;
  EXPECT_EQ(still.out.find("transition Gamma/Gamma_R = 0,"), std::string::npos) << still.out;
  const auto good = run_damprig({"reduce",
                                 data_path("campaign/recordings/B-4mm_01.40rps.h5"),
                                 "--calibration",
                                 calibration,
                                 "--beam",
                                 beam,
                                 "-o",
                                 scratch("good_results.h5").string()});
  EXPECT_EQ(good.exit_code, 0) << good.err;
  EXPECT_NE(good.out.find("B-4mm: transition Gamma/Gamma_R = "), std::string::npos) << good.out;
  EXPECT_EQ(good.out.find("nan"), std::string::npos) << good.out;

  rig::Recording flat = rig::read_recording(data_path("campaign/recordings/B-4mm_01.40rps.h5"));
  for (auto& c : flat.channels) {
    if (c.name == "strain") std::fill(c.samples.begin(), c.samples.end(), 0.0);
  }
  const auto flat_file = scratch("flat_strain.h5");
  rig::write_recording(flat_file, flat);
  const auto r = run_damprig({"reduce",
                              flat_file.string(),
                              "--calibration",
                              calibration,
                              "--beam",
                              beam,
                              "-o",
                              scratch("flat_results.h5").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 recordings, 0 decays (0 analysed)"), std::string::npos) << r.out;
  const auto plot = run_damprig({"plot",
                                 "decay",
                                 scratch("flat_results.h5").string(),
                                 "--decay",
                                 "flat_strain_decay1",
                                 "-o",
                                 scratch("flat_decay.svg").string()});
  EXPECT_EQ(plot.exit_code, 2);
  EXPECT_NE(plot.err.find("(no decay of it was analysed)"), std::string::npos) << plot.err;
}

TEST(CliReduce, MissingChannelAndMissingCalibrationAreClearErrors) {
  const auto r = run_damprig({"reduce",
                              data_path("campaign/recordings/B-4mm_01.40rps.h5"),
                              "-o",
                              scratch("x.h5").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no static calibration"), std::string::npos) << r.err;
  const auto missing = run_damprig({"reduce",
                                    scratch("nothing.h5").string(),
                                    "-o",
                                    scratch("y.h5").string(),
                                    "--calibration",
                                    data_path("campaign/calibration.csv")});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("nothing.h5: no such file"), std::string::npos) << missing.err;
}

TEST(CliPlot, ZonesPlotIsRenderedWithItsScriptAndData) {
  const auto results = scratch("plot_results.h5");
  ASSERT_EQ(run_damprig({"reduce", data_path("campaign/campaign.toml"), "-o", results.string()})
                .exit_code,
            0);
  const auto image = scratch("zones.svg");
  fs::remove(image);
  const auto r = run_damprig({"plot", "zones", results.string(), "-o", image.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(fs::file_size(image), 10000u);
  EXPECT_TRUE(fs::exists(scratch("zones.gp")));
  EXPECT_TRUE(fs::exists(scratch("zones.dat")));
  EXPECT_EQ(run_damprig({"plot", "zones", results.string(), "-o", scratch("zones.bmp").string()})
                .exit_code,
            2);
  // --beside: a second results file in the same panels (here the same campaign reduced again), its
  // blocks after the first set's in the data file and named in the legend; a missing one is
  // refused.
  const auto beside_image = scratch("beside.svg");
  auto b = run_damprig({"plot",
                        "zones",
                        results.string(),
                        "--beside",
                        results.string(),
                        "--beside-title",
                        "again",
                        "-o",
                        beside_image.string()});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  std::ifstream dat(scratch("beside.dat"));
  const std::string data((std::istreambuf_iterator<char>(dat)), std::istreambuf_iterator<char>());
  EXPECT_EQ(data.find("# again: container B"),
            data.rfind("# again: container B: "));  // one cycle block
  EXPECT_NE(data.find("# again: container B at release"), std::string::npos);
  EXPECT_LT(data.find("# container B at release"), data.find("# again: container B:"));
  std::ifstream svg(beside_image);
  const std::string picture((std::istreambuf_iterator<char>(svg)),
                            std::istreambuf_iterator<char>());
  EXPECT_NE(picture.find("again, 2 mm balls"), std::string::npos);
  // Titles and legends name the campaigns (the manifest's name, kept in RESULTS.h5), not files.
  EXPECT_NE(picture.find("virtual rig sample campaign, 4 mm balls"), std::string::npos);
  std::ifstream gp(scratch("beside.gp"));
  const std::string script((std::istreambuf_iterator<char>(gp)), std::istreambuf_iterator<char>());
  EXPECT_NE(script.find("title 'Damping zones: virtual rig sample campaign beside again'"),
            std::string::npos)
      << script.substr(0, 600);
  EXPECT_EQ(script.find("plot_results.h5"), std::string::npos);
  b = run_damprig({"plot",
                   "zones",
                   results.string(),
                   "--beside",
                   results.string(),
                   "-o",
                   beside_image.string()});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  std::ifstream gp2(scratch("beside.gp"));
  const std::string script2((std::istreambuf_iterator<char>(gp2)),
                            std::istreambuf_iterator<char>());
  EXPECT_NE(script2.find("Damping zones: virtual rig sample campaign beside virtual rig sample "
                         "campaign"),
            std::string::npos);
  fs::remove(scratch("missing.svg"));
  b = run_damprig({"plot",
                   "zones",
                   results.string(),
                   "--beside",
                   scratch("nowhere.h5").string(),
                   "-o",
                   scratch("missing.svg").string()});
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_FALSE(fs::exists(scratch("missing.svg")));

  const auto decay = scratch("decay.png");
  ASSERT_EQ(run_damprig({"plot",
                         "decay",
                         results.string(),
                         "--decay",
                         "B-4mm_00.50rps_decay1",
                         "-o",
                         decay.string()})
                .exit_code,
            0);
  EXPECT_GT(fs::file_size(decay), 10000u);
  const auto unknown =
      run_damprig({"plot", "decay", results.string(), "--decay", "nope", "-o", decay.string()});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("no decay 'nope' (analysed decays:"), std::string::npos);

  const auto system = scratch("plot_system.h5");
  ASSERT_EQ(
      run_damprig({"characterize", data_path("campaign/campaign.toml"), "-o", system.string()})
          .exit_code,
      0);
  const auto system_image = scratch("system.pdf");
  ASSERT_EQ(run_damprig({"plot", "system", system.string(), "-o", system_image.string()}).exit_code,
            0);
  EXPECT_GT(fs::file_size(system_image), 5000u);
}

TEST(CliCharacterize, EmptyContainerRunsGiveTheBeamModelsSouthwellCoefficient) {
  const auto r = run_damprig({"characterize",
                              data_path("campaign/campaign.toml"),
                              "-o",
                              scratch("system.h5").string(),
                              "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // The virtual rig takes f_n(Omega) from the beam model: the measured Southwell coefficient must
  // match the model's within 1 % and within a few of its own standard errors.
  const double s = j["southwell_coefficient"], model = j["model_southwell_coefficient"],
               se = j["southwell_standard_error"];
  EXPECT_NEAR(s, model, 0.01 * model);
  EXPECT_LT(std::abs(s - model), 5.0 * se + 1e-3);
  ASSERT_EQ(j["points"].size(), 9u);
  for (const auto& p : j["points"]) {
    EXPECT_NEAR(p["damping_ratio"].get<double>(), 0.004, 0.0004);  // the virtual structural damping
    const double m = p["equivalent_mass_kg"], k = p["equivalent_stiffness_n_m"],
                 f = p["natural_frequency_hz"];
    EXPECT_NEAR(std::sqrt(k / m) / (2.0 * 3.14159265358979), f, 1e-9 * f);
  }
}

TEST(CliImport, CsvExportImportsToTheSameDecaysAsTheRecording) {
  // Export a sample recording to CSV (time, strain, tacho), import it back, reduce both.
  const auto source = data_path("campaign/recordings/B-4mm_01.40rps.h5");
  const rig::Recording rec = rig::read_recording(source);
  const auto csv = scratch("daq_export.csv");
  {
    std::ofstream out(csv);
    out << "time_s;bridge_v;tacho_v\n";
    out.precision(10);
    const auto& strain = rec.channel("strain").samples;
    const auto& tacho = rec.channel("tacho").samples;
    for (std::size_t k = 0; k < strain.size(); ++k) {
      out << static_cast<double>(k) / rec.sample_rate_hz << ';' << strain[k] << ';' << tacho[k]
          << '\n';
    }
  }
  const auto imported = scratch("imported.h5");
  const auto r = run_damprig({"import",
                              csv.string(),
                              "-o",
                              imported.string(),
                              "--channel",
                              "strain=bridge_v",
                              "--channel",
                              "tacho=3",
                              "--set",
                              "radius_m=0.45",
                              "--set",
                              "container_id=B",
                              "--set",
                              "ball_diameter_m=0.004"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto reduce = [&](const std::string& file) {
    const auto result = run_damprig({"reduce",
                                     file,
                                     "-o",
                                     scratch("import_results.h5").string(),
                                     "--calibration",
                                     data_path("campaign/calibration.csv"),
                                     "--beam",
                                     data_path("campaign/beam.toml"),
                                     "--json"});
    EXPECT_EQ(result.exit_code, 0) << result.err;
    return nlohmann::json::parse(result.out)["decays"];
  };
  const auto direct = reduce(source);
  const auto via_csv = reduce(imported.string());
  ASSERT_EQ(direct.size(), via_csv.size());
  for (std::size_t i = 0; i < direct.size(); ++i) {
    // Ten significant digits in the CSV: the same numbers to 1e-6.
    EXPECT_NEAR(
        direct[i]["damping_ratio"].get<double>(), via_csv[i]["damping_ratio"].get<double>(), 1e-6);
  }
  const auto bad = run_damprig(
      {"import", csv.string(), "-o", scratch("bad.h5").string(), "--channel", "strain=missing"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("no column 'missing'"), std::string::npos) << bad.err;
  // --list names the columns and writes nothing; without it, -o and --channel are required.
  const auto listed = run_damprig({"import", "--list", csv.string()});
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  EXPECT_NE(
      listed.out.find(std::to_string(rec.channel("strain").samples.size()) + " rows of 3 columns"),
      std::string::npos)
      << listed.out;
  EXPECT_NE(listed.out.find("  2  bridge_v\n  3  tacho_v\n"), std::string::npos) << listed.out;
  const auto no_output = run_damprig({"import", csv.string(), "--channel", "strain=2"});
  EXPECT_EQ(no_output.exit_code, 1);
  EXPECT_NE(no_output.err.find("--output"), std::string::npos) << no_output.err;
}

// An accelerometer on a cantilever, exported in g: a 7.85 Hz first mode and a 50 Hz second mode
// whose acceleration is larger though its displacement is far smaller. Imported as an acceleration,
// `damprig decay` of the recording analyses it as one and finds the first mode (the dominant one of
// the displacement); the same numbers as a text column analysed as a displacement pick the second.
TEST(CliImport, AnAccelerometerRecordingIsAnalysedAsAnAcceleration) {
  const double fs = 2000.0;
  const auto csv = scratch("accelerometer.csv");
  {
    std::ofstream out(csv);
    out << "time_s,acc_g\n";
    out.precision(12);
    // A second's hold (no acceleration), then the release.
    for (int k = 0; k < 22000; ++k) {
      const double t = k < 2000 ? 0.0 : (k - 2000) / fs;
      const double w1 = 2.0 * std::numbers::pi * 7.85, w2 = 2.0 * std::numbers::pi * 50.0;
      // Displacements 1 mm and 0.2 mm: accelerations 2.4 and 19.7 m/s^2.
      const double a = -w1 * w1 * 1e-3 * std::exp(-0.009 * w1 * t) * std::cos(w1 * t) -
                       w2 * w2 * 2e-4 * std::exp(-0.004 * w2 * t) * std::cos(w2 * t);
      out << k / fs << ',' << (k < 2000 ? 0.0 : a) / 9.80665 << '\n';
    }
  }
  const auto rec = scratch("accelerometer.h5");
  auto r = run_damprig({"import",
                        csv.string(),
                        "-o",
                        rec.string(),
                        "--channel",
                        "acceleration=acc_g:g",
                        "--set",
                        "radius_m=0"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_damprig({"decay", rec.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["natural_frequency_hz"].get<double>(), 7.85, 0.02);
  EXPECT_EQ(j["provenance"]["parameters"]["quantity"], "acceleration");
  EXPECT_EQ(j["provenance"]["parameters"]["unit"], "m/s^2");
  // The text column, taken for a displacement by default, gives the 50 Hz mode.
  r = run_damprig({"decay", csv.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["natural_frequency_hz"].get<double>(), 50.0, 0.1);
  EXPECT_EQ(j["provenance"]["parameters"]["quantity"], "displacement");
  // damprig reduce takes the recording as it is (no bridge, no calibration): the decay's per-cycle
  // amplitudes as the tip's displacement, 1 mm at the release.
  r = run_damprig(
      {"reduce", rec.string(), "-o", scratch("accelerometer_results.h5").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  ASSERT_EQ(j["decays"].size(), 1u);
  EXPECT_TRUE(j["decays"][0]["accepted"].get<bool>()) << j["decays"][0].dump();
  EXPECT_NEAR(j["decays"][0]["natural_frequency_hz"].get<double>(), 7.85, 0.02);
  // Gamma at the release from the displacement amplitude: 1 mm (2 pi 7.85 Hz)^2 / g0 = 0.248.
  // (The first cycle's amplitude, a period after the release: within 10 %.)
  EXPECT_NEAR(j["decays"][0]["release_gamma"].get<double>(), 0.248, 0.025);
  // A channel the recording does not hold is named with those it does.
  r = run_damprig({"decay", rec.string(), "--channel", "strain"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("acceleration"), std::string::npos) << r.err;
}

// -o (or --curves) naming an input file: refused with exit 1 before any work, the input unchanged.
// Each command gets its own copy of a sample input.
TEST(CliOutputs, OutputNamingAnInputIsRefusedAndTheInputIsUntouched) {
  const auto copy = [](const std::string& relative, const std::string& name) {
    const auto to = scratch(name);
    fs::copy_file(data_path(relative), to, fs::copy_options::overwrite_existing);
    return to;
  };
  const auto signal = copy("decays/release_15hz.csv", "guard_signal.csv");
  const auto calibration = copy("campaign/calibration.csv", "guard_calibration.csv");
  const auto recording = copy("campaign/recordings/B-empty_01.00rps.h5", "guard_recording.h5");
  const auto dem_case = copy("dem/B_3mm.toml", "guard_case.toml");
  const std::vector<std::pair<fs::path, std::vector<std::string>>> cases = {
      {signal, {"hilbert", signal.string(), "-o", signal.string()}},
      {signal, {"hvd", signal.string(), "--components", "1", "-o", signal.string()}},
      {signal, {"decay", signal.string(), "--curves", signal.string()}},
      {calibration, {"calibrate", "static", calibration.string(), "-o", calibration.string()}},
      {signal,
       {"import",
        signal.string(),
        "-o",
        signal.string(),
        "--channel",
        "strain=x",
        "--sample-rate-hz",
        "1000"}},
      {recording, {"reduce", recording.string(), "-o", recording.string()}},
      // The same file by another name.
      {recording,
       {"reduce",
        recording.string(),
        "-o",
        (recording.parent_path() / "." / recording.filename()).string()}},
      {dem_case, {"dem", "run", dem_case.string(), "-o", dem_case.string()}},
  };
  for (const auto& [input, arguments] : cases) {
    const std::string before = damprig::sha256_file(input);
    const auto r = run_damprig(arguments);
    EXPECT_EQ(r.exit_code, 1) << arguments[0] << ": " << r.err;
    EXPECT_NE(r.err.find("is the input file"), std::string::npos) << arguments[0] << ": " << r.err;
    EXPECT_EQ(damprig::sha256_file(input), before) << arguments[0];
  }
}

// A reduce that fails (exit 2: its only recording is not HDF5) leaves an existing RESULTS.h5 as it
// was, not replaced by a file of 0 decays.
TEST(CliOutputs, FailedReduceLeavesTheExistingResultsUntouched) {
  const auto results = scratch("kept_results.h5");
  std::ofstream(results) << "previous results";
  const auto bad = scratch("not_hdf5.h5");
  std::ofstream(bad) << "this is text, not HDF5\n";
  const auto r = run_damprig({"reduce", bad.string(), "-o", results.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("not_hdf5.h5"), std::string::npos) << r.err;
  std::ifstream in(results);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "previous results");
}

// A recording written from Python by h5py with its defaults (variable-length UTF-8 string
// attributes): a 0.5 s hold at 3 mm, then
// x = 3 mm e^{-0.5 t} cos(2 pi 8 t). The reduction must find 8 Hz and zeta = 0.5 / (2 pi 8).
TEST(CliInterop, RecordingWrittenByH5pyIsReduced) {
  if (std::system("/usr/bin/python3 -c 'import h5py' 2>/dev/null") != 0)
    GTEST_SKIP() << "python3-h5py is not installed";
  const auto script = scratch("write_recording.py");
  const auto recording = scratch("h5py_recording.h5");
  std::ofstream(script) << R"(import sys, h5py, numpy as np
with h5py.File(sys.argv[1], 'w') as f:
    f.attrs['format'] = 'damprig-recording'
    f.attrs['format_version'] = 1.0
    f.attrs['sample_rate_hz'] = 5000.0
    f.attrs['start_time'] = '2026-12-15T10:00:00Z'
    t = np.arange(20000) / 5000.0
    x = np.where(t < 0.5, 0.003, 0.003 * np.exp(-0.5 * (t - 0.5)) * np.cos(2 * np.pi * 8 * (t - 0.5)))
    d = f.create_dataset('channels/tip_displacement', data=x)
    d.attrs['unit'] = 'm'
    d.attrs['quantity'] = 'tip_displacement'
    m = f.create_group('metadata')
    m.attrs['radius_m'] = 0.45
    m.attrs['container_id'] = 'B'
    m.attrs['ball_diameter_m'] = 0.0
)";
  ASSERT_EQ(std::system(("/usr/bin/python3 " + script.string() + " " + recording.string()).c_str()),
            0);
  const auto r = run_damprig(
      {"reduce", recording.string(), "-o", scratch("h5py_results.h5").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto decays = nlohmann::json::parse(r.out)["decays"];
  ASSERT_EQ(decays.size(), 1u);
  const double fd = 8.0, sigma = 0.5,
               fn = std::hypot(2.0 * 3.14159265358979 * fd, sigma) / (2.0 * 3.14159265358979);
  EXPECT_NEAR(decays[0]["natural_frequency_hz"].get<double>(), fn, 1e-4 * fn);
  EXPECT_NEAR(decays[0]["damping_ratio"].get<double>(),
              sigma / (2.0 * 3.14159265358979 * fn),
              1e-3 * sigma / (2.0 * 3.14159265358979 * fn));
  EXPECT_NEAR(decays[0]["start_time_s"].get<double>(), 0.5, 0.1 / fd);
}

// A campaign listing one recording twice (it was processed, then the results were lost in an
// HDF5 dump), a campaign or beam file with a mistyped key: refused up front, naming file and key.
TEST(CliInputs, DuplicateRecordingsAndUnknownKeysAreRefusedUpFront) {
  const auto dir = scratch("dup_campaign");
  fs::create_directories(dir);
  const std::string recording = data_path("campaign/recordings/B-empty_01.00rps.h5");
  std::ofstream(dir / "campaign.toml") << "[[recording]]\nfile = '" << recording
                                       << "'\n[[recording]]\nfile = '" << recording << "'\n";
  auto r = run_damprig(
      {"reduce", (dir / "campaign.toml").string(), "-o", (dir / "results.h5").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("campaign.toml:3: recording B-empty_01.00rps.h5 is listed twice"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "results.h5"));
  std::ofstream(dir / "campaign.toml")
      << "calibraton = 'cal.json'\n[[recording]]\nfile = '" << recording << "'\n";
  r = run_damprig(
      {"reduce", (dir / "campaign.toml").string(), "-o", (dir / "results.h5").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("campaign.toml:1: unknown key 'calibraton' (did you mean 'calibration'?"),
            std::string::npos)
      << r.err;
  std::ofstream(dir / "beam.toml")
      << "length_m = 0.4\nhub_radius_m = 0.05\nbending_stiffness_n_m2 = 3.5\n"
         "mass_per_length_kg_m = 0.39\ntip_mass_kg = 0.04\ngauge_positon_m = 0.02\n";
  r = run_damprig({"beam", (dir / "beam.toml").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(
      r.err.find("beam.toml:6: unknown key 'gauge_positon_m' (did you mean 'gauge_position_m'?"),
      std::string::npos)
      << r.err;
}

// characterize with a missing recording (exit 3 with nothing on stderr before) or a single rotation
// speed (exit 3 without a reason): exit 2 naming the file, or 3 with the reason; SYSTEM.h5
// untouched.
TEST(CliCharacterize, MissingRecordingOrOneSpeedSaysWhyAndLeavesTheSystemFileUntouched) {
  const auto dir = scratch("char_campaign");
  fs::create_directories(dir);
  const auto system = dir / "system.h5";
  std::ofstream(system) << "previous system";
  const std::string head = "calibration = '" + data_path("campaign/calibration.csv") +
                           "'\nbeam = '" + data_path("campaign/beam.toml") + "'\n";
  std::ofstream(dir / "campaign.toml")
      << head << "[[recording]]\nfile = '" << data_path("campaign/recordings/B-empty_01.00rps.h5")
      << "'\n[[recording]]\nfile = 'B-2mm_missing.h5'\n";
  auto r = run_damprig({"characterize", (dir / "campaign.toml").string(), "-o", system.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("recording(s) not found: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("B-2mm_missing.h5"), std::string::npos) << r.err;
  std::ofstream(dir / "campaign.toml")
      << head << "[[recording]]\nfile = '" << data_path("campaign/recordings/B-empty_01.00rps.h5")
      << "'\n";
  r = run_damprig({"characterize", (dir / "campaign.toml").string(), "-o", system.string()});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("fewer than three rotation speeds"), std::string::npos) << r.err;
  std::ifstream in(system);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()),
            "previous system");
}

TEST(CliReport, BadInputIsRefusedBeforeAnythingIsWrittenAndAFolderOfInputsIsKept) {
  const fs::path dir = scratch("report_of_nothing");
  fs::remove_all(dir);
  const auto missing =
      run_damprig({"report", scratch("no_such_results.h5").string(), "-o", dir.string()});
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
  EXPECT_NE(missing.err.find("no_such_results.h5"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(dir));
  // A file that is no results file: named, nothing written.
  const fs::path text = scratch("not_results.h5");
  std::ofstream(text) << "text";
  const auto wrong = run_damprig({"report", text.string(), "-o", dir.string()});
  EXPECT_EQ(wrong.exit_code, 2) << wrong.err;
  EXPECT_NE(wrong.err.find("not_results.h5"), std::string::npos) << wrong.err;
  EXPECT_FALSE(fs::exists(dir));
  // -o naming the folder that holds the inputs: refused, the folder as it was.
  const fs::path inputs = scratch("inputs");
  fs::remove_all(inputs);
  fs::create_directories(inputs);
  const auto results = inputs / "results.h5";
  ASSERT_EQ(run_damprig({"reduce", data_path("campaign/campaign.toml"), "-o", results.string()})
                .exit_code,
            0);
  const std::string before = damprig::sha256_file(results);
  const auto into = run_damprig({"report", results.string(), "-o", inputs.string()});
  EXPECT_EQ(into.exit_code, 2) << into.err;
  EXPECT_NE(into.err.find("is not a previous report"), std::string::npos) << into.err;
  EXPECT_EQ(damprig::sha256_file(results), before);
  EXPECT_FALSE(fs::exists(inputs / "index.html"));
  // The same results into a folder of their own: written, and written again over itself.
  const fs::path report = scratch("report");
  fs::remove_all(report);
  for (int k = 0; k < 2; ++k) {
    const auto ok = run_damprig({"report", results.string(), "-o", report.string()});
    ASSERT_EQ(ok.exit_code, 0) << ok.err;
    EXPECT_NE(ok.out.find("index.html"), std::string::npos) << ok.out;
  }
  EXPECT_TRUE(fs::is_regular_file(report / "summary.json"));
}

}  // namespace
}  // namespace damprig::testing

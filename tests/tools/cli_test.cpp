// Runs the real damprig binary on the bundled data and on bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "support/process.hpp"
#include "support/synthetic_signals.hpp"

namespace damprig::testing {
namespace {

namespace fs = std::filesystem;

nlohmann::json truth() {
  std::ifstream in(data_path("decays/truth.json"));
  return nlohmann::json::parse(in);
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

fs::path scratch(const std::string& name) { return scratch_path("damprig_cli_test", name); }

// Provenance names the code a result came from: the commit the sources were at when the binary
// was built, marked dirty when tracked files differed, as git itself tells it (a commit taken at
// configure time would be stale after the next commit and an incremental build).
TEST(CliVersion, NamesTheCommitTheBinaryWasBuiltFrom) {
  const fs::path source = fs::path(DAMPRIG_DATA_DIR).parent_path();
  ProcessResult head, changes;
  try {
    head = run_program({"git", "-C", source.string(), "rev-parse", "HEAD"});
    changes = run_program(
        {"git", "-C", source.string(), "status", "--porcelain", "--untracked-files=no"});
  } catch (const std::runtime_error&) {
    GTEST_SKIP() << "git is not installed";
  }
  std::string expected = "unknown";
  if (head.exit_code == 0 && changes.exit_code == 0) {
    expected = head.out.substr(0, head.out.find('\n')) + (changes.out.empty() ? "" : "-dirty");
  }
  const auto version = run_damprig({"--version"});
  ASSERT_EQ(version.exit_code, 0) << version.err;
  EXPECT_NE(version.out.find("(commit " + expected + ")"), std::string::npos) << version.out;
}

TEST(CliDecay, ReleaseRecordGivesTheTrueDampingAndFrequency) {
  const auto t = truth()["release_15hz.csv"];
  const auto result = run_damprig(
      {"decay", data_path("decays/release_15hz.csv"), "--rotation-speed-rev-s", "5", "--json"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto j = nlohmann::json::parse(result.out);
  EXPECT_EQ(j["status"], "ok");
  const double zeta = t["damping_ratio"], fn = t["natural_frequency_hz"];
  // 2 % as in the library tests; the generator's truth, not damprig's.
  EXPECT_LT(relative_error(j["damping_ratio"].get<double>(), zeta), 0.02);
  EXPECT_LT(relative_error(j["damping_ratio_logdec"].get<double>(), zeta), 0.02);
  EXPECT_LT(relative_error(j["damping_ratio_freevib"].get<double>(), zeta), 0.02);
  EXPECT_LT(relative_error(j["natural_frequency_hz"].get<double>(), fn), 1e-3);
  EXPECT_NEAR(j["start_time_s"].get<double>(), t["release_time_s"].get<double>(), 1.5 / fn);
  EXPECT_GT(j["cycles"].get<int>(), 20);
  EXPECT_GT(j["end_time_s"].get<double>(), j["start_time_s"].get<double>());
  EXPECT_EQ(j["provenance"]["inputs"][0]["sha256"].get<std::string>().size(), 64u);
}

TEST(CliDecay, CurvesFollowTheAmplitudeDependentDampingLaw) {
  const auto t = truth()["amplitude_dependent.csv"];
  const auto curves = scratch("curves.csv");
  fs::remove(curves);
  const auto result = run_damprig(
      {"decay", data_path("decays/amplitude_dependent.csv"), "--curves", curves.string()});
  ASSERT_TRUE(result.exit_code == 0 || result.exit_code == 3) << result.err;
  ASSERT_TRUE(fs::exists(curves)) << result.out;
  std::istringstream lines(read_text(curves));
  std::string line;
  std::size_t rows = 0, checked = 0;
  double previous_t = -1.0;
  const double zeta_v = t["viscous_damping_ratio"], f_over_k = t["friction_displacement_m"];
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;
    double time = 0, a = 0, f = 0, zeta = 0;
    std::size_t cycle = 0;
    char comma = 0;
    std::istringstream row(line);
    row >> time >> comma >> cycle >> comma >> a >> comma >> f >> comma >> zeta;
    EXPECT_EQ(cycle, rows);  // every cycle from the release on, none skipped
    EXPECT_GT(time, previous_t);
    previous_t = time;
    ++rows;
    // Where the friction takes less than 5 % of the amplitude per cycle (A > 4 F/k / 0.05
    // = 3.2e-4), the equivalent-linear law holds; below, a cycle's average of 1/A is no longer
    // 1/(its mean A).
    if (a > 3.2e-4 && a < 1.5e-3) {
      const double expected = zeta_v + 2.0 * f_over_k / (3.14159265358979 * a);
      EXPECT_NEAR(zeta, expected, 0.05 * expected) << "A = " << a;
      ++checked;
    }
  }
  EXPECT_GT(rows, 20u);
  EXPECT_GT(checked, 20u);
}

TEST(CliDecay, HumanSummaryByDefault) {
  const auto result = run_damprig({"decay", data_path("decays/release_15hz.csv")});
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("damping ratio"), std::string::npos);
}

TEST(CliHilbert, WritesTheDocumentedColumns) {
  const auto out = scratch("hilbert.csv");
  const auto result =
      run_damprig({"hilbert", data_path("decays/two_modes.csv"), "-o", out.string()});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto text = read_text(out);
  EXPECT_NE(text.find("\nt,x,hilbert,amplitude,phase_rad,frequency_hz\n"), std::string::npos);
  EXPECT_NE(text.find("# input "), std::string::npos);
  // One row per sample plus the header.
  std::size_t rows = 0;
  for (char c : text) rows += c == '\n';
  EXPECT_GE(rows, 10001u);
}

TEST(CliHvd, JsonListsTheTwoModesLargestFirst) {
  const auto result =
      run_damprig({"hvd", data_path("decays/two_modes.csv"), "--components", "2", "--json"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto j = nlohmann::json::parse(result.out);
  ASSERT_EQ(j["components"].size(), 2u);
  EXPECT_NEAR(j["components"][0]["mean_frequency_hz"].get<double>(), 10.0, 0.05);
  EXPECT_NEAR(j["components"][1]["mean_frequency_hz"].get<double>(), 23.0, 0.12);
  EXPECT_GT(j["components"][0]["energy_fraction"].get<double>(),
            j["components"][1]["energy_fraction"].get<double>());
}

TEST(CliHvd, CsvHasResidualAndComponentColumns) {
  const auto out = scratch("hvd.csv");
  const auto result = run_damprig(
      {"hvd", data_path("decays/two_modes.csv"), "--components", "2", "-o", out.string()});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(
      read_text(out).find("\nt,residual,c1,amplitude1,frequency_hz1,c2,amplitude2,frequency_hz2\n"),
      std::string::npos);
}

// An accelerometer's offset (0.45 m/s^2 under a 10 Hz decay of 1 m/s^2) is taken out before the
// decomposition and reported: the first component is the vibration, not the offset. A record too
// short for the components asked for is refused.
TEST(CliHvd, TheOffsetIsTakenOutAndAShortRecordHasNoComponent) {
  const auto csv = scratch("offset.csv");
  {
    std::ofstream out(csv);
    out << "t,a\n";
    for (int k = 0; k < 4000; ++k) {
      const double t = k / 1000.0;
      out << t << ',' << 0.45 + std::exp(-0.3 * t) * std::cos(2.0 * 3.141592653589793 * 10.0 * t)
          << '\n';
    }
  }
  auto r = run_damprig({"hvd", csv.string(), "--components", "1", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["offset"].get<double>(), 0.45, 0.01);
  EXPECT_NEAR(j["components"][0]["mean_frequency_hz"].get<double>(), 10.0, 0.05);
  const auto tiny = scratch("tiny.csv");
  {
    std::ofstream out(tiny);
    out << "t,a\n";
    for (int k = 0; k < 16; ++k) out << k / 1000.0 << ',' << std::cos(0.7 * k) << '\n';
  }
  r = run_damprig({"hvd", tiny.string(), "--components", "64"});
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("16 samples are too few for 64 components"), std::string::npos) << r.err;
}

// Timestamps in microseconds with a logger's jitter (3 % of the step): read with --time-unit us,
// resampled to the mean rate, said so; a decay analysed at the right frequency.
TEST(CliDecay, JitteredMicrosecondTimestampsAreResampled) {
  const auto csv = scratch("jitter_us.csv");
  {
    std::ofstream out(csv);
    out << "time_us,acc\n";
    for (int k = 0; k < 4000; ++k) {
      const double t_us = 2000.0 * k + (k % 3 == 1 ? 60.0 : 0.0);
      const double t = t_us * 1e-6;
      out << t_us << ',' << std::exp(-0.2 * t) * std::cos(2.0 * 3.141592653589793 * 8.0 * t)
          << '\n';
    }
  }
  auto r = run_damprig({"decay", csv.string(), "--json"});
  EXPECT_EQ(r.exit_code, 2) << r.err;  // as seconds, the steps are 2000 s apart and uneven
  r = run_damprig({"decay", csv.string(), "--time-unit", "us", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("resampled to"), std::string::npos) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["natural_frequency_hz"].get<double>(), 8.0, 0.05);
}

// Messages that say what is wrong: a word that names no command, a binary or empty file where a
// TOML configuration is expected, an output that is a folder.
TEST(CliBadInput, MessagesNameWhatIsWrong) {
  auto r = run_damprig({"frobnicate"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no command 'frobnicate' (commands: "), std::string::npos) << r.err;
  r = run_damprig({"dem",
                   "run",
                   data_path("campaign/recordings/B-empty_00.00rps.h5"),
                   "-o",
                   scratch("x.h5").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("an HDF5 file (a recording or a result), not a TOML"), std::string::npos)
      << r.err;
  const auto empty = scratch("empty_case.toml");
  std::ofstream(empty).flush();
  r = run_damprig({"dem", "run", empty.string(), "-o", scratch("x.h5").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("empty_case.toml: the file is empty"), std::string::npos) << r.err;
  const auto folder = scratch("a_folder");
  fs::create_directories(folder);
  r = run_damprig(
      {"calibrate", "static", data_path("campaign/calibration.csv"), "-o", folder.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is a folder"), std::string::npos) << r.err;
}

// A record of six plucks of an 8 Hz beam by a sensor that saturates at 80 % of each pluck's first
// crest: every pluck is found and analysed, the clipped crests are counted and their cycles left
// out, and --start-s / --end-s analyse one pluck alone.
TEST(CliDecay, EveryPluckIsFoundAndClippedCyclesAreLeftOut) {
  const double fs = 1000.0, f = 8.0, zeta = 0.02, w = 2.0 * 3.141592653589793 * f;
  const auto csv = scratch("plucks.csv");
  {
    std::vector<double> x(25000, 0.0);
    for (int p = 0; p < 6; ++p) {
      const int at = 1000 + 4000 * p;
      for (std::size_t k = static_cast<std::size_t>(at); k < x.size(); ++k) {
        const double t = static_cast<double>(k - static_cast<std::size_t>(at)) / fs;
        x[k] += std::exp(-zeta * w * t) * std::sin(w * std::sqrt(1.0 - zeta * zeta) * t);
      }
    }
    std::ofstream out(csv);
    out << "t,a\n";
    out.precision(10);
    for (std::size_t k = 0; k < x.size(); ++k)
      out << static_cast<double>(k) / fs << ',' << std::clamp(x[k], -0.8, 0.8) << '\n';
  }
  auto r = run_damprig({"decay", csv.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["clipped_samples"].get<int>(), 0);
  EXPECT_GT(j["clipped_cycles"].get<int>(), 0);
  ASSERT_TRUE(j.contains("decays"));
  int analysed = 0;
  for (const auto& d : j["decays"]) {
    if (d["accepted"].get<bool>() && d["status"] == "ok") {
      ++analysed;
      EXPECT_NEAR(d["natural_frequency_hz"].get<double>(), f, 0.05) << d.dump();
    }
  }
  EXPECT_EQ(analysed, 6) << j["decays"].dump();
  // The third pluck alone.
  r = run_damprig({"decay", csv.string(), "--start-s", "8.5", "--end-s", "12.5", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["start_time_s"].get<double>(), 9.0, 1.0 / f);  // the third pluck, within a period
  EXPECT_FALSE(j.contains("decays"));
  r = run_damprig({"decay", csv.string(), "--start-s", "30"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
}

// A ring-down of 9500 cycles (440 Hz, zeta 5e-5) in noise: its tail wavers about the
// segmentation's threshold for the last seconds, and the record still holds one decay, analysed
// from its release to its end, with per-cycle curves.
TEST(CliDecay, ASlowRingDownInNoiseIsOneDecayWithItsCurves) {
  const double fs = 10000.0, f = 440.0, zeta = 5e-5, w = 2.0 * 3.141592653589793 * f;
  const auto csv = scratch("ring_down.csv");
  const auto curves = scratch("ring_down_curves.csv");
  {
    std::vector<double> x(220000, 0.0);
    for (std::size_t k = 5000; k < x.size(); ++k) {
      const double t = static_cast<double>(k - 5000) / fs;
      x[k] = 0.02 * std::exp(-zeta * w * t) * std::sin(w * t);
    }
    testing::add_white_noise(x, 5e-4, 3);
    std::ofstream out(csv);
    out << "t,x\n";
    out.precision(8);
    for (std::size_t k = 0; k < x.size(); ++k)
      out << static_cast<double>(k) / fs << ',' << x[k] << '\n';
  }
  const auto r = run_damprig({"decay", csv.string(), "--json", "--curves", curves.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j.contains("decays")) << j["decays"].dump();
  EXPECT_NEAR(j["damping_ratio"].get<double>(), zeta, 0.02 * zeta);
  EXPECT_NEAR(j["start_time_s"].get<double>(), 0.5, 1.0 / f);
  std::ifstream in(curves);
  std::size_t rows = 0;
  for (std::string line; std::getline(in, line);) rows += !line.empty() && line[0] != '#';
  EXPECT_GT(rows, 5000u);  // a header and a row per cycle above the noise
}

struct BadInput {
  std::string name;
  std::string content;
  std::string expected_message;
};

TEST(CliBadInput, ExitsTwoWithTheFileAndTheProblem) {
  // 40 rows at 1 kHz; row 5 (file line 7) can be replaced.
  const auto table = [](const std::string& row5) {
    std::string text = "t,x\n";
    for (int k = 0; k < 40; ++k) {
      text += (k == 5 && !row5.empty())
                  ? row5
                  : std::to_string(k * 0.001) + "," + std::to_string(std::sin(k));
      text += "\n";
    }
    return text;
  };
  const std::string good = table("");
  const std::string uneven = table("0.005500,0.1");
  const std::string nan = table("0.005000,NaN");
  const std::string backwards = table("0.003000,0.1");
  const std::vector<BadInput> cases{
      {"uneven.csv", uneven, "uneven.csv:7: uneven sampling"},
      {"nan.csv", nan, "nan.csv:7: column 'x' holds a non-finite"},
      {"backwards.csv", backwards, "backwards.csv:7: time"},
      {"short.csv", "t,x\n0,1\n0.1,2\n", "short.csv: 2 samples; at least 16"},
  };
  for (const auto& c : cases) {
    const auto path = scratch(c.name);
    std::ofstream(path) << c.content;
    for (const std::string command : {"hilbert", "decay"}) {
      const auto result = run_damprig({command, path.string()});
      EXPECT_EQ(result.exit_code, 2) << c.name << " " << command;
      EXPECT_NE(result.err.find(c.expected_message), std::string::npos) << result.err;
      EXPECT_TRUE(result.out.empty()) << "no partial output on stdout";
    }
  }
  const auto path = scratch("columns.csv");
  std::ofstream(path) << good;
  const auto missing_column = run_damprig({"decay", path.string(), "--column", "strain"});
  EXPECT_EQ(missing_column.exit_code, 2);
  EXPECT_NE(missing_column.err.find("no column 'strain'"), std::string::npos);
  const auto missing_file =
      run_damprig({"hvd", scratch("absent.csv").string(), "--components", "1"});
  EXPECT_EQ(missing_file.exit_code, 2);
  EXPECT_NE(missing_file.err.find("absent.csv: cannot open the file (no such file)"),
            std::string::npos);
}

// A folder given where a file is expected (say `reduce data/campaign` for its campaign.toml): a
// folder opens as an empty stream, and each reader described it in its own terms ("no data rows",
// "key 'length_m' is missing", "no [[recording]] entries", "read error while checksumming").
TEST(CliBadInput, AFolderWhereAFileIsExpectedIsNamedAsAFolder) {
  const auto folder = scratch("a_folder");
  fs::create_directories(folder);
  const std::string f = folder.string();
  const auto out = scratch("never.h5").string();
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"decay", f},
           {"hilbert", f},
           {"calibrate", "static", f, "-o", scratch("never.json").string()},
           {"beam", f},
           {"reduce", f, "-o", out},
           {"characterize", f, "-o", out},
           {"plot", "zones", f, "-o", scratch("never.svg").string()},
           {"dem", "run", f, "-o", out},
           {"dem", "fit", f, "-o", out}}) {
    const auto result = run_damprig(args);
    EXPECT_EQ(result.exit_code, 2) << args[0] << " " << args[1] << ": " << result.err;
    EXPECT_NE(result.err.find(f + ": is a folder, not a file"), std::string::npos)
        << args[0] << ": " << result.err;
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliBadInput, NoOutputFileIsLeftWhenTheInputIsBad) {
  const auto out = scratch("never.csv");
  fs::remove(out);
  const auto result = run_damprig({"hilbert", scratch("absent.csv").string(), "-o", out.string()});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliUsage, BadUsageExitsOne) {
  EXPECT_EQ(run_damprig({}).exit_code, 1);
  EXPECT_EQ(run_damprig({"hvd", data_path("decays/two_modes.csv")}).exit_code,
            1);  // --components missing
  EXPECT_EQ(run_damprig({"decay", data_path("decays/two_modes.csv"), "--noise-floor-factor", "-3"})
                .exit_code,
            1);
  EXPECT_EQ(run_damprig({"decay", "--help"}).exit_code, 0);
}

// Number options must be finite and in range: NaN passed CLI11's own checks (a NaN speed reached
// the beam model's eigenproblem, a NaN window an internal check), and a negative value was told
// it lay outside a range printed up to 1.8e308 in full.
TEST(CliUsage, NumberOptionsMustBeFiniteAndInRangeAndSaySo) {
  const std::string signal = data_path("decays/two_modes.csv");
  const std::string beam = data_path("campaign/beam.toml");
  struct Case {
    std::vector<std::string> args;
    std::string expected;
  };
  const std::vector<Case> cases{
      {{"decay", signal, "--rotation-speed-rev-s", "nan"},
       "'nan' must be a finite number at least 0 rev/s"},
      {{"decay", signal, "--rotation-speed-rev-s", "-2"},
       "'-2' must be a finite number at least 0 rev/s"},
      {{"decay", signal, "--window-cycles", "nan"},
       "'nan' must be a finite number from 0.5 to 10 periods"},
      {{"decay", signal, "--max-frequency-hz", "inf"},
       "'inf' must be a finite number at least 0 Hz"},
      {{"decay", signal, "--sample-rate-hz", "0"}, "'0' must be a finite number above 0 Hz"},
      {{"hvd", signal, "--components", "1", "--cutoff-hz", "-5"},
       "'-5' must be a finite number above 0 Hz"},
      {{"beam", beam, "--rotation-speed-rev-s", "nan"},
       "'nan' must be a finite number at least 0 rev/s"},
      {{"beam", beam, "--rotation-speed-rev-s", "fast"}, "'fast' is not a number"},
  };
  for (const Case& c : cases) {
    const auto r = run_damprig(c.args);
    EXPECT_EQ(r.exit_code, 1) << c.args[0] << " " << c.args[2] << ": " << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("179769"), std::string::npos) << r.err;
  }
  // A cut-off the file's sample rate cannot hold (0.45 fs at most) names the file and the rate.
  const auto high = run_damprig({"hvd", signal, "--components", "1", "--cutoff-hz", "1e9"});
  EXPECT_EQ(high.exit_code, 2) << high.err;
  EXPECT_NE(
      high.err.find(
          "two_modes.csv: --cutoff-hz 1000000000 Hz lies above 0.45 of the file's sample rate"),
      std::string::npos)
      << high.err;
  // In range, a leading '+' included, the analysis runs.
  EXPECT_EQ(run_damprig({"beam", beam, "--rotation-speed-rev-s", "+2"}).exit_code, 0);
}

TEST(CliDecay, NoDecayExitsThree) {
  const auto path = scratch("noise.csv");
  std::vector<double> noise(4000, 0.0);
  add_white_noise(noise, 1.0, 8);
  std::ofstream out(path);
  out << "t,x\n";
  for (std::size_t k = 0; k < noise.size(); ++k)
    out << static_cast<double>(k) * 0.001 << "," << noise[k] << "\n";
  out.close();
  const auto result = run_damprig({"decay", path.string(), "--json"});
  EXPECT_EQ(result.exit_code, 3);
  EXPECT_EQ(nlohmann::json::parse(result.out)["status"], "no_decay_found");
}

// data/decays/two_modes.csv: 10 Hz with 11 times the power of a 23 Hz mode (truth.json). The
// dominant mode is analysed (the most prominent peak picked 23 Hz); a band names the other.
TEST(CliDecay, TwoModesGiveTheDominantOneOrTheOneInTheBand) {
  const auto t = truth()["two_modes.csv"];
  auto r = run_damprig({"decay", data_path("decays/two_modes.csv"), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["natural_frequency_hz"].get<double>(),
              t["modes_hz"][0].get<double>(),
              0.01);
  r = run_damprig({"decay",
                   data_path("decays/two_modes.csv"),
                   "--json",
                   "--min-frequency-hz",
                   "15",
                   "--max-frequency-hz",
                   "40"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["natural_frequency_hz"].get<double>(),
              t["modes_hz"][1].get<double>(),
              0.02);
}

}  // namespace
}  // namespace damprig::testing

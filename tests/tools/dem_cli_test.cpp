// damprig dem run on a small case, and damprig reduce on its output (the recording format).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/hdf5_peek.hpp"
#include "support/process.hpp"

namespace damprig::testing {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) { return scratch_path("damprig_dem_cli_test", name); }

// An empty container on the SDOF beam with one ball that never moves relative to it (no rotation,
// gravity presses it on the cap, Gamma = 0.5 < 1): the decay is the beam's own.
const char* kCase = R"(
[particles]
count = 1
diameter_m = 0.003
[cavity]
diameter_m = 0.012
depth_m = 0.016
axis = "vibration"
radius_m = 0.45
[frame]
rotation_speed_rev_s = 0.0
[beam]
motion = "sdof"
equivalent_mass_kg = 0.0943
natural_frequency_hz = 20.0
damping_ratio = 0.01
[procedure]
settle_max_s = 0.05
release_displacement_m = 0.0003
ramp_s = 0.01
hold_max_s = 0.1
decay_s = 1.2
output_interval_s = 2e-4
)";

TEST(CliDem, RunWritesARecordingThatReduceAnalyses) {
  const auto case_file = scratch("case.toml");
  std::ofstream(case_file) << kCase;
  const auto run = scratch("run.h5");
  const auto r = run_damprig({"dem", "run", case_file.string(), "-o", run.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"steps",
                          "time_step_s",
                          "particle_steps_per_second",
                          "energy_balance_error",
                          "wall_time_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_LT(j["energy_balance_error"].get<double>(), 1e-3);

  const auto reduced =
      run_damprig({"reduce", run.string(), "-o", scratch("results.h5").string(), "--json"});
  ASSERT_EQ(reduced.exit_code, 0) << reduced.err;
  const auto decays = nlohmann::json::parse(reduced.out)["decays"];
  ASSERT_EQ(decays.size(), 1u);
  // The ball (0.11 g on 94.3 g) moves with the container: f = 20 Hz sqrt(m_e / (m_e + m_b)), and
  // the damping is the beam's 0.01 (the ball dissipates nothing while it stays on the cap).
  const double m_e = 0.0943, m_b = 7850.0 * 4.0 / 3.0 * 3.14159265358979 * std::pow(1.5e-3, 3);
  EXPECT_NEAR(
      decays[0]["natural_frequency_hz"].get<double>(), 20.0 * std::sqrt(m_e / (m_e + m_b)), 0.01);
  EXPECT_NEAR(decays[0]["damping_ratio"].get<double>(), 0.01 * std::sqrt(m_e / (m_e + m_b)), 5e-4);
}

TEST(CliDem, WithoutEnergyBooksTheRunGivesTheSameDecayAndNoBalance) {
  // energy_books = false (a calibration's runs): the same tip motion to the bit, so the same
  // reduced decay; no contact dissipation channel, no balance in the file, null in the JSON.
  std::string text = kCase;
  text += "energy_books = false\n";
  const auto with = scratch("books_on.h5"), without = scratch("books_off.h5");
  std::ofstream(scratch("books_on.toml")) << kCase;
  std::ofstream(scratch("books_off.toml")) << text;
  ASSERT_EQ(
      run_damprig({"dem", "run", scratch("books_on.toml").string(), "-o", with.string()}).exit_code,
      0);
  const auto r = run_damprig(
      {"dem", "run", scratch("books_off.toml").string(), "-o", without.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["energy_balance_error"].is_null()) << r.out;
  std::vector<hsize_t> shape;
  EXPECT_EQ(read_dataset(without, "/channels/tip_displacement", shape),
            read_dataset(with, "/channels/tip_displacement", shape));
  const hid_t file = H5Fopen(without.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  EXPECT_EQ(H5Lexists(file, "/channels/dissipated_energy", H5P_DEFAULT), 0);
  EXPECT_EQ(H5Lexists(file, "/dem/energy/ball_wall_friction_dissipated_j", H5P_DEFAULT), 0);
  EXPECT_EQ(H5Aexists_by_name(file, "/metadata", "dem_energy_balance_error", H5P_DEFAULT), 0);
  EXPECT_GT(H5Aexists_by_name(file, "/metadata", "dem_energy_books", H5P_DEFAULT), 0);
  H5Fclose(file);
  const auto reduced_on = run_damprig(
      {"reduce", with.string(), "-o", scratch("books_on_results.h5").string(), "--json"});
  const auto reduced_off = run_damprig(
      {"reduce", without.string(), "-o", scratch("books_off_results.h5").string(), "--json"});
  ASSERT_EQ(reduced_off.exit_code, 0) << reduced_off.err;
  const auto on = nlohmann::json::parse(reduced_on.out)["decays"],
             off = nlohmann::json::parse(reduced_off.out)["decays"];
  ASSERT_EQ(off.size(), 1u);
  EXPECT_EQ(off[0]["damping_ratio"].get<double>(), on[0]["damping_ratio"].get<double>());
  EXPECT_EQ(off[0]["natural_frequency_hz"].get<double>(),
            on[0]["natural_frequency_hz"].get<double>());
}

// Four balls in a 12 mm vibration-axis cavity, shaken by the container after the release.
const char* kShakenCase = R"(
[particles]
count = 4
diameter_m = 0.003
seed = 3
[cavity]
diameter_m = 0.012
depth_m = 0.012
axis = "vibration"
radius_m = 0.2
[frame]
rotation_speed_rev_s = 1.0
[beam]
motion = "prescribed"
amplitude_m = 0.001
frequency_hz = 30.0
[procedure]
settle_max_s = 0.05
release_displacement_m = 0.0
ramp_s = 0.001
hold_max_s = 0.1
decay_s = 0.05
output_interval_s = 1e-3
snapshot_interval_s = 0.01
)";

TEST(CliDem, SnapshotsGoToRunH5AndParaViewFilesAndThreadsDoNotChangeThem) {
  const auto case_file = scratch("shaken.toml");
  std::ofstream(case_file) << kShakenCase;
  const auto one = scratch("shaken1.h5"), two = scratch("shaken2.h5");
  const auto vtk = scratch("vtk");
  fs::remove_all(vtk);
  const auto r1 = run_damprig(
      {"dem", "run", case_file.string(), "-o", one.string(), "--vtk", vtk.string(), "--json"});
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  const auto r2 =
      run_damprig({"dem", "run", case_file.string(), "-o", two.string(), "--threads", "2"});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;

  std::vector<hsize_t> shape, shape2, time_shape;
  const auto x = read_dataset(one, "dem/particles/position_m", shape);
  const auto x2 = read_dataset(two, "dem/particles/position_m", shape2);
  const auto t = read_dataset(one, "dem/particles/time_s", time_shape);
  // Snapshots every 0.01 s (10 samples) of the record (the hold, at least 0.1 s, and 0.05 s of
  // shaking).
  const auto samples = read_dataset(one, "channels/tip_displacement", shape2).size();
  const std::size_t snapshots = (samples + 9) / 10;
  EXPECT_GE(snapshots, 15u);
  ASSERT_EQ(shape.size(), 3u);
  EXPECT_EQ(shape[0], snapshots);
  EXPECT_EQ(shape[1], 4u);
  EXPECT_EQ(shape[2], 3u);
  ASSERT_EQ(t.size(), snapshots);
  EXPECT_NEAR(
      t[1] - t[0], 0.01, 10 * 3.3e-7);  // a whole number of samples of whole steps (dt 3.3e-7 s)
  EXPECT_EQ(x, x2);                     // two threads: the same bits
  // Every ball stays in the cavity (centre within the side wall less a radius, allowing the
  // micrometre overlaps of steel contacts).
  for (std::size_t k = 0; k < x.size(); k += 3) {
    EXPECT_LT(std::hypot(x[k] - 0.2, x[k + 1]), 0.006 - 0.0015 + 1e-5);
  }
  // The energy series holds the split dissipation; the shaken balls lose energy on the walls.
  std::vector<hsize_t> s;
  const auto wall = read_dataset(one, "dem/energy/ball_wall_normal_damping_dissipated_j", s);
  ASSERT_FALSE(wall.empty());
  EXPECT_GT(wall.back(), wall.front());

  // ParaView files: a .pvd naming 15 .vtp files, each with the 4 balls at the positions of RUN.h5.
  const auto pvd = nlohmann::json::parse(r1.out)["vtk"].get<std::string>();
  std::ifstream in(pvd);
  std::stringstream text;
  text << in.rdbuf();
  const std::string series = text.str();
  std::vector<std::string> files;
  for (std::size_t at = series.find("file=\""); at != std::string::npos;
       at = series.find("file=\"", at + 1)) {
    const std::size_t begin = at + 6, end = series.find('"', begin);
    files.push_back(series.substr(begin, end - begin));
  }
  ASSERT_EQ(files.size(), snapshots);
  std::ifstream last(vtk / files.back());
  std::stringstream body;
  body << last.rdbuf();
  const std::string vtp = body.str();
  EXPECT_NE(vtp.find("NumberOfPoints=\"4\""), std::string::npos);
  const std::size_t points = vtp.find("Name=\"position_m\"");
  ASSERT_NE(points, std::string::npos);
  std::istringstream numbers(vtp.substr(vtp.find('>', points) + 1));
  for (std::size_t k = 0; k < 12; ++k) {
    double value = 0.0;
    numbers >> value;
    EXPECT_NEAR(value, x[(snapshots - 1) * 12 + k], 1e-9) << k;
  }
}

TEST(CliDem, SweepWritesACampaignThatReduceAnalysesAtEverySpeed) {
  // The one-ball case at 0 and 3 rev/s with Southwell stiffening S = 1.3: f^2 = 20^2 + S Omega^2,
  // lowered by the ball's added mass (it stays on the cap: Gamma < 1 and the centrifugal field
  // presses it sideways only).
  const auto case_file = scratch("sweep_case.toml");
  std::ofstream(case_file) << kCase;
  const auto sweep = scratch("sweep.toml");
  std::ofstream(sweep) << "name = \"test sweep\"\ncases = "
                          "[\"sweep_case.toml\"]\nrotation_speeds_rev_s = [0.0, 3.0]\n"
                          "southwell_coefficient = 1.3\ndecay_s = 1.0\n";
  const auto dir = scratch("sweep_out");
  fs::remove_all(dir);
  const auto r =
      run_damprig({"dem", "sweep", sweep.string(), "-o", dir.string(), "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(dir / "campaign.toml"));
  const auto reduced = run_damprig({"reduce",
                                    (dir / "campaign.toml").string(),
                                    "-o",
                                    scratch("sweep_results.h5").string(),
                                    "--json"});
  ASSERT_EQ(reduced.exit_code, 0) << reduced.err;
  const auto decays = nlohmann::json::parse(reduced.out)["decays"];
  ASSERT_EQ(decays.size(), 2u);
  const double m_e = 0.0943, m_b = 7850.0 * 4.0 / 3.0 * 3.14159265358979 * std::pow(1.5e-3, 3);
  std::vector<double> found;
  for (const auto& d : decays) found.push_back(d["natural_frequency_hz"].get<double>());
  std::sort(found.begin(), found.end());
  EXPECT_NEAR(found[0], 20.0 * std::sqrt(m_e / (m_e + m_b)), 0.01);
  EXPECT_NEAR(found[1], std::sqrt(400.0 + 1.3 * 9.0) * std::sqrt(m_e / (m_e + m_b)), 0.01);
}

TEST(CliDem, SweepInterpolatesTheCasesBeamTableInOmega) {
  // The one-ball case with m_e, f_n, zeta given at 0 and 4 rev/s: at 2 rev/s the run must use the
  // midpoint (22 Hz, zeta 0.015), lowered by the ball's added mass as above; a speed beyond the
  // table is refused before anything runs.
  const auto case_file = scratch("table_case.toml");
  std::ofstream(case_file) << kCase << R"(
[[beam.table]]
rotation_speed_rev_s = 0.0
equivalent_mass_kg = 0.0943
natural_frequency_hz = 20.0
damping_ratio = 0.01
[[beam.table]]
rotation_speed_rev_s = 4.0
equivalent_mass_kg = 0.0943
natural_frequency_hz = 24.0
damping_ratio = 0.02
)";
  const auto sweep = scratch("table_sweep.toml");
  std::ofstream(sweep)
      << "cases = [\"table_case.toml\"]\nrotation_speeds_rev_s = [2.0]\ndecay_s = 1.0\n";
  const auto dir = scratch("table_out");
  fs::remove_all(dir);
  const auto r = run_damprig({"dem", "sweep", sweep.string(), "-o", dir.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto reduced = run_damprig({"reduce",
                                    (dir / "campaign.toml").string(),
                                    "-o",
                                    scratch("table_results.h5").string(),
                                    "--json"});
  ASSERT_EQ(reduced.exit_code, 0) << reduced.err;
  const auto decays = nlohmann::json::parse(reduced.out)["decays"];
  ASSERT_EQ(decays.size(), 1u);
  const double m_e = 0.0943, m_b = 7850.0 * 4.0 / 3.0 * 3.14159265358979 * std::pow(1.5e-3, 3);
  EXPECT_NEAR(
      decays[0]["natural_frequency_hz"].get<double>(), 22.0 * std::sqrt(m_e / (m_e + m_b)), 0.01);
  EXPECT_NEAR(decays[0]["damping_ratio"].get<double>(), 0.015 * std::sqrt(m_e / (m_e + m_b)), 5e-4);

  std::ofstream(sweep) << "cases = [\"table_case.toml\"]\nrotation_speeds_rev_s = [5.0]\n";
  const auto beyond =
      run_damprig({"dem", "sweep", sweep.string(), "-o", scratch("table_out2").string()});
  EXPECT_EQ(beyond.exit_code, 2);
  EXPECT_NE(beyond.err.find("outside the [[beam.table]]"), std::string::npos) << beyond.err;
}

TEST(CliDem, SweepWithoutSpeedsIsRefusedWithNothingWritten) {
  const auto sweep = scratch("bad_sweep.toml");
  std::ofstream(sweep) << "cases = [\"missing.toml\"]\n";
  const auto dir = scratch("bad_sweep_out");
  fs::remove_all(dir);
  const auto r = run_damprig({"dem", "sweep", sweep.string(), "-o", dir.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("rotation_speeds_rev_s"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "campaign.toml"));
}

// A sweep's negative decay_s is refused, not ignored; synth refuses seeds that would wrap round
// (-1 as 2^64 - 1) or saturate.
TEST(CliDem, ANegativeDecayAndSeedsOutOfRangeAreRefused) {
  const auto sweep = scratch("negative_decay.toml");
  std::ofstream(sweep) << "cases = [\"" << data_path("dem-campaign-one-ball/T_1ball.toml")
                       << "\"]\nrotation_speeds_rev_s = [0.0]\ndecay_s = -1\n";
  const auto dir = scratch("negative_decay_out");
  fs::remove_all(dir);
  auto r = run_damprig({"dem", "sweep", sweep.string(), "-o", dir.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("negative_decay.toml:3: 'decay_s' must be a positive number"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "campaign.toml"));
  for (const std::string seeds : {"-1", "7,-1", "99999999999999999999", "0"}) {
    r = run_damprig({"synth",
                     "dem-campaign",
                     data_path("dem-campaign-one-ball/T_1ball.toml"),
                     "--beam",
                     data_path("dem-campaign-one-ball/beam.toml"),
                     "-o",
                     scratch("seeds_out").string(),
                     "--seeds",
                     seeds});
    EXPECT_EQ(r.exit_code, 1) << seeds << ": " << r.err;
    EXPECT_NE(r.err.find("a seed is a whole number from 1 to 10^15"), std::string::npos) << r.err;
  }
  r = run_damprig({"synth", "campaign", "-o", scratch("seed_out").string(), "--seed=-5"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
}

TEST(CliDem, BadCaseFileNamesTheKey) {
  const auto case_file = scratch("bad.toml");
  std::ofstream(case_file) << "[contact]\nmodel = \"glue\"\n";
  const auto r = run_damprig({"dem", "run", case_file.string(), "-o", scratch("x.h5").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("[contact] model 'glue'"), std::string::npos) << r.err;
}

// User mistakes in a case file: exit 2 at once with a sentence naming the file and the key (several
// ended as internal errors, exit 4, a count of 2e9 hung, and a mistyped key or a bad position was
// ignored), and no output written.
TEST(CliDem, CaseValuesOutsideTheirPhysicalRangeAreRefusedByKey) {
  const std::string base = kCase;
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string text = base;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {replaced("count = 1\n", "count = 0\n"), "[particles] count = 0"},
      {replaced("count = 1\n", "count = 2e9\n"), "[particles] count = 2000000000"},
      {replaced("count = 1\n", "count = 1\nposition_typo = 1\n"),
       "unknown key 'position_typo' in [particles]"},
      {replaced("diameter_m = 0.003\n", "diamter_m = 0.003\n"), "did you mean 'diameter_m'?"},
      {replaced("diameter_m = 0.003\n", "diameter_m = 0.003\npoisson_ratio = 0.6\n"),
       "[particles] poisson_ratio = 0.6"},
      {base + "[contact]\nrestitution_ball_ball = 0.0\n", "[contact] restitution_ball_ball = 0"},
      {base + "[contact]\nrestitution_ball_wall = 1.5\n", "[contact] restitution_ball_wall = 1.5"},
      {base + "[contact]\nfriction_ball_ball = -0.1\n", "[contact] friction_ball_ball = -0.1"},
      {base + "[contact]\nrolling_friction_ball_wall = 2.0\n",
       "[contact] rolling_friction_ball_wall = 2: must lie in [0, 1]"},
      {replaced("decay_s = 1.2\n", "decay_s = 1.2\ntime_step_s = -1e-7\n"),
       "[procedure] time_step_s = -1e-07"},
      {replaced("decay_s = 1.2\n", "decay_s = 1.2\nenergy_books = 0\n"),
       "[procedure] energy_books must be true or false"},
      {replaced("rotation_speed_rev_s = 0.0\n", "rotation_speed_rev_s = inf\n"),
       "rotation_speed_rev_s must be a finite number"},
      {replaced("diameter_m = 0.003\n[cavity]",
                "diameter_m = 0.003\n[[particles.ball]]\nposition_m = [0.45, 0.0]\n[cavity]"),
       "position_m must be three finite numbers"},
      {base + "[extras]\nx = 1\n", "unknown key 'extras'"},
      // Explicit balls: in the cavity (centre at R = 0.45 m on x), apart, as many as count says.
      {replaced("count = 1\ndiameter_m = 0.003\n[cavity]",
                "count = 2\ndiameter_m = 0.003\n[[particles.ball]]\nposition_m = [0.45, 0.0, 0.0]\n"
                "[[particles.ball]]\nposition_m = [0.45, 0.0, 0.0]\n[cavity]"),
       "[[particles.ball]] 1 and 2 overlap"},
      {replaced("diameter_m = 0.003\n[cavity]",
                "diameter_m = 0.003\n[[particles.ball]]\nposition_m = [0.0, 0.0, 0.0]\n[cavity]"),
       "[[particles.ball]] 1 at (0, 0, 0) m is not inside the cavity"},
      {replaced("diameter_m = 0.003\n[cavity]",
                "diameter_m = 0.003\n[[particles.ball]]\nposition_m = [0.45, 0.0, -0.004]\n"
                "[[particles.ball]]\nposition_m = [0.45, 0.0, 0.004]\n[cavity]"),
       "[particles] count = 1 but 2 [[particles.ball]] are given"},
  };
  for (const auto& [text, expected] : cases) {
    const auto case_file = scratch("invalid_case.toml");
    const auto out = scratch("invalid_run.h5");
    fs::remove(out);
    std::ofstream(case_file) << text;
    const auto r = run_damprig({"dem", "run", case_file.string(), "-o", out.string()});
    EXPECT_EQ(r.exit_code, 2) << expected << ": " << r.err;
    EXPECT_NE(r.err.find("invalid_case.toml"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << expected << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << expected;
  }
}

// Output paths are checked before the simulation: an -o below a regular file or in a folder that
// does not exist, a --vtk folder that is a file. A sweep whose -o names a file, or that lists a
// speed twice, is refused before any run.
TEST(CliDem, BadOutputPathsAndRepeatedSweepEntriesAreRefusedBeforeRunning) {
  const auto case_file = scratch("paths_case.toml");
  std::ofstream(case_file) << kCase;
  const auto a_file = scratch("a_regular_file");
  std::ofstream(a_file) << "x";
  const auto out = scratch("paths_run.h5");
  fs::remove(out);
  auto r = run_damprig({"dem", "run", case_file.string(), "-o", (a_file / "run.h5").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("not a folder"), std::string::npos) << r.err;
  // A file in a folder that does not exist (the run was simulated and then failed to write it).
  const auto missing = scratch("paths_no_such_folder");
  fs::remove_all(missing);
  for (const std::vector<std::string>& where : std::vector<std::vector<std::string>>{
           {"-o", (missing / "run.h5").string()},
           {"-o", out.string(), "--save-release", (missing / "bed.h5").string()},
           {"-o", out.string(), "--save-settled", (missing / "bed.h5").string()}}) {
    std::vector<std::string> args = {"dem", "run", case_file.string()};
    args.insert(args.end(), where.begin(), where.end());
    r = run_damprig(args);
    EXPECT_EQ(r.exit_code, 2) << where[1] << ": " << r.err;
    EXPECT_NE(r.err.find("paths_no_such_folder does not exist"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(missing));
  }
  r = run_damprig({"dem", "run", case_file.string(), "-o", out.string(), "--vtk", a_file.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("is a file; an output folder is expected"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  const auto sweep = scratch("paths_sweep.toml");
  std::ofstream(sweep) << "cases = [\"paths_case.toml\"]\nrotation_speeds_rev_s = [1.0]\n";
  r = run_damprig({"dem", "sweep", sweep.string(), "-o", a_file.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("is a file; an output folder is expected"), std::string::npos) << r.err;
  std::ofstream(sweep)
      << "cases = [\"paths_case.toml\"]\nrotation_speeds_rev_s = [1.0, 2.0, 1.0]\n";
  r = run_damprig({"dem", "sweep", sweep.string(), "-o", scratch("paths_sweep_out").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("rotation speed 1 rev/s is listed twice"), std::string::npos) << r.err;
  std::ofstream(sweep) << "cases = [\"paths_case.toml\"]\nrotation_speed_rev_s = [1.0]\n";
  r = run_damprig({"dem", "sweep", sweep.string(), "-o", scratch("paths_sweep_out").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("did you mean 'rotation_speeds_rev_s'?"), std::string::npos) << r.err;
}

// A prescribed motion starts at its own phase 0 at the release, y = A sin 2 pi f (t - t_release)
// (it counted t from the start of the run, so the walls jumped to A sin(2 pi f t_release) in one
// step); the container is not displaced by the cam before (only the beam is). A fixed container
// with the default release displacement never moves (it was ramped 4 mm and jumped back).
TEST(CliDem, PrescribedMotionStartsAtItsOwnPhaseZeroAndFixedWallsNeverMove) {
  const auto case_file = scratch("phase.toml");
  std::ofstream(case_file) << kShakenCase;
  const auto out = scratch("phase.h5");
  auto r = run_damprig({"dem", "run", case_file.string(), "-o", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<hsize_t> shape;
  const auto y = read_dataset(out, "channels/tip_displacement", shape);
  const std::size_t decay_samples = 50;  // decay_s / output_interval_s
  ASSERT_GT(y.size(), decay_samples);
  const std::size_t release = y.size() - decay_samples;
  for (std::size_t k = 0; k < release; ++k) ASSERT_EQ(y[k], 0.0) << k;
  // The sampling is the output interval rounded to whole steps: the file's root attribute.
  double fs = 0.0;
  {
    const hid_t f = H5Fopen(out.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t a = H5Aopen(f, "sample_rate_hz", H5P_DEFAULT);
    H5Aread(a, H5T_NATIVE_DOUBLE, &fs);
    H5Aclose(a);
    H5Fclose(f);
  }
  ASSERT_NEAR(fs, 1000.0, 1.0);
  for (std::size_t k = 0; k < decay_samples; ++k) {
    const double expected =
        0.001 * std::sin(2.0 * 3.14159265358979 * 30.0 * static_cast<double>(k) / fs);
    EXPECT_NEAR(y[release + k], expected, 1e-9) << k;
  }
  std::string fixed = kShakenCase;
  fixed.replace(fixed.find("motion = \"prescribed\""),
                std::string("motion = \"prescribed\"").size(),
                "motion = \"fixed\"");
  fixed.replace(fixed.find("release_displacement_m = 0.0\n"),
                std::string("release_displacement_m = 0.0\n").size(),
                "");
  std::ofstream(case_file) << fixed;
  r = run_damprig({"dem", "run", case_file.string(), "-o", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (double v : read_dataset(out, "channels/tip_displacement", shape)) ASSERT_EQ(v, 0.0);
}

// A few balls that rattle in the container on the beam: a bed worth saving.
const char* kRattleCase = R"(
[particles]
count = 8
diameter_m = 0.003
[cavity]
diameter_m = 0.012
depth_m = 0.012
axis = "vibration"
radius_m = 0.45
[frame]
rotation_speed_rev_s = 0.0
[beam]
motion = "sdof"
equivalent_mass_kg = 0.0943
natural_frequency_hz = 20.0
damping_ratio = 0.01
[procedure]
settle_max_s = 0.05
release_displacement_m = 0.002
ramp_s = 0.01
hold_min_s = 0.02
hold_max_s = 0.02
decay_s = 0.1
output_interval_s = 2e-4
)";

TEST(CliDem, SavedBedsRestartTheRunBitForBit) {
  const auto case_file = scratch("rattle.toml");
  std::ofstream(case_file) << kRattleCase;
  const auto settled = scratch("settled_bed.h5"), release = scratch("release_bed.h5");
  const auto a = scratch("rattle_a.h5"), b = scratch("rattle_b.h5"), c = scratch("rattle_c.h5");
  for (const auto& f : {settled, release, a, b, c}) fs::remove(f);
  auto r = run_damprig({"dem",
                        "run",
                        case_file.string(),
                        "-o",
                        a.string(),
                        "--save-settled",
                        settled.string(),
                        "--save-release",
                        release.string(),
                        "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ja = nlohmann::json::parse(r.out);
  ASSERT_TRUE(fs::exists(settled) && fs::exists(release));
  // From the settled bed: ramp, hold and decay again, the same bits.
  r = run_damprig({"dem",
                   "run",
                   case_file.string(),
                   "-o",
                   b.string(),
                   "--from-bed",
                   settled.string(),
                   "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto jb = nlohmann::json::parse(r.out);
  EXPECT_EQ(jb["provenance"]["inputs"][1]["path"].get<std::string>(), settled.string());
  std::vector<hsize_t> sa, sb, sc;
  const auto ya = read_dataset(a, "channels/tip_displacement", sa);
  const auto yb = read_dataset(b, "channels/tip_displacement", sb);
  ASSERT_EQ(ya.size(), yb.size());
  for (std::size_t k = 0; k < ya.size(); ++k) ASSERT_EQ(ya[k], yb[k]) << k;
  EXPECT_EQ(ja["record_start_s"].get<double>(), jb["record_start_s"].get<double>());
  // From the bed at the release: the record starts at the release and is the first run's decay.
  r = run_damprig({"dem",
                   "run",
                   case_file.string(),
                   "-o",
                   c.string(),
                   "--from-bed",
                   release.string(),
                   "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto jc = nlohmann::json::parse(r.out);
  EXPECT_EQ(jc["release_time_s"].get<double>(), 0.0);
  const auto yc = read_dataset(c, "channels/tip_displacement", sc);
  const std::size_t release_index =
      static_cast<std::size_t>(std::lround(ja["release_time_s"].get<double>() / 2e-4));
  ASSERT_EQ(yc.size(), ya.size() - release_index);
  for (std::size_t k = 0; k < yc.size(); ++k) ASSERT_EQ(yc[k], ya[release_index + k]) << k;
  // The rattling balls did move relative to the container (the record is more than the beam).
  double lowest = 0.0;
  for (double y : ya) lowest = std::min(lowest, y);
  EXPECT_LT(lowest, -0.001);
}

TEST(CliDem, ABedThatDoesNotFitOrIsNotABedIsRefusedWithNothingWritten) {
  const auto case_file = scratch("rattle_fit.toml");
  std::ofstream(case_file) << kRattleCase;
  const auto bed = scratch("fit_bed.h5"), run = scratch("fit_run.h5");
  fs::remove(bed);
  auto r = run_damprig(
      {"dem", "run", case_file.string(), "-o", run.string(), "--save-settled", bed.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Nine balls in the case, eight in the bed.
  std::string text = kRattleCase;
  text.replace(text.find("count = 8"), 9, "count = 9");
  const auto other_case = scratch("rattle_nine.toml");
  std::ofstream(other_case) << text;
  const auto out = scratch("fit_out.h5");
  fs::remove(out);
  r = run_damprig(
      {"dem", "run", other_case.string(), "-o", out.string(), "--from-bed", bed.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("rattle_nine.toml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(bed.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("8 balls"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // A bed file and the recording in one file would overwrite each other.
  r = run_damprig(
      {"dem", "run", case_file.string(), "-o", out.string(), "--save-settled", out.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(fs::exists(out));
  // A recording is not a bed.
  r = run_damprig(
      {"dem", "run", case_file.string(), "-o", out.string(), "--from-bed", run.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(run.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not a damprig bed file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace damprig::testing

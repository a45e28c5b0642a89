// damprig dem fit and damprig dem predict on the DEM sample campaign (data/dem-campaign): the JSON
// report against FIT.h5 read with the HDF5 C API itself, bad inputs refused with exit 2 before any
// run and without an output, and a prediction that damprig reduce reads.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "support/process.hpp"

namespace damprig::testing {
namespace {

namespace fs = std::filesystem;

// A folder per test: ctest runs the tests of this file as separate processes, side by side.
fs::path scratch(const std::string& name) {
  return scratch_path(std::string("dem_fit_cli_test_") + ::testing::UnitTest::GetInstance()->current_test_info()->name(),
                      name);
}

// The sample campaign reduced, as the README's demo does.
fs::path sample_results() {
  const fs::path out = scratch("results.h5");
  const auto r = run_damprig({"reduce", data_path("dem-campaign/campaign.toml"), "-o", out.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return out;
}

// A small fit: the restitution alone, from the decays at rest.
fs::path small_fit(const std::string& extra = "") {
  const fs::path p = scratch("fit.toml");
  std::ofstream(p) << "results = \"results.h5\"\n" << extra << "[[target]]\ncase = \"" << data_path("dem-campaign/T_1ball.toml")
                   << "\"\nconfiguration = \"T-3mm\"\nrotation_speed_rev_s = 0.0\n"
                   << "[[parameter]]\nname = \"restitution\"\n"
                   << "keys = [\"contact.restitution_ball_ball\", \"contact.restitution_ball_wall\"]\n"
                   << "start = 0.65\nlower = 0.5\nupper = 0.97\n[residuals]\nbins = 4\n"
                   << "[solver]\nexplore_points_per_parameter = 3\nnoise_repeats = 3\nseeds_per_point = 2\nstarts = 1\n"
                   << "max_iterations = 6\n";
  return p;
}

double read_attribute(hid_t object, const char* name) {
  const hid_t a = H5Aopen(object, name, H5P_DEFAULT);
  double v = std::nan("");
  H5Aread(a, H5T_NATIVE_DOUBLE, &v);
  H5Aclose(a);
  return v;
}

TEST(CliDemFit, FitsTheSampleCampaignAndWritesFitH5) {
  sample_results();
  const fs::path out = scratch("fit.h5");
  fs::remove(out);
  const auto r = run_damprig({"dem", "fit", small_fit().string(), "-o", out.string(), "--json", "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"status", "parameters", "cost", "iterations", "simulations", "wall_time_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  // (The value lies in the box by construction of the logit; whether it is right is the twin
  // experiment's question, calibration_test.)
  const double e = j["parameters"]["restitution"]["value"].get<double>();
  const double se = j["parameters"]["restitution"]["std_error"].get<double>();
  EXPECT_TRUE(std::isfinite(se));
  EXPECT_GT(se, 0.0);
  EXPECT_GT(j["simulations"].get<int>(), 0);
  // FIT.h5, read independently: the format tag and the same fitted value, bit for bit.
  ASSERT_TRUE(fs::exists(out));
  const hid_t f = H5Fopen(out.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t g = H5Gopen(f, "/parameters/p000", H5P_DEFAULT);
  ASSERT_GE(g, 0);
  EXPECT_EQ(read_attribute(g, "value"), e);
  EXPECT_EQ(read_attribute(g, "std_error"), se);
  H5Gclose(g);
  EXPECT_EQ(read_attribute(f, "simulations"), j["simulations"].get<double>());
  H5Fclose(f);
  // plot fit draws it (gnuplot), and refuses a file that is not a FIT.h5.
  const fs::path image = scratch("fit.svg");
  fs::remove(image);
  const auto plot = run_damprig({"plot", "fit", out.string(), "-o", image.string()});
  ASSERT_EQ(plot.exit_code, 0) << plot.err;
  std::ifstream svg(image);
  const std::string head((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  EXPECT_NE(head.find("<svg"), std::string::npos);
  EXPECT_NE(head.find("restitution"), std::string::npos);
  const auto refused = run_damprig({"plot", "fit", scratch("results.h5").string(), "-o", scratch("bad.svg").string()});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("not a FIT.h5"), std::string::npos) << refused.err;
  // Without --json: the parameters with their errors.
  const auto text = run_damprig({"dem", "fit", small_fit().string(), "-o", out.string()});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("restitution = "), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("+-"), std::string::npos) << text.out;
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
  r = run_damprig({"dem", "fit", small_fit().string(), "--results", scratch("nowhere.h5").string(), "-o", out.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nowhere.h5: no such results file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // A results file that is not a results file.
  r = run_damprig({"dem", "fit", small_fit().string(), "--results", data_path("dem-campaign/T_1ball.toml"), "-o", out.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // The output over an input.
  r = run_damprig({"dem", "fit", small_fit().string(), "-o", scratch("results.h5").string()});
  EXPECT_NE(r.exit_code, 0);
  // predict from a file that is not a FIT.h5: no output folder appears.
  const fs::path folder = scratch("predicted");
  fs::remove_all(folder);
  r = run_damprig({"dem", "predict", scratch("results.h5").string(), data_path("dem-campaign/sweep.toml"), "-o", folder.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a FIT.h5"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(folder));
}

TEST(CliDemFit, PredictRunsTheSweepWithTheFittedParametersAsACampaign) {
  sample_results();
  const fs::path fit = scratch("fit.h5");
  ASSERT_EQ(run_damprig({"dem", "fit", small_fit().string(), "-o", fit.string(), "--threads", "2"}).exit_code, 0);
  const fs::path folder = scratch("predicted");
  fs::remove_all(folder);
  auto r = run_damprig({"dem", "predict", fit.string(), data_path("dem-campaign/sweep.toml"), "-o", folder.string(), "--json",
                        "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["runs"].get<int>(), 2);
  EXPECT_TRUE(j["parameters"].contains("contact.restitution_ball_wall"));
  // The runs carry the fitted restitution in their metadata, and damprig reduce reads the campaign.
  const double fitted = nlohmann::json::parse(run_damprig({"dem", "fit", small_fit().string(), "-o", fit.string(), "--json",
                                                          "--threads", "2"})
                                                 .out)["parameters"]["restitution"]["value"]
                           .get<double>();
  for (const char* file : {"T_1ball_01.00rps.h5", "T_1ball_03.00rps.h5"}) {
    const hid_t f = H5Fopen((folder / file).c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0) << file;
    const hid_t g = H5Gopen(f, "/metadata", H5P_DEFAULT);
    EXPECT_EQ(read_attribute(g, "dem_restitution_ball_ball"), fitted) << file;
    EXPECT_EQ(read_attribute(g, "dem_restitution_ball_wall"), fitted) << file;
    H5Gclose(g);
    H5Fclose(f);
  }
  r = run_damprig({"reduce", (folder / "campaign.toml").string(), "-o", (folder / "results.h5").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto reduced = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  ASSERT_EQ(reduced["decays"].size(), 2u);
  for (const auto& d : reduced["decays"]) EXPECT_TRUE(d["accepted"].get<bool>()) << d.dump();
}

TEST(CliDemFit, MpirunWithThreeRanksGivesTheThreadedResult) {
#ifndef DAMPRIG_HAVE_MPI
  GTEST_SKIP() << "built without MPI";
#else
  sample_results();
  const auto threaded = run_damprig({"dem", "fit", small_fit().string(), "-o", scratch("threads.h5").string(), "--json",
                                     "--threads", "2"});
  ASSERT_EQ(threaded.exit_code, 0) << threaded.err;
  // Rank 0 fits, ranks 1 and 2 simulate. The sanitizer build's leak check would count Open MPI's
  // own allocations at exit, so it is off for the ranks.
  ::setenv("ASAN_OPTIONS", "detect_leaks=0", 1);
  const auto ranks = run_program({"mpirun", "--allow-run-as-root", "--oversubscribe", "-x", "ASAN_OPTIONS", "-np", "3",
                                  DAMPRIG_EXECUTABLE, "dem", "fit", small_fit().string(), "-o", scratch("mpi.h5").string(),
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

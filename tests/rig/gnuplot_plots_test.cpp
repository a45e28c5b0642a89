// The plots' scripts and data (rig/gnuplot_plots.hpp), read back as text: every point of the input
// is a data row, the title names what is shown, and an unknown image type is refused.
#include "damprig/rig/gnuplot_plots.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "damprig/core/error.hpp"

namespace damprig::rig {
namespace {

namespace fs = std::filesystem;

std::string text_of(const fs::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fs::path scratch(const std::string& name) {
  const auto dir = fs::temp_directory_path() / "damprig_gnuplot_plots_test";
  fs::create_directories(dir);
  return dir / name;
}

TEST(GnuplotPlots, TheImageTypeChoosesTheTerminalAndAnotherIsRefused) {
  EXPECT_EQ(gnuplot_terminal("a/zones.svg").rfind("svg", 0), 0u);
  EXPECT_EQ(gnuplot_terminal("zones.png").rfind("pngcairo", 0), 0u);
  EXPECT_EQ(gnuplot_terminal("zones.pdf").rfind("pdfcairo", 0), 0u);
  EXPECT_THROW(gnuplot_terminal("zones.bmp"), Error);
  const GnuplotFiles files = gnuplot_files_for("out/zones.svg");
  EXPECT_EQ(files.script, fs::path("out/zones.gp"));
  EXPECT_EQ(files.data, fs::path("out/zones.dat"));
}

TEST(GnuplotPlots, AResultsFileGoesByItsCampaignsName) {
  ResultsFile results;
  EXPECT_EQ(results_name(results, "x/results.h5"), "results.h5");
  results.provenance["campaign"] = std::string("B at 0-3 rev/s");
  EXPECT_EQ(results_name(results, "x/results.h5"), "B at 0-3 rev/s");
}

// Three speeds: three data rows with every column, and the Southwell numbers in the title.
TEST(GnuplotPlots, TheSystemPlotHoldsEveryPointAndTheSouthwellFit) {
  SystemCharacterization system;
  for (int k = 0; k < 3; ++k) {
    SystemPoint p;
    p.rotation_speed_rev_s = k;
    p.natural_frequency_hz = 10.0 + k;
    p.damping_ratio = 0.002;
    p.equivalent_mass_kg = 0.5;
    p.equivalent_stiffness_n_m = 2000.0 + k;
    p.equivalent_damping_n_s_m = 0.1;
    system.points.push_back(p);
  }
  system.natural_frequency_at_rest_hz = 10.0;
  system.southwell_coefficient = 1.25;
  const GnuplotFiles files = write_system_plot(system, scratch("system.svg"));
  std::istringstream data(text_of(files.data));
  int rows = 0;
  for (std::string line; std::getline(data, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    double v = 0.0;
    int columns = 0;
    while (fields >> v) ++columns;
    EXPECT_EQ(columns, 6) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 3);
  const std::string script = text_of(files.script);
  EXPECT_NE(script.find("f0 = 10"), std::string::npos);
  EXPECT_NE(script.find("S = 1.25"), std::string::npos);
  EXPECT_NE(script.find("set output 'system.svg'"), std::string::npos);
}

TEST(GnuplotPlots, AZonesPlotOfNoDecayWithBallsNamesTheCampaign) {
  ResultsFile empty;
  const ZoneResults measured{&empty, "campaign X"};
  try {
    write_zones_plot(measured, nullptr, {}, scratch("zones.svg"));
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("campaign X: no analysed decays"), std::string::npos);
  }
}

}  // namespace
}  // namespace damprig::rig

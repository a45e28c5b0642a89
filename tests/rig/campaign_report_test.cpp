#include "damprig/rig/campaign_report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "damprig/core/error.hpp"
#include "support/process.hpp"

namespace damprig::rig {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// A decay of `cycles` points on a viscous law, with a record of `samples` samples at 1 kHz.
DecayResult decay(const std::string& recording, std::size_t points, std::size_t samples) {
  DecayResult d;
  d.recording = recording;
  d.index = 1;
  d.configuration = "B-3mm";
  d.container_id = "B";
  d.ball_diameter_m = 0.003;
  d.radius_m = 0.3;
  d.rotation_speed_rev_s = 1.0;
  d.gamma_r = 0.3 * std::pow(2.0 * std::numbers::pi, 2) / 9.81;
  d.sample_rate_hz = 1000.0;
  d.analysis.status = reduce::DecayStatus::kOk;
  d.analysis.start_time_s = 0.1;
  d.analysis.end_time_s = static_cast<double>(samples) / 1000.0;
  d.analysis.natural_frequency_hz = 10.0;
  d.analysis.damping_ratio = 0.02;
  for (std::size_t k = 0; k < samples; ++k) {
    const double t = static_cast<double>(k) / 1000.0;
    d.tip_displacement_m.push_back(0.005 * std::exp(-1.2 * t) * std::cos(62.8 * t));
  }
  for (std::size_t c = 0; c < points; ++c) {
    DecayCurvePoint p;
    p.time_s = 0.15 + 0.1 * static_cast<double>(c);
    p.amplitude_m = 0.005 * std::exp(-0.12 * static_cast<double>(c));
    p.natural_frequency_hz = 10.0;
    p.damping_ratio = 0.02;
    p.gamma = p.amplitude_m * std::pow(62.8, 2) / 9.81;
    p.gamma_ratio = p.gamma / d.gamma_r;
    p.cycle = c;
    p.damping_ratio_std_error = 1e-4;
    p.natural_frequency_std_error_hz = 1e-3;
    d.curve.push_back(p);
  }
  return d;
}

CampaignReportInputs campaign(std::size_t samples = 2000) {
  CampaignReportInputs in;
  in.results_path = testing::scratch_path("campaign_report_test", "results.h5");
  std::ofstream(in.results_path) << "stand-in for the checksum";
  in.results.decays.push_back(decay("B-3mm_01.00rps.h5", 7, samples));
  in.results.decays.push_back(decay("B-3mm_01.00rps_b.h5", 5, samples));
  DecayResult rejected = decay("B-3mm_01.00rps_c.h5", 0, 0);
  rejected.accepted = false;
  rejected.reason = "only 2.5 cycles above the threshold";
  in.results.decays.push_back(rejected);
  in.results.provenance["campaign"] = std::string("test <campaign>");
  return in;
}

TEST(CampaignReport, TextAndNumbersAreMadeSafeForThePage) {
  EXPECT_EQ(html_escape("<a href='x'>&\""), "&lt;a href=&#39;x&#39;&gt;&amp;&quot;");
  EXPECT_EQ(report_number(std::nan("")), "-");
  EXPECT_EQ(report_number(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(report_number(0.0123456, 3), "0.0123");
  EXPECT_EQ(report_number(std::numeric_limits<double>::max(), 3), "1.8e+308");
  // The exact number behind the rounded one.
  EXPECT_EQ(report_cell(0.0123456, 3), "<td class=\"n\" data-value=\"0.0123456\">0.0123</td>");
}

TEST(CampaignReport, OnePageAndASummaryCountTheDecaysAndDrawEveryFigure) {
  const fs::path dir = testing::scratch_path("campaign_report_test", "report");
  fs::remove_all(dir);
  const CampaignReportOutcome outcome = write_campaign_report(campaign(), dir);
  const std::string page = read(dir / "index.html");
  // The zones, one group of curves and two decays.
  EXPECT_EQ(outcome.figures, 4u);
  EXPECT_EQ(count(page, "<svg"), 4u);
  EXPECT_EQ(count(page, "{{figure:"), 0u);
  EXPECT_NE(page.find("Campaign report: test &lt;campaign&gt;"), std::string::npos);
  EXPECT_NE(page.find("<span data-key=\"accepted\">2</span>"), std::string::npos);
  EXPECT_NE(page.find("only 2.5 cycles above the threshold"), std::string::npos);
  EXPECT_NE(page.find("<figure id=\"figure-decay-0\" data-points=\"7\">"), std::string::npos);
  EXPECT_NE(page.find("<figure id=\"figure-curves-0\" data-points=\"12\">"), std::string::npos);
  // No script, and every gnuplot id is the figure's own.
  EXPECT_EQ(page.find("<script"), std::string::npos);
  EXPECT_EQ(count(page, "id='gpPt0'"), 0u);
  EXPECT_EQ(count(page, "id='decay-0-gpPt0'"), 1u);
  const auto summary = nlohmann::json::parse(read(dir / "summary.json"));
  EXPECT_EQ(summary["format"], "damprig-report");
  EXPECT_EQ(summary["decays"]["total"], 3);
  EXPECT_EQ(summary["decays"]["accepted"], 2);
  EXPECT_EQ(summary["rejected"][0]["reason"], "only 2.5 cycles above the threshold");
  EXPECT_EQ(summary["groups"][0]["cycles"], 12);
  EXPECT_EQ(summary["figures"].size(), 4u);
  EXPECT_EQ(summary["accepted_decays"][1]["curve_points"], 5);
  EXPECT_EQ(summary["provenance"]["inputs"][0]["sha256"].get<std::string>().size(), 64u);
}

TEST(CampaignReport, ALongRecordIsDrawnDecimatedSoThatThePageStaysSmall) {
  const fs::path dir = testing::scratch_path("campaign_report_test", "long");
  fs::remove_all(dir);
  // 2 x 10^5 samples a decay: drawn whole, each sample costs a point of about 20 bytes.
  const CampaignReportOutcome outcome = write_campaign_report(campaign(200000), dir);
  EXPECT_LT(outcome.page_bytes, 600000u);
}

TEST(CampaignReport, APreviousReportIsReplacedAndAnyOtherFolderLeftAlone) {
  const fs::path dir = testing::scratch_path("campaign_report_test", "again");
  fs::remove_all(dir);
  write_campaign_report(campaign(), dir);
  write_campaign_report(campaign(), dir);
  EXPECT_TRUE(fs::is_regular_file(dir / "index.html"));
  // Nothing left beside it: no temporary folder, no previous report.
  for (const auto& entry : fs::directory_iterator(dir.parent_path()))
    EXPECT_EQ(entry.path().filename().string().find(".again."), std::string::npos) << entry.path();
  const fs::path other = testing::scratch_path("campaign_report_test", "other");
  fs::remove_all(other);
  fs::create_directories(other);
  std::ofstream(other / "results.h5") << "a user's file";
  try {
    write_campaign_report(campaign(), other);
    FAIL() << "a folder that holds no report was replaced";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is not a previous report"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(read(other / "results.h5"), "a user's file");
  EXPECT_FALSE(fs::exists(other / "index.html"));
}

}  // namespace
}  // namespace damprig::rig

#include "damprig/reduce/signal_table.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "damprig/core/error.hpp"

namespace damprig::reduce {
namespace {

class SignalTableTest : public ::testing::Test {
 protected:
  std::filesystem::path write(const std::string& name, const std::string& text) {
    const auto path = std::filesystem::temp_directory_path() / ("damprig_signal_table_" + name);
    std::ofstream(path) << text;
    created_.push_back(path);
    return path;
  }
  void TearDown() override {
    for (const auto& p : created_) std::filesystem::remove(p);
  }
  // n rows "t<sep>x" at 100 Hz.
  static std::string rows(std::size_t n, const std::string& sep, bool decimal_comma = false) {
    std::string text;
    for (std::size_t k = 0; k < n; ++k) {
      std::string t = std::to_string(static_cast<double>(k) / 100.0);
      std::string x = std::to_string(0.5 * static_cast<double>(k));
      if (decimal_comma) {
        std::replace(t.begin(), t.end(), '.', ',');
        std::replace(x.begin(), x.end(), '.', ',');
      }
      text += t + sep + x + "\n";
    }
    return text;
  }
  // The message of the damprig::Error thrown by reading and selecting, or "" if none.
  static std::string error_of(const std::filesystem::path& path,
                              const std::string& column = "",
                              std::optional<double> rate = std::nullopt) {
    try {
      select_signal(read_signal_table(path), column, rate);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  std::vector<std::filesystem::path> created_;
};

TEST_F(SignalTableTest, ReadsEverySeparatorWithAndWithoutHeader) {
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"comma.csv", "t,x\n" + rows(20, ",")},
           {"semicolon.csv", "t;x\n" + rows(20, ";", true)},
           {"tab.txt", rows(20, "\t")},
           {"spaces.txt", "# comment\n" + rows(20, "   ")}}) {
    const auto signal = select_signal(read_signal_table(write(name, text)), "", std::nullopt);
    ASSERT_EQ(signal.samples.size(), 20u) << name;
    EXPECT_NEAR(signal.sample_rate_hz, 100.0, 1e-9) << name;
    EXPECT_DOUBLE_EQ(signal.samples[3], 1.5) << name;
  }
}

TEST_F(SignalTableTest, AUtf8ByteOrderMarkIsNotPartOfTheFirstField) {
  // With a header: the first column is named "t", not "\xEF\xBB\xBFt"; without one, the first row
  // is data, not a header.
  const auto named =
      read_signal_table(write("bom_header.csv", "\xEF\xBB\xBFt,x\n" + rows(20, ",")));
  ASSERT_EQ(named.column_names.size(), 2U);
  EXPECT_EQ(named.column_names[0], "t");
  EXPECT_EQ(named.columns[0].size(), 20U);
  const auto bare = read_signal_table(write("bom_rows.csv", "\xEF\xBB\xBF" + rows(20, ",")));
  EXPECT_EQ(bare.column_names[0], "1");
  EXPECT_EQ(bare.columns[0].size(), 20U);
}

TEST_F(SignalTableTest, SelectsAColumnByNameOrIndex) {
  std::string text = "time_s,a,b\n";
  for (int k = 0; k < 20; ++k)
    text += std::to_string(k * 0.01) + "," + std::to_string(k) + "," + std::to_string(-k) + "\n";
  const auto table = read_signal_table(write("columns.csv", text));
  EXPECT_DOUBLE_EQ(select_signal(table, "b", std::nullopt).samples[4], -4.0);
  EXPECT_DOUBLE_EQ(select_signal(table, "3", std::nullopt).samples[4], -4.0);
  EXPECT_EQ(select_signal(table, "", std::nullopt).name, "a");
}

TEST_F(SignalTableTest, SamplesOnlyNeedTheSampleRate) {
  std::string text;
  for (int k = 0; k < 32; ++k) text += std::to_string(k) + "\n";
  const auto path = write("samples.txt", text);
  const auto signal = select_signal(read_signal_table(path), "", 250.0);
  EXPECT_EQ(signal.samples.size(), 32u);
  EXPECT_EQ(signal.sample_rate_hz, 250.0);
  EXPECT_NE(error_of(path).find("--sample-rate-hz"), std::string::npos);
}

TEST_F(SignalTableTest, BadInputNamesTheFileAndLine) {
  const auto missing = std::filesystem::temp_directory_path() / "damprig_no_such_file.csv";
  EXPECT_NE(error_of(missing).find("damprig_no_such_file.csv: cannot open"), std::string::npos);

  std::string with_nan = "t,x\n" + rows(20, ",");
  with_nan.replace(with_nan.find("\n0.050000,2.500000"), 18, "\n0.050000,nan");
  EXPECT_NE(error_of(write("nan.csv", with_nan)).find("nan.csv:7: column 'x' holds a non-finite"),
            std::string::npos);

  std::string backwards = "t,x\n" + rows(20, ",");
  backwards.replace(backwards.find("\n0.050000,"), 10, "\n0.030000,");
  EXPECT_NE(error_of(write("backwards.csv", backwards)).find("backwards.csv:7: time"),
            std::string::npos);

  std::string uneven = "t,x\n" + rows(20, ",");
  uneven.replace(uneven.find("\n0.050000,"), 10, "\n0.052000,");
  EXPECT_NE(error_of(write("uneven.csv", uneven)).find("uneven.csv:7: uneven sampling"),
            std::string::npos);

  EXPECT_NE(error_of(write("short.csv", "t,x\n" + rows(10, ","))).find("10 samples; at least 16"),
            std::string::npos);
  EXPECT_NE(error_of(write("column.csv", "t,x\n" + rows(20, ",")), "strain")
                .find("no column 'strain' (columns: t, x)"),
            std::string::npos);
  EXPECT_NE(error_of(write("ragged.csv", "t,x\n" + rows(5, ",") + "0.05\n"))
                .find("ragged.csv:7: 1 fields"),
            std::string::npos);
  EXPECT_NE(error_of(write("text.csv", "t,x\n" + rows(5, ",") + "0.05,abc\n"))
                .find("text.csv:7: a field is not a number"),
            std::string::npos);
  EXPECT_NE(error_of(write("empty.csv", "t,x\n")).find("no data rows"), std::string::npos);
  // Files that are not text: an HDF5 file (its superblock signature, from the HDF5 format
  // specification), a MATLAB v5 export (its text header, then binary), any file with NUL bytes.
  const std::string hdf5_signature("\x89HDF\r\n\x1a\n\0\0\0\0", 12);
  EXPECT_NE(error_of(write("rec.h5", hdf5_signature + std::string(100, '\0')))
                .find("rec.h5: an HDF5 file, not a text signal"),
            std::string::npos);
  const std::string matlab =
      "MATLAB 5.0 MAT-file, Platform: GLNXA64" + std::string(90, ' ') + std::string("\0\x01IM", 4);
  EXPECT_NE(error_of(write("daq.mat", matlab)).find("daq.mat: a MATLAB file"), std::string::npos);
  EXPECT_NE(error_of(write("binary.csv", "t,x\n0,1\n" + std::string(3, '\0')))
                .find("binary.csv: a binary file"),
            std::string::npos);
}

// A logger's timestamps in microseconds with a jitter of 3 % of the step (an Arduino's): read with
// the time unit, resampled to the mean rate by linear interpolation, which for a linear signal is
// exact; a jitter of 8 % is refused naming it; a given sample rate overrides the time column.
TEST_F(SignalTableTest, JitteredTimestampsAreResampledAndAGivenRateOverridesTheTime) {
  std::string text = "t_us,x\n";
  for (int k = 0; k < 200; ++k) {
    const double t_us = 2000.0 * k + (k % 2 == 1 ? 60.0 : 0.0);  // 3 % of the 2 ms step
    text += std::to_string(t_us) + "," + std::to_string(0.5 * t_us * 1e-6) + "\n";
  }
  const auto path = write("jitter.csv", text);
  const SampledSignal s = select_signal(read_signal_table(path), "", std::nullopt, 1e-6);
  EXPECT_TRUE(s.resampled);
  EXPECT_NEAR(s.timing_jitter, 0.03, 0.002);
  const double step = 1.0 / s.sample_rate_hz;
  EXPECT_NEAR(step, (2000.0 * 199 + 60.0) * 1e-6 / 199.0, 1e-12);
  for (std::size_t k = 0; k < s.samples.size(); ++k)
    EXPECT_NEAR(s.samples[k], 0.5 * static_cast<double>(k) * step, 1e-9) << k;
  // Seconds read as microseconds would be 1e6 times too fast; 8 % jitter is refused.
  std::string rough = "t,x\n";
  for (int k = 0; k < 50; ++k)
    rough += std::to_string(0.01 * k + (k % 2 == 1 ? 0.0008 : 0.0)) + ",1\n";
  const std::string m = error_of(write("rough.csv", rough));
  EXPECT_NE(m.find("uneven sampling"), std::string::npos) << m;
  EXPECT_NE(m.find("% off; up to 5 % is resampled"), std::string::npos) << m;
  // Time says 100 Hz, the user says 1000 Hz: the user's rate.
  const SampledSignal given =
      select_signal(read_signal_table(write("rate.csv", "t,x\n" + rows(20, ","))), "", 1000.0);
  EXPECT_EQ(given.sample_rate_hz, 1000.0);
}

}  // namespace
}  // namespace damprig::reduce

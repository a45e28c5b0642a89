#include "damprig/rig/recording.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "support/hdf5_peek.hpp"
#include "support/process.hpp"

namespace damprig::rig {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  return damprig::testing::scratch_path("damprig_recording_test", name);
}

Recording example() {
  Recording r;
  r.sample_rate_hz = 1000.0;
  r.start_time = "2026-12-13T10:00:00Z";
  r.channels.push_back({"strain", "bridge_voltage", "V", {0.1, 0.2, -0.3, 0.4}});
  r.channels.push_back({"tacho", "tacho_voltage", "V", {0.0, 5.0, 0.0, 0.0}});
  r.metadata = {{"container_id", std::string("B")}, {"radius_m", 0.45}, {"ball_diameter_m", 0.003}};
  r.truth = {{"damping_ratio", 0.01}};
  r.provenance = {{"tool", std::string("test")}};
  return r;
}

std::string message_of(const fs::path& path) {
  try {
    read_recording(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Recording, RoundTripKeepsChannelsUnitsAndMetadata) {
  const auto path = scratch("round_trip.h5");
  write_recording(path, example());
  const Recording back = read_recording(path);
  EXPECT_EQ(back.sample_rate_hz, 1000.0);
  EXPECT_EQ(back.start_time, "2026-12-13T10:00:00Z");
  ASSERT_EQ(back.channels.size(), 2u);
  EXPECT_EQ(back.channel("strain").samples, (std::vector<double>{0.1, 0.2, -0.3, 0.4}));
  EXPECT_EQ(back.channel("tacho").unit, "V");
  EXPECT_EQ(back.text("container_id"), "B");
  EXPECT_EQ(back.number("radius_m"), 0.45);
  EXPECT_EQ(std::get<double>(back.truth.at("damping_ratio")), 0.01);
}

TEST(Recording, ReadingNeverModifiesTheFile) {
  const auto path = scratch("untouched.h5");
  write_recording(path, example());
  const auto before = damprig::sha256_file(path);
  const auto time_before = fs::last_write_time(path);
  for (int i = 0; i < 3; ++i) read_recording(path);
  EXPECT_EQ(damprig::sha256_file(path), before);
  EXPECT_EQ(fs::last_write_time(path), time_before);
}

TEST(Recording, BadFilesGiveClearErrors) {
  EXPECT_NE(message_of(scratch("absent.h5")).find("absent.h5: no such file"), std::string::npos);

  const auto text = scratch("text.h5");
  std::ofstream(text) << "not hdf5";
  EXPECT_NE(message_of(text).find("text.h5: not an HDF5 file"), std::string::npos);

  // Truncated: the first half of a valid file.
  const auto good = scratch("good.h5");
  Recording big = example();
  big.channels[0].samples.assign(200000, 1.0);
  big.channels[1].samples.assign(200000, 0.0);
  write_recording(good, big);
  const auto truncated = scratch("truncated.h5");
  fs::copy_file(good, truncated, fs::copy_options::overwrite_existing);
  fs::resize_file(truncated, fs::file_size(good) / 2);
  EXPECT_NE(message_of(truncated).find("truncated.h5"), std::string::npos);

  const Recording r = read_recording(good);
  try {
    r.channel("accelerometer");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no channel 'accelerometer' (channels: strain, tacho)"),
              std::string::npos);
  }
  try {
    r.number("fill_mass_kg");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("metadata 'fill_mass_kg' is missing"), std::string::npos);
  }
}

// A recording of a format version this build does not write is refused, naming the version.
TEST(Recording, AnotherFormatVersionIsRefused) {
  const auto path = scratch("version.h5");
  write_recording(path, example());
  damprig::testing::write_number_attribute(path, "/", "format_version", 2.0);
  try {
    read_recording(path);
    FAIL() << "a version 2 recording was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("version.h5: recording format_version 2"),
              std::string::npos)
        << e.what();
  }
}

TEST(Recording, ChannelsOfDifferentLengthAreRejected) {
  Recording r = example();
  r.channels[1].samples.pop_back();
  const auto path = scratch("ragged.h5");
  write_recording(path, r);
  EXPECT_NE(message_of(path).find("has 3 samples but"), std::string::npos);
}

// A sample rate of 1e308 Hz (it ended in an internal error inside the reduction) is refused when
// the recording is read, with the file's name.
TEST(Recording, ImplausibleSampleRateIsRefused) {
  const auto path = scratch("rate.h5");
  Recording r = example();
  r.sample_rate_hz = 1e308;
  write_recording(path, r);
  EXPECT_NE(message_of(path).find("rate.h5: sample rate 1e+308 Hz is not plausible"),
            std::string::npos)
      << message_of(path);
  // A period written for a rate (1 ms as 1e-3 Hz) is refused too.
  r.sample_rate_hz = 1e-3;
  write_recording(path, r);
  EXPECT_NE(message_of(path).find("rate.h5: sample rate 0.001 Hz is not plausible"),
            std::string::npos)
      << message_of(path);
}

// A corrupt file read from two fresh threads in turn: each gets damprig's message, and no HDF5-DIAG
// stack dump reaches stderr (HDF5 keeps one error stack per thread).
TEST(Recording, CorruptFileGivesNoHdf5DiagnosticsOnAnyThread) {
  const auto path = scratch("truncated.h5");
  write_recording(path, example());
  std::filesystem::resize_file(path, 3000);
  ::testing::internal::CaptureStderr();
  std::string first, second;
  std::thread([&] { first = message_of(path); }).join();
  std::thread([&] { second = message_of(path); }).join();
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(first.find("truncated.h5: cannot open the HDF5 file"), std::string::npos) << first;
  EXPECT_EQ(first, second);
  EXPECT_EQ(printed.find("HDF5-DIAG"), std::string::npos) << printed;
}

}  // namespace
}  // namespace damprig::rig

// Campaign manifests (rig/campaign.hpp) written by hand.
#include "damprig/rig/campaign.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "damprig/core/error.hpp"
#include "support/process.hpp"

namespace damprig::rig {
namespace {

namespace fs = std::filesystem;

std::string error_of(const fs::path& manifest) {
  try {
    read_campaign(manifest);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(Campaign, RelativePathsAreResolvedAgainstTheManifestsFolder) {
  const auto manifest =
      damprig::testing::scratch_path("damprig_campaign_test", "sub/campaign.toml");
  fs::create_directories(manifest.parent_path());
  std::ofstream(manifest)
      << "name = 'rig week 3'\ncalibration = 'cal.json'\nbeam = '/abs/beam.toml'\n"
         "[[recording]]\nfile = 'runs/a.h5'\nconfiguration = 'B-3mm'\n[[recording]]\nfile = "
         "'/data/b.h5'\n";
  const Campaign c = read_campaign(manifest);
  EXPECT_EQ(c.name, "rig week 3");
  EXPECT_EQ(c.calibration, manifest.parent_path() / "cal.json");
  EXPECT_EQ(c.beam, fs::path("/abs/beam.toml"));
  ASSERT_EQ(c.recordings.size(), 2u);
  EXPECT_EQ(c.recordings[0].file, manifest.parent_path() / "runs/a.h5");
  EXPECT_EQ(c.recordings[0].configuration, "B-3mm");
  EXPECT_EQ(c.recordings[1].file, fs::path("/data/b.h5"));
  EXPECT_EQ(c.recordings[1].configuration, "");  // from the recording's metadata
}

TEST(Campaign, BrokenManifestsNameTheFileLineAndKey) {
  const auto manifest = damprig::testing::scratch_path("damprig_campaign_test", "bad.toml");
  std::ofstream(manifest) << "name = 'x'\n";
  EXPECT_NE(error_of(manifest).find("bad.toml: no [[recording]] entries"), std::string::npos)
      << error_of(manifest);
  std::ofstream(manifest) << "[[recording]]\nconfiguration = 'B'\n";
  EXPECT_NE(error_of(manifest).find("bad.toml:1: a [[recording]] has no 'file'"), std::string::npos)
      << error_of(manifest);
  std::ofstream(manifest) << "[[recording]]\nfile = 'a.h5'\nconfig = 'B'\n";
  EXPECT_NE(error_of(manifest).find("bad.toml:3: unknown key 'config' in [[recording]]"),
            std::string::npos)
      << error_of(manifest);
  std::ofstream(manifest) << "[[recording]]\nfile = 'x/a.h5'\n[[recording]]\nfile = 'y/a.h5'\n";
  EXPECT_NE(error_of(manifest).find("recording a.h5 is listed twice"), std::string::npos)
      << error_of(manifest);
  std::ofstream(manifest) << "[[recording]\nfile = 'a.h5'\n";
  EXPECT_NE(error_of(manifest).find("bad.toml:1:"), std::string::npos) << error_of(manifest);
  EXPECT_NE(error_of(damprig::testing::scratch_path("damprig_campaign_test", "absent.toml"))
                .find("absent.toml: no such file"),
            std::string::npos);
}

}  // namespace
}  // namespace damprig::rig

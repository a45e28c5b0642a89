#include "damprig/core/config_keys.hpp"

#include <gtest/gtest.h>

namespace damprig {
namespace {

// Small inline table of Levenshtein distances worked by hand.
TEST(ConfigKeys, EditDistanceCountsInsertionsDeletionsAndSubstitutions) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("abc", ""), 3u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("diamter_m", "diameter_m"), 1u);  // one insertion
  EXPECT_EQ(edit_distance("flaw", "lawn"), 2u);
}

TEST(ConfigKeys, MistypedKeySuggestsTheNearestAndAStrangerNone) {
  const std::string_view known[] = {"count", "diameter_m", "density_kg_m3", "seed"};
  EXPECT_EQ(nearest_key("diamter_m", known), "diameter_m");
  EXPECT_EQ(nearest_key("sed", known), "seed");
  EXPECT_EQ(nearest_key("temperature_k", known), "");
  const std::string m = unknown_key_message("diamter_m", "particles", known);
  EXPECT_NE(m.find("unknown key 'diamter_m' in [particles] (did you mean 'diameter_m'?"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("known: count, diameter_m, density_kg_m3, seed"), std::string::npos) << m;
}

}  // namespace
}  // namespace damprig

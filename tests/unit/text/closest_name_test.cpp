// "Did you mean" (text/closest_name.hpp): the edit distance against hand-counted cases, and which
// known name a typo gets.
#include "text/closest_name.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

TEST(EditDistance, CountsInsertionsDeletionsReplacementsAndSwaps) {
  EXPECT_EQ(text::edit_distance("", ""), 0u);
  EXPECT_EQ(text::edit_distance("seed", "seed"), 0u);
  EXPECT_EQ(text::edit_distance("sed", "seed"), 1u);     // one insertion
  EXPECT_EQ(text::edit_distance("seeds", "seed"), 1u);   // one deletion
  EXPECT_EQ(text::edit_distance("seef", "seed"), 1u);    // one replacement
  EXPECT_EQ(text::edit_distance("widht", "width"), 1u);  // one swap of neighbours
  EXPECT_EQ(text::edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(text::edit_distance("", "abc"), 3u);
}

TEST(ClosestName, ATypoGetsTheNameItMeant) {
  const std::vector<std::string> keys = {"hopper.outlet_width_m", "hopper.bin_width_m",
                                         "particles.count", "seed"};
  EXPECT_EQ(text::closest_name("hopper.outlet_widht_m", keys), "hopper.outlet_width_m");
  EXPECT_EQ(text::closest_name("hoper.bin_width_m", keys), "hopper.bin_width_m");
  // A dotted name is also matched by its last part.
  EXPECT_EQ(text::closest_name("outlet_width_m", keys), "hopper.outlet_width_m");
  EXPECT_EQ(text::closest_name("particles.cout", keys), "particles.count");
}

TEST(ClosestName, AWordFarFromEveryNameGetsNothing) {
  const std::vector<std::string> keys = {"hopper.outlet_width_m", "seed"};
  EXPECT_FALSE(text::closest_name("gravity", keys).has_value());
  EXPECT_FALSE(text::closest_name("", keys).has_value());
  EXPECT_FALSE(text::closest_name(std::string(1000, 'x'), keys).has_value());
  EXPECT_EQ(text::did_you_mean("gravity", keys), "");
  EXPECT_EQ(text::did_you_mean("sede", keys), "; did you mean 'seed'?");
}

}  // namespace

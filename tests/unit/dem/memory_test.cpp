// The memory estimate and the refusal of a scene the machine cannot hold (dem/memory.hpp).
#include "dem/memory.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "minimal_scene.hpp"

namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

// The minimal scene with `count` particles in a bin 80 mm wide and bin_height_m tall.
dem::Scene scene_with(std::int64_t count, double bin_height_m) {
  dem::RawScene keys = hopper_test::minimal_scene_keys();
  keys["particles.count"] = std::to_string(count);
  keys["hopper.bin_width_m"] = "0.08";
  keys["hopper.bin_height_m"] = std::to_string(bin_height_m);
  const dem::SceneParseResult parsed = dem::parse_scene(keys);
  if (!parsed.scene) {
    ADD_FAILURE() << parsed.errors.front().key << ": " << parsed.errors.front().message;
    return {};
  }
  return *parsed.scene;
}

// Measured on anand2008-base's particles and lists: `hopper run` with the fill and discharge cut
// to 2 ms grew the peak RSS by 4.7 MB for 6790 particles and by 35.6 MB for 60000 over the
// 13.3 MB of the bare program (/usr/bin/time -f %M; docs/stability.md): 590-700 bytes per
// particle. The estimate must cover that, and not by more than 3x, or it refuses runs that fit.
TEST(Memory, EstimateCoversTheMeasuredFootprintWithinThreeTimes) {
  const dem::Scene scene = scene_with(60000, 20);
  const double per_particle = static_cast<double>(dem::run_memory_bytes(scene)) / 60000;
  EXPECT_GE(per_particle, 700);
  EXPECT_LE(per_particle, 3 * 590);
}

TEST(Memory, GrowsWithTheParticleCount) {
  EXPECT_LT(dem::run_memory_bytes(scene_with(1000, 1)), dem::run_memory_bytes(scene_with(2000, 1)));
}

// The largest count the schema allows, 2,000,000, needs about 2 GiB: refused on a machine with
// 1 GiB free with both figures, accepted with 64 GiB.
TEST(Memory, LargestSchemaCountRefusedWhereItDoesNotFit) {
  const dem::Scene scene = scene_with(2000000, 100);
  const std::int64_t gib = std::int64_t{1} << 30;
  EXPECT_GT(dem::run_memory_bytes(scene), gib);
  EXPECT_THAT(dem::memory_refusal(scene, gib).value_or(""),
              AllOf(HasSubstr("particles.count = 2000000 needs about"),
                    HasSubstr("this machine has 1 GiB available")));
  EXPECT_FALSE(dem::memory_refusal(scene, 64 * gib).has_value());
}

TEST(Memory, ThisMachineReportsItsAvailableMemory) {
  const std::optional<std::int64_t> available = dem::available_memory_bytes();
  ASSERT_TRUE(available.has_value());
  EXPECT_GT(*available, 0);
}

}  // namespace

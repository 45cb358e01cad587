// The neighbour list's carry-over of contact history when the particles are renumbered (in space,
// at every rebuild): a pair whose order flips is listed under its other particle, where its image
// and its tangential spring change sign, and its bridge stays. And its split of the particles
// between threads.
#include "neighbor_list.hpp"

#include <gtest/gtest.h>

#include "particle_store.hpp"
#include "walls.hpp"

namespace dem {
namespace {

constexpr double kRadius = 1e-3;  // m

// Three spheres in a periodic slab: 0 and 1 touch across the periodic boundary, 2 is alone.
struct Slab {
  SystemConfig config;
  ParticleStore particles;
  Slab() {
    config.domain = {{-10 * kRadius, 0, -10 * kRadius}, {10 * kRadius, 10 * kRadius, 10 * kRadius}};
    config.periodic_y = true;
    config.neighbor_skin_m = 0.2 * kRadius;
    config.liquid.surface_tension_n_m = 0.072;
    config.liquid.bridge_volume_m3 = 1e-3 * kRadius * kRadius * kRadius;
    config.liquid.reference_radius_m = kRadius;
    particles.push({0, 0.5 * kRadius, 0}, {}, {}, kRadius, 1e-5, 0);
    particles.push({0, 10 * kRadius - 1.4 * kRadius, 0}, {}, {}, kRadius, 1e-5, 1);
    particles.push({5 * kRadius, 5 * kRadius, 5 * kRadius}, {}, {}, kRadius, 1e-5, 2);
  }
};

std::int32_t entry_of(const NeighborList& list, std::int32_t i, std::int32_t j) {
  for (std::int32_t k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
    if (list.neighbors[k] == j) return k;
  }
  return -1;
}

TEST(NeighborList, APairWhoseOrderFlipsKeepsItsSpringContactAndBridgeSeenFromTheOtherSide) {
  Slab slab;
  ASSERT_TRUE(slab.config.liquid.wet());
  const Walls walls(slab.config);
  NeighborListBuilder builder(slab.config, kRadius);
  const std::vector<std::int8_t> no_wrap(3, 0);
  NeighborList before, after;
  builder.build(slab.particles, walls, {}, {}, no_wrap, before);
  const std::int32_t k = entry_of(before, 0, 1);
  ASSERT_GE(k, 0) << "particles 0 and 1 touch across the periodic boundary";
  EXPECT_EQ(before.image[k], 1);  // dy = y_0 - y_1 + L_y
  before.spring[k] = {1e-7, -2e-7, 3e-7};
  before.touching[k] = 1;
  before.bridge[k] = 1;

  std::vector<std::int32_t> old_to_new;
  slab.particles.permute({2, 1, 0}, old_to_new);
  ASSERT_EQ(old_to_new, (std::vector<std::int32_t>{2, 1, 0}));
  ASSERT_EQ(slab.particles.id, (std::vector<std::int64_t>{2, 1, 0}));
  builder.build(slab.particles, walls, before, old_to_new, no_wrap, after);

  // Old 0 is new 2 and old 1 is new 1: the pair is now listed under 1, seen from the other side.
  const std::int32_t m = entry_of(after, 1, 2);
  ASSERT_GE(m, 0);
  EXPECT_EQ(after.image[m], -1);
  EXPECT_EQ(after.spring[m].x, -1e-7);
  EXPECT_EQ(after.spring[m].y, 2e-7);
  EXPECT_EQ(after.spring[m].z, -3e-7);
  EXPECT_EQ(after.touching[m], 1);
  EXPECT_EQ(after.bridge[m], 1);
  EXPECT_EQ(entry_of(after, 0, 1), -1);
  EXPECT_EQ(entry_of(after, 0, 2), -1);
}

TEST(NeighborList, OrderByCellDropsTheParticlesNotKeptAndSortsTheRestByCell) {
  Slab slab;
  NeighborListBuilder builder(slab.config, kRadius);
  std::vector<std::int32_t> order;
  builder.order_by_cell(slab.particles, {1, 0, 1}, order);
  // Particle 2 lies in a higher z layer than particle 0.
  EXPECT_EQ(order, (std::vector<std::int32_t>{0, 2}));
  builder.order_by_cell(slab.particles, {}, order);
  ASSERT_EQ(order.size(), 3u);
  EXPECT_EQ(order.back(), 2);
}

// Twenty spheres in a row, each within reach of the next (19 listed pairs), then twenty alone.
struct RowThenLoners {
  SystemConfig config;
  ParticleStore particles;
  explicit RowThenLoners(int threads) {
    config.domain = {{-200 * kRadius, -10 * kRadius, -10 * kRadius},
                     {200 * kRadius, 10 * kRadius, 10 * kRadius}};
    config.neighbor_skin_m = 0.2 * kRadius;
    config.threads = threads;
    for (int i = 0; i < 20; ++i)
      particles.push({-100 * kRadius + 2.1 * kRadius * i, 0, 0}, {}, {}, kRadius, 1e-5, i);
    for (int i = 0; i < 20; ++i)
      particles.push({10 * kRadius * i, 0, 0}, {}, {}, kRadius, 1e-5, 20 + i);
  }
};

std::int32_t pairs_of(const NeighborList& list, std::size_t begin, std::size_t end) {
  return list.offsets[end] - list.offsets[begin];
}

TEST(NeighborList, ThreadsGetContiguousRangesOfEqualEstimatedWorkNotOfEqualCount) {
  RowThenLoners one(1);
  NeighborListBuilder single(one.config, kRadius);
  NeighborList list;
  single.build(one.particles, Walls(one.config), {}, {}, std::vector<std::int8_t>(40, 0), list);
  ASSERT_EQ(pairs_of(list, 0, 40), 19);
  EXPECT_EQ(list.thread_bounds, (std::vector<std::size_t>{0, 40}));

  RowThenLoners two(2);
  const Walls walls(two.config);
  const std::vector<std::int8_t> no_wrap(40, 0);
  NeighborListBuilder builder(two.config, kRadius);
  NeighborList before;
  builder.build(two.particles, walls, {}, {}, no_wrap, before);
  ASSERT_EQ(before.thread_bounds.size(), 3u);
  EXPECT_EQ(before.thread_bounds.front(), 0u);
  EXPECT_EQ(before.thread_bounds.back(), 40u);
  // An equal count would give the first thread all 19 pairs.
  const std::size_t middle = before.thread_bounds[1];
  EXPECT_LE(std::abs(pairs_of(before, 0, middle) - pairs_of(before, middle, 40)), 1);

  // The row's last nine pairs touch: each costs a contact law besides its distance, so the
  // first thread takes more of the row's pairs, and the second fewer, than when none touched.
  for (std::int32_t k = before.offsets[10]; k < before.offsets[19]; ++k) {
    before.touching[k] = 1;
    before.spring[k] = {1e-9, 0, 0};  // carried over only with a spring or a bridge
  }
  NeighborList after;
  builder.build(two.particles, walls, before, {}, no_wrap, after);
  ASSERT_EQ(after.thread_bounds.size(), 3u);
  EXPECT_GT(after.thread_bounds[1], middle);
  EXPECT_LT(after.thread_bounds[1], 19u) << "the touching pairs are split between the threads";
}

}  // namespace
}  // namespace dem

// Verlet neighbour lists built on a cell grid (the hot-path rules of docs/architecture.md): a half
// list of particle pairs (j > i) within r_i + r_j + skin, and each particle's walls within r +
// skin. In a wet scene a pair (or wall) that a bridge joins stays listed up to the rupture distance
// beyond that: a bridge forms only at contact, so the pairs that are not bridged need no more
// reach than in a dry scene, and the wet list stays as short as the dry one plus the stretched
// bridges.
// Rebuilt only when a particle has moved half the skin or particles left; the contact histories
// of pairs in contact (tangential springs, largest overlaps) are carried over to the new list.
#pragma once

#include <cstdint>
#include <vector>

#include "dem/system.hpp"
#include "particle_store.hpp"
#include "walls.hpp"

namespace dem {

struct NeighborList {
  std::vector<std::int32_t> offsets;    // pairs of particle i are [offsets[i], offsets[i+1])
  std::vector<std::int32_t> neighbors;  // j > i
  // Periodic image of j: dy = y_i - y_j + image * L_y. A thin periodic slab can hold two images
  // of one neighbour within reach, each its own entry with its own spring and bridge.
  std::vector<std::int8_t> image;
  std::vector<Vec3> spring;  // tangential displacement of the pair, m
  // The largest overlap of the pair's contact so far, m, for a law with history (Walton-Braun's
  // hysteresis); empty for the others. Reset, as the spring is, when the pair separates.
  std::vector<double> max_overlap;
  // Whether the pair's surfaces overlapped at the last force evaluation. A pair's spring is reset
  // when it separates, and only then: a separated pair's spring is zero, so the pair loop writes
  // a spring at the step a contact ends instead of at every step of every separated pair.
  std::vector<std::uint8_t> touching;
  std::vector<std::uint8_t> bridge;  // whether a liquid bridge joins the pair (wet scenes)

  std::vector<std::int32_t> wall_offsets;
  std::vector<std::uint8_t> walls;  // indices into Walls (segments first, then planes)

  // Thread t's particles are [thread_bounds[t], thread_bounds[t + 1]): contiguous, of about equal
  // estimated force work, in the force kernel and in the integrator alike, so that a thread
  // integrates the particles whose forces it has just summed, from its own cache.
  std::vector<std::size_t> thread_bounds;

  // Which build this is, unique in the process: what the force kernel derives from a list's shape
  // (its chunks) is derived again only when it changes.
  std::uint64_t build_id = 0;
};

// A build id no list has had yet.
std::uint64_t next_list_build_id();

class NeighborListBuilder {
 public:
  NeighborListBuilder(const SystemConfig& config, double max_radius_m);

  // The kept particles (keep[i] != 0; empty: all) in the order of the cells they lie in, as old
  // indices: renumbered so, particles that are neighbours in space are neighbours in memory, and
  // the pair loop reads its partners from lines already in the cache. Cells are visited
  // z-layer by z-layer, rows along x within a layer.
  void order_by_cell(const ParticleStore& particles, const std::vector<std::uint8_t>& keep,
                     std::vector<std::int32_t>& order);

  // Builds `list` for the particles' current positions and moves the springs and bridges of
  // `previous` into it. previous was built before the particles were renumbered by old_to_new
  // (any permutation, -1 for a dropped particle; empty: unchanged) and before particle i (new
  // index) was wrapped by wrap_shift[i] periods along y (y_new = y_old - wrap_shift * L_y).
  void build(const ParticleStore& particles, const Walls& walls, const NeighborList& previous,
             const std::vector<std::int32_t>& old_to_new,
             const std::vector<std::int8_t>& wrap_shift, NeighborList& list);

 private:
  // One thread's share of a build: the pairs and walls of a contiguous range of particles.
  struct ListPart {
    std::vector<std::int32_t> neighbors;
    std::vector<std::int8_t> image;
    std::vector<std::uint8_t> walls;
    std::size_t pair_base = 0, wall_base = 0;  // where the part lands in the list
  };
  std::int32_t cell_of(double x, double y, double z) const;
  void list_pairs_of(std::size_t i, const ParticleStore& particles, ListPart& out) const;
  void split_by_estimated_work(NeighborList& list);
  void list_walls_of(std::size_t i, const ParticleStore& particles, const Walls& walls,
                     ListPart& out) const;
  void collect_bridged_partners(const NeighborList& previous,
                                const std::vector<std::int32_t>& old_to_new,
                                const std::vector<std::int8_t>& wrap_shift, std::size_t n);

  Box domain_;
  bool periodic_y_;
  double length_y_;
  double skin_;             // m
  double rupture_;          // bridge rupture distance, 0 when dry, m
  bool keeps_max_overlap_;  // the contact law has history (NeighborList::max_overlap)
  // Bridged partners (new indices) of each particle in `previous`: [bridged_offsets_[i],
  // bridged_offsets_[i+1]) of bridged_partner_ and bridged_image_.
  std::vector<std::int32_t> bridged_offsets_;
  std::vector<std::int32_t> bridged_partner_;
  std::vector<std::int8_t> bridged_image_;
  double cell_size_[3];
  std::int32_t cells_[3];
  std::vector<std::int32_t> cell_start_;
  std::vector<std::int32_t> cell_particles_;
  std::vector<std::int32_t> particle_cell_;
  std::vector<std::int32_t> cursor_;  // fill position per cell or per particle
  int threads_ = 1;
  std::vector<ListPart> parts_;
  std::vector<std::int64_t> work_before_;  // estimated force work of particles [0, i)
};

}  // namespace dem

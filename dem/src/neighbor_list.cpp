#include "neighbor_list.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

namespace dem {
namespace {

// A pair of `previous` under the new numbering, listed (as every pair is) under its smaller index.
// Seen from the other particle the pair's image and its tangential spring change sign.
struct RenumberedPair {
  std::int32_t first = -1, second = -1;  // first < second; -1 if either particle is gone
  int image = 0;
  double orientation = 1;  // -1 when the pair's order flipped
};

RenumberedPair renumber(std::int32_t old_i, std::int32_t old_j, int old_image,
                        const std::vector<std::int32_t>& old_to_new,
                        const std::vector<std::int8_t>& wrap_shift) {
  RenumberedPair pair;
  const std::int32_t new_i = old_to_new.empty() ? old_i : old_to_new[old_i];
  const std::int32_t new_j = old_to_new.empty() ? old_j : old_to_new[old_j];
  if (new_i < 0 || new_j < 0) return pair;
  // The same geometric pair, seen after both particles were wrapped.
  const int image = old_image + wrap_shift[new_i] - wrap_shift[new_j];
  if (new_i < new_j) return {new_i, new_j, image, 1};
  return {new_j, new_i, -image, -1};
}

}  // namespace

std::uint64_t next_list_build_id() {
  static std::atomic<std::uint64_t> builds{0};
  return ++builds;
}

NeighborListBuilder::NeighborListBuilder(const SystemConfig& config, double max_radius_m)
    : domain_(config.domain),
      periodic_y_(config.periodic_y),
      length_y_(config.domain.max_m.y - config.domain.min_m.y),
      skin_(config.neighbor_skin_m),
      rupture_(config.liquid.rupture_distance_m()),
      keeps_max_overlap_(config.contact_model == ContactModel::walton_braun),
      threads_(std::max(1, config.threads)) {
  const double cutoff = 2 * max_radius_m + rupture_ + skin_;
  const double extent[3] = {domain_.max_m.x - domain_.min_m.x, length_y_,
                            domain_.max_m.z - domain_.min_m.z};
  for (int a = 0; a < 3; ++a) {
    cells_[a] = std::max<std::int32_t>(1, static_cast<std::int32_t>(extent[a] / cutoff));
    // With fewer than three cells a periodic stencil would visit one cell twice.
    if (a == 1 && periodic_y_ && cells_[a] < 3) cells_[a] = 1;
    cell_size_[a] = extent[a] / cells_[a];
  }
  cell_start_.assign(static_cast<std::size_t>(cells_[0]) * cells_[1] * cells_[2] + 1, 0);
}

std::int32_t NeighborListBuilder::cell_of(double x, double y, double z) const {
  // Clamped before the cast: a particle of a run blowing up may be anywhere, or NaN, until
  // check_health reports it, and a double beyond int32's range does not convert.
  auto index = [](double offset, double size, std::int32_t count) {
    const double cell = std::floor(offset / size);
    if (!(cell >= 0)) return std::int32_t{0};
    return cell >= count - 1 ? count - 1 : static_cast<std::int32_t>(cell);
  };
  const std::int32_t ix = index(x - domain_.min_m.x, cell_size_[0], cells_[0]);
  const std::int32_t iy = index(y - domain_.min_m.y, cell_size_[1], cells_[1]);
  const std::int32_t iz = index(z - domain_.min_m.z, cell_size_[2], cells_[2]);
  return (iz * cells_[1] + iy) * cells_[0] + ix;
}

void NeighborListBuilder::collect_bridged_partners(const NeighborList& previous,
                                                   const std::vector<std::int32_t>& old_to_new,
                                                   const std::vector<std::int8_t>& wrap_shift,
                                                   std::size_t n) {
  bridged_offsets_.assign(n + 1, 0);
  bridged_partner_.clear();
  bridged_image_.clear();
  if (rupture_ == 0 || previous.offsets.empty()) return;
  for (int pass = 0; pass < 2; ++pass) {  // count per particle, then fill
    if (pass == 1) {
      for (std::size_t i = 0; i < n; ++i) bridged_offsets_[i + 1] += bridged_offsets_[i];
      cursor_.assign(bridged_offsets_.begin(), bridged_offsets_.end() - 1);
      bridged_partner_.resize(bridged_offsets_[n]);
      bridged_image_.resize(bridged_offsets_[n]);
    }
    for (std::size_t old_i = 0; old_i + 1 < previous.offsets.size(); ++old_i) {
      for (std::int32_t k = previous.offsets[old_i]; k < previous.offsets[old_i + 1]; ++k) {
        if (!previous.bridge[k]) continue;
        const RenumberedPair pair =
            renumber(static_cast<std::int32_t>(old_i), previous.neighbors[k], previous.image[k],
                     old_to_new, wrap_shift);
        if (pair.first < 0) continue;
        if (pass == 0) {
          ++bridged_offsets_[pair.first + 1];
        } else {
          const std::int32_t slot = cursor_[pair.first]++;
          bridged_partner_[slot] = pair.second;
          bridged_image_[slot] = static_cast<std::int8_t>(pair.image);
        }
      }
    }
  }
}

void NeighborListBuilder::order_by_cell(const ParticleStore& p,
                                        const std::vector<std::uint8_t>& keep,
                                        std::vector<std::int32_t>& order) {
  const std::size_t n = p.size();
  const std::size_t cell_count = cell_start_.size() - 1;
  particle_cell_.resize(n);
  std::fill(cell_start_.begin(), cell_start_.end(), 0);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep.empty() && !keep[i]) continue;
    particle_cell_[i] = cell_of(p.x[i], p.y[i], p.z[i]);
    ++cell_start_[particle_cell_[i] + 1];
    ++kept;
  }
  for (std::size_t c = 0; c < cell_count; ++c) cell_start_[c + 1] += cell_start_[c];
  order.resize(kept);
  cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep.empty() && !keep[i]) continue;
    order[cursor_[particle_cell_[i]]++] = static_cast<std::int32_t>(i);
  }
}

void NeighborListBuilder::list_pairs_of(std::size_t i, const ParticleStore& p,
                                        ListPart& out) const {
  const double half_length_y =
      periodic_y_ ? 0.5 * length_y_ : std::numeric_limits<double>::infinity();
  // One cell layer along a periodic y: every image of a candidate may be within reach.
  const bool all_images = periodic_y_ && cells_[1] == 1;
  const std::int32_t c = particle_cell_[i];
  const std::int32_t cx = c % cells_[0];
  const std::int32_t cy = (c / cells_[0]) % cells_[1];
  const std::int32_t cz = c / (cells_[0] * cells_[1]);
  const double xi = p.x[i], yi = p.y[i], zi = p.z[i];
  const double reach_i = p.radius[i] + skin_;
  const std::int32_t bridged_begin = bridged_offsets_[i], bridged_end = bridged_offsets_[i + 1];
  for (std::int32_t oz = -1; oz <= 1; ++oz) {
    const std::int32_t nz = cz + oz;
    if (nz < 0 || nz >= cells_[2]) continue;
    for (std::int32_t oy = (cells_[1] == 1 ? 0 : -1); oy <= (cells_[1] == 1 ? 0 : 1); ++oy) {
      std::int32_t ny = cy + oy;
      if (ny < 0 || ny >= cells_[1]) {
        if (!periodic_y_) continue;
        ny = (ny + cells_[1]) % cells_[1];
      }
      for (std::int32_t ox = -1; ox <= 1; ++ox) {
        const std::int32_t nx = cx + ox;
        if (nx < 0 || nx >= cells_[0]) continue;
        const std::int32_t cell = (nz * cells_[1] + ny) * cells_[0] + nx;
        for (std::int32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
          const std::int32_t j = cell_particles_[k];
          if (j <= static_cast<std::int32_t>(i)) continue;
          const double dx = xi - p.x[j], dz = zi - p.z[j];
          const double reach = reach_i + p.radius[j];
          const double raw_dy = yi - p.y[j];
          // With three or more cell layers only the nearest image can be within reach.
          const std::int8_t nearest =
              raw_dy > half_length_y ? -1 : (raw_dy < -half_length_y ? 1 : 0);
          const std::int8_t first = all_images ? -1 : nearest, last = all_images ? 1 : nearest;
          for (std::int8_t image = first; image <= last; ++image) {
            const double dy = raw_dy + image * length_y_;
            const double distance2 = dx * dx + dy * dy + dz * dz;
            bool listed = distance2 < reach * reach;
            if (!listed && bridged_begin != bridged_end &&
                distance2 < (reach + rupture_) * (reach + rupture_)) {
              for (std::int32_t b = bridged_begin; b < bridged_end; ++b) {
                listed |= bridged_partner_[b] == j && bridged_image_[b] == image;
              }
            }
            if (listed) {
              out.neighbors.push_back(j);
              out.image.push_back(image);
            }
          }
        }
      }
    }
  }
}

void NeighborListBuilder::list_walls_of(std::size_t i, const ParticleStore& p, const Walls& walls,
                                        ListPart& out) const {
  const double reach = p.radius[i] + skin_;
  for (std::size_t w = 0; w < walls.count(); ++w) {
    if (!walls.enabled(w)) continue;
    const double distance = walls.closest(w, p.x[i], p.y[i], p.z[i]).distance_m;
    const bool bridged = p.wall_bridge[i * p.walls_per_particle + w] != 0;
    if (distance < reach || (bridged && distance < reach + rupture_)) {
      out.walls.push_back(static_cast<std::uint8_t>(w));
    }
  }
}

void NeighborListBuilder::build(const ParticleStore& p, const Walls& walls,
                                const NeighborList& previous,
                                const std::vector<std::int32_t>& old_to_new,
                                const std::vector<std::int8_t>& wrap_shift, NeighborList& list) {
  list.build_id = next_list_build_id();
  const std::size_t n = p.size();
  const std::size_t cell_count = cell_start_.size() - 1;

  // Counting sort of particles into cells.
  particle_cell_.resize(n);
  std::fill(cell_start_.begin(), cell_start_.end(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    particle_cell_[i] = cell_of(p.x[i], p.y[i], p.z[i]);
    ++cell_start_[particle_cell_[i] + 1];
  }
  for (std::size_t c = 0; c < cell_count; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_particles_.resize(n);
  cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    cell_particles_[cursor_[particle_cell_[i]]++] = static_cast<std::int32_t>(i);
  }

  collect_bridged_partners(previous, old_to_new, wrap_shift, n);

  // Each thread lists a contiguous range of particles into its own part, then copies it to its
  // place in the list; the parts are joined in order, so the list is the same whatever the thread
  // count. The list's columns only grow (resize grows them geometrically), so a list that grows
  // with the bed does not reallocate, and fault in fresh pages, at every build.
  list.offsets.resize(n + 1);
  list.wall_offsets.resize(n + 1);
  parts_.resize(static_cast<std::size_t>(threads_));
  const auto begin_of = [&](int t) { return n * static_cast<std::size_t>(t) / parts_.size(); };
#pragma omp parallel num_threads(threads_) if (threads_ > 1)
  {
#pragma omp for schedule(static, 1)
    for (int t = 0; t < threads_; ++t) {
      ListPart& part = parts_[t];
      part.neighbors.clear();
      part.image.clear();
      part.walls.clear();
      for (std::size_t i = begin_of(t); i < begin_of(t + 1); ++i) {
        list.offsets[i] = static_cast<std::int32_t>(part.neighbors.size());
        list.wall_offsets[i] = static_cast<std::int32_t>(part.walls.size());
        list_pairs_of(i, p, part);
        list_walls_of(i, p, walls, part);
      }
    }
#pragma omp single
    {
      std::size_t pairs = 0, wall_entries = 0;
      for (ListPart& other : parts_) {
        other.pair_base = pairs, other.wall_base = wall_entries;
        pairs += other.neighbors.size(), wall_entries += other.walls.size();
      }
      list.neighbors.resize(pairs);
      list.image.resize(pairs);
      list.spring.resize(pairs);
      if (keeps_max_overlap_) list.max_overlap.resize(pairs);
      list.touching.resize(pairs);
      list.bridge.resize(pairs);
      list.walls.resize(wall_entries);
      list.offsets[n] = static_cast<std::int32_t>(pairs);
      list.wall_offsets[n] = static_cast<std::int32_t>(wall_entries);
    }
#pragma omp for schedule(static, 1)
    for (int t = 0; t < threads_; ++t) {
      const ListPart& part = parts_[t];
      for (std::size_t i = begin_of(t); i < begin_of(t + 1); ++i) {
        list.offsets[i] += static_cast<std::int32_t>(part.pair_base);
        list.wall_offsets[i] += static_cast<std::int32_t>(part.wall_base);
      }
      const auto pair_base = static_cast<std::ptrdiff_t>(part.pair_base);
      std::copy(part.neighbors.begin(), part.neighbors.end(), list.neighbors.begin() + pair_base);
      std::copy(part.image.begin(), part.image.end(), list.image.begin() + pair_base);
      std::copy(part.walls.begin(), part.walls.end(),
                list.walls.begin() + static_cast<std::ptrdiff_t>(part.wall_base));
      const auto entries = static_cast<std::ptrdiff_t>(part.neighbors.size());
      std::fill_n(list.spring.begin() + pair_base, entries, Vec3{});
      if (keeps_max_overlap_) std::fill_n(list.max_overlap.begin() + pair_base, entries, 0.0);
      std::fill_n(list.touching.begin() + pair_base, entries, 0);
      std::fill_n(list.bridge.begin() + pair_base, entries, 0);
    }
  }

  // Carry the springs, largest overlaps and contact states of touching pairs and the bridges over.
  // Each old pair lands on its own new entry, so the threads never write one entry twice.
  if (!previous.offsets.empty()) {
    const auto old_count = static_cast<std::int64_t>(previous.offsets.size()) - 1;
#pragma omp parallel for num_threads(threads_) if (threads_ > 1) schedule(static)
    for (std::int64_t old_i = 0; old_i < old_count; ++old_i) {
      for (std::int32_t k = previous.offsets[old_i]; k < previous.offsets[old_i + 1]; ++k) {
        const Vec3& s = previous.spring[k];
        const std::uint8_t bridge = previous.bridge[k];
        const double max_overlap_m = keeps_max_overlap_ ? previous.max_overlap[k] : 0.0;
        if (s.x == 0 && s.y == 0 && s.z == 0 && !bridge && max_overlap_m == 0) continue;
        const RenumberedPair pair =
            renumber(static_cast<std::int32_t>(old_i), previous.neighbors[k], previous.image[k],
                     old_to_new, wrap_shift);
        if (pair.first < 0) continue;
        for (std::int32_t m = list.offsets[pair.first]; m < list.offsets[pair.first + 1]; ++m) {
          if (list.neighbors[m] == pair.second && list.image[m] == pair.image) {
            list.spring[m] = pair.orientation * s;
            if (keeps_max_overlap_) list.max_overlap[m] = max_overlap_m;
            list.touching[m] = previous.touching[k];
            list.bridge[m] = bridge;
            break;
          }
        }
      }
    }
  }

  split_by_estimated_work(list);
}

// A listed pair costs one distance in the force kernel's list walk (3-7 ns); a touching one (as
// it touched when the list was built) the gather, the law and the scatter besides (25-50 ns); a
// listed wall its closest point and, in contact, the scalar law (70-120 ns). Those are the
// kernel's phases timed per thread on the base and the thick scenes (bench/README.md); a weight
// of 3 for both, as before, left one thread of a filling bed twice the other's time. The estimate
// reads the state, never a clock, so the split, and with it the order of the force sums, depends
// on the thread count only.
void NeighborListBuilder::split_by_estimated_work(NeighborList& list) {
  const std::size_t n = list.offsets.size() - 1;
  const auto threads = static_cast<std::size_t>(threads_);
  list.thread_bounds.assign(threads + 1, n);
  list.thread_bounds[0] = 0;
  if (threads == 1) return;
  constexpr std::int64_t kTouchingPairWork = 8, kListedWallWork = 20;  // in listed pairs
  work_before_.resize(n + 1);
  work_before_[0] = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::int64_t work = list.offsets[i + 1] - list.offsets[i] +
                        kListedWallWork * (list.wall_offsets[i + 1] - list.wall_offsets[i]);
    for (std::int32_t k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
      work += kTouchingPairWork * list.touching[k];
    }
    work_before_[i + 1] = work_before_[i] + work;
  }
  for (std::size_t t = 1; t < threads; ++t) {
    const std::int64_t target =
        work_before_[n] * static_cast<std::int64_t>(t) / static_cast<std::int64_t>(threads);
    const auto end = static_cast<std::size_t>(
        std::lower_bound(
            work_before_.begin() + static_cast<std::ptrdiff_t>(list.thread_bounds[t - 1]),
            work_before_.begin() + static_cast<std::ptrdiff_t>(n), target) -
        work_before_.begin());
    list.thread_bounds[t] = std::max(list.thread_bounds[t - 1], end);
  }
}

}  // namespace dem

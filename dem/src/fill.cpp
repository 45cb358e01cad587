#include "fill.hpp"

#include <algorithm>
#include <cmath>

#include "hopper_geometry.hpp"
#include "random.hpp"

namespace dem {
namespace {
// Lattice spacing over the largest diameter, and jitter amplitude over it: neighbours stay at
// least (1.05 - 2 * 0.02) d_max = 1.01 d_max apart, so no two particles start in contact.
constexpr double kSpacing = 1.05;
constexpr double kJitter = 0.02;

std::int64_t fitting(double length_m, double spacing_m) {
  return length_m < 0 ? 0 : static_cast<std::int64_t>(std::floor(length_m / spacing_m)) + 1;
}
}  // namespace

FillLattice::FillLattice(const Scene& scene) : scene_(scene) {
  const HopperSpec& h = scene.hopper;
  const double d_max = scene.particles.diameter_m * (1 + scene.particles.diameter_spread);
  spacing_m_ = kSpacing * d_max;
  jitter_m_ = kJitter * d_max;
  const double margin = 0.5 * d_max + jitter_m_ + 0.01 * d_max;
  x_start_m_ = -0.5 * h.bin_width_m + margin;
  const double x_room = h.bin_width_m - 2 * margin;
  columns_even_ = fitting(x_room, spacing_m_);
  columns_odd_ = fitting(x_room - 0.5 * spacing_m_, spacing_m_);
  z_start_m_ = HopperGeometry::transition_height_m(h) + margin;
  layers_ = fitting(h.bin_height_m - margin - z_start_m_, spacing_m_);
  if (h.thickness_boundary == ThicknessBoundary::periodic) {
    rows_y_ = std::max<std::int64_t>(1, static_cast<std::int64_t>(h.thickness_m / spacing_m_));
    y_spacing_m_ = h.thickness_m / static_cast<double>(rows_y_);
    y_start_m_ = 0.5 * y_spacing_m_;
  } else {
    const double y_room = h.thickness_m - 2 * margin;
    rows_y_ = fitting(y_room, spacing_m_);
    y_spacing_m_ = spacing_m_;
    y_start_m_ = 0.5 * (h.thickness_m - static_cast<double>(rows_y_ - 1) * spacing_m_);
  }
}

std::int64_t FillLattice::capacity() const {
  const std::int64_t odd_layers = layers_ / 2;
  return rows_y_ * (columns_even_ * (layers_ - odd_layers) + columns_odd_ * odd_layers);
}

double FillLattice::top_height_m(std::int64_t count) const {
  const std::int64_t per_two_layers = rows_y_ * (columns_even_ + columns_odd_);
  std::int64_t layer = 2 * (count / std::max<std::int64_t>(1, per_two_layers));
  if (count % per_two_layers > rows_y_ * columns_even_) ++layer;
  return z_start_m_ + static_cast<double>(layer) * spacing_m_;
}

std::vector<PlacedParticle> FillLattice::place() const {
  const std::int64_t count = scene_.particles.count;
  const double radius = 0.5 * scene_.particles.diameter_m;
  const double spread = scene_.particles.diameter_spread;
  SplitMix64 random(static_cast<std::uint64_t>(scene_.seed));
  std::vector<PlacedParticle> placed;
  placed.reserve(static_cast<std::size_t>(count));
  for (std::int64_t layer = 0; layer < layers_ && std::ssize(placed) < count; ++layer) {
    const bool odd = layer % 2 == 1;
    const std::int64_t columns = odd ? columns_odd_ : columns_even_;
    const double x0 = x_start_m_ + (odd ? 0.5 * spacing_m_ : 0);
    const double z = z_start_m_ + static_cast<double>(layer) * spacing_m_;
    for (std::int64_t column = 0; column < columns && std::ssize(placed) < count; ++column) {
      for (std::int64_t row = 0; row < rows_y_ && std::ssize(placed) < count; ++row) {
        const Vec3 position{x0 + static_cast<double>(column) * spacing_m_ + jitter_m_ * random.symmetric(),
                            y_start_m_ + static_cast<double>(row) * y_spacing_m_ +
                                jitter_m_ * random.symmetric(),
                            z + jitter_m_ * random.symmetric()};
        placed.push_back({position, radius * (1 + spread * random.symmetric())});
      }
    }
  }
  return placed;
}

}  // namespace dem

#include "fill.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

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
  // Clearance of a site from any wall: the largest radius, the jitter and 1% more. The jitter's
  // component normal to an incline is at most sqrt(2) jitter = 0.028 d_max, inside the 0.03 d_max.
  margin_m_ = 0.5 * d_max + jitter_m_ + 0.01 * d_max;
  layers_ = fitting(h.bin_height_m - 2 * margin_m_, spacing_m_);
  const double angle_rad = h.half_angle_deg * std::numbers::pi / 180;
  tan_angle_ = std::tan(angle_rad);
  cos_angle_ = std::cos(angle_rad);
  if (h.thickness_boundary == ThicknessBoundary::periodic) {
    rows_y_ = std::max<std::int64_t>(1, static_cast<std::int64_t>(h.thickness_m / spacing_m_));
    y_spacing_m_ = h.thickness_m / static_cast<double>(rows_y_);
    y_start_m_ = 0.5 * y_spacing_m_;
  } else {
    const double y_room = h.thickness_m - 2 * margin_m_;
    rows_y_ = fitting(y_room, spacing_m_);
    y_spacing_m_ = spacing_m_;
    y_start_m_ = 0.5 * (h.thickness_m - static_cast<double>(rows_y_ - 1) * spacing_m_);
  }
  for (std::int64_t i = 0; i < layers_; ++i) capacity_ += layer(i).columns * rows_y_;
}

// Layers are computed when needed, not stored: scene validation asks for the capacity of bins of
// up to 2^31 cells of one diameter.
FillLattice::Layer FillLattice::layer(std::int64_t index) const {
  const HopperSpec& h = scene_.hopper;
  const double x_room_m = h.bin_width_m - 2 * margin_m_;
  const double z = margin_m_ + static_cast<double>(index) * spacing_m_;
  // A site at height z lies (w(z) - |x|) cos(theta) from the incline's line, where
  // w(z) = W_o / 2 + z tan(theta) is the line's half-width there: the incline insets the room on
  // each side by the excess of the bin's half-width over w(z) - margin / cos(theta). This holds
  // above the incline's top as well: the obtuse corner where it meets the side wall is within
  // the margin of sites up to margin tan(theta / 2) above it. The line is nearer than the segment
  // there, so the inset is on the safe side. A flat bottom (theta = 90) is the floor z = 0, which
  // every layer clears.
  double inset_m = 0;
  if (h.half_angle_deg < 90) {
    const double wedge_half_room_m =
        0.5 * h.outlet_width_m + z * tan_angle_ - margin_m_ / cos_angle_;
    inset_m = std::max(0.0, 0.5 * x_room_m - wedge_half_room_m);
  }
  const double shift_m = index % 2 == 1 ? 0.5 * spacing_m_ : 0;
  const auto first =
      static_cast<std::int64_t>(inset_m > 0 ? std::ceil((inset_m - shift_m) / spacing_m_) : 0);
  const std::int64_t end = fitting(x_room_m - inset_m - shift_m, spacing_m_);
  return {z, -0.5 * h.bin_width_m + margin_m_ + shift_m + static_cast<double>(first) * spacing_m_,
          std::max<std::int64_t>(0, end - first)};
}

std::int64_t FillLattice::capacity() const {
  return capacity_;
}

double FillLattice::top_height_m(std::int64_t count) const {
  double top_m = margin_m_;
  for (std::int64_t i = 0; i < layers_ && count > 0; ++i) {
    const Layer l = layer(i);
    if (l.columns > 0) top_m = l.z_m;
    count -= l.columns * rows_y_;
  }
  return top_m;
}

std::vector<PlacedParticle> FillLattice::place() const {
  const std::int64_t count = scene_.particles.count;
  const double radius = 0.5 * scene_.particles.diameter_m;
  const double spread = scene_.particles.diameter_spread;
  SplitMix64 random(static_cast<std::uint64_t>(scene_.seed));
  std::vector<PlacedParticle> placed;
  placed.reserve(static_cast<std::size_t>(count));
  for (std::int64_t i = 0; i < layers_ && std::ssize(placed) < count; ++i) {
    const Layer layer = this->layer(i);
    for (std::int64_t column = 0; column < layer.columns && std::ssize(placed) < count; ++column) {
      for (std::int64_t row = 0; row < rows_y_ && std::ssize(placed) < count; ++row) {
        const Vec3 position{
            layer.x_first_m + static_cast<double>(column) * spacing_m_ +
                jitter_m_ * random.symmetric(),
            y_start_m_ + static_cast<double>(row) * y_spacing_m_ + jitter_m_ * random.symmetric(),
            layer.z_m + jitter_m_ * random.symmetric()};
        placed.push_back({position, radius * (1 + spread * random.symmetric())});
      }
    }
  }
  return placed;
}

}  // namespace dem

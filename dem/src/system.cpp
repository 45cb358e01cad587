#include "dem/system.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "dem/laws/cohesion.hpp"
#include "dem/laws/hertz_mindlin.hpp"
#include "dem/laws/linear_spring_dashpot.hpp"
#include "dem/laws/rolling_resistance.hpp"
#include "dem/laws/tangential_friction.hpp"
#include "dem/laws/walton_braun.hpp"
#include "force_kernel.hpp"
#include "neighbor_list.hpp"
#include "particle_store.hpp"
#include "state_io.hpp"
#include "text/number_text.hpp"
#include "walls.hpp"

namespace dem {
namespace {

// The number of ranges the neighbour list splits the particles into, one per thread, as an
// OpenMP loop count: `omp for schedule(static, 1)` over them gives thread t range t.
int thread_ranges(const NeighborList& list) {
  return static_cast<int>(list.thread_bounds.size()) - 1;
}

template <class Law, class Rolling>
typename Law::Params law_params(const SystemConfig& c, const ContactSpec& spec) {
  if constexpr (std::is_same_v<Law, HertzMindlin>) {
    return HertzMindlin::Params::from_material(c.youngs_modulus_pa, c.poisson_ratio,
                                               spec.restitution);
  } else {
    return Law::Params::from_material(c.normal_stiffness_n_m, spec.restitution);
  }
}

template <class Cohesion>
typename Cohesion::Params cohesion_params(const LiquidConfig& liquid, bool wall) {
  typename Cohesion::Params p;
  if constexpr (Cohesion::enabled) {
    const double r = liquid.reference_radius_m;
    const double volume_ratio = liquid.bridge_volume_m3 / (r * r * r);
    p.bridge = LiquidBridge::Params(
        liquid.surface_tension_n_m,
        wall ? MikamiCoefficients::sphere_wall(volume_ratio, liquid.contact_angle_rad)
             : MikamiCoefficients::sphere_sphere(volume_ratio, liquid.contact_angle_rad),
        liquid.rupture_distance_m());
    p.film = {liquid.viscosity_pa_s, liquid.min_gap_m};
  }
  return p;
}

template <class Law, class Rolling, class Friction, class Cohesion>
std::unique_ptr<ForceKernel> make_kernel_for(const SystemConfig& c) {
  auto params = [&c](const ContactSpec& spec) {
    ContactParams<Law, Rolling, Friction> p;
    p.law = law_params<Law, Rolling>(c, spec);
    p.friction_coefficient = spec.friction;
    if constexpr (Rolling::enabled) p.rolling.coefficient = spec.rolling_friction;
    return p;
  };
  return std::make_unique<ContactForceKernel<Law, Rolling, Cohesion, Friction>>(
      params(c.particle_particle), params(c.particle_wall),
      cohesion_params<Cohesion>(c.liquid, false), cohesion_params<Cohesion>(c.liquid, true),
      c.vector_width);
}

template <class Law, class Rolling, class Friction>
std::unique_ptr<ForceKernel> make_kernel_with_cohesion(const SystemConfig& c) {
  if (!c.liquid.wet()) return make_kernel_for<Law, Rolling, Friction, NoCohesion>(c);
  return c.liquid.viscosity_pa_s > 0
             ? make_kernel_for<Law, Rolling, Friction, PendularBridges<true>>(c)
             : make_kernel_for<Law, Rolling, Friction, PendularBridges<false>>(c);
}

template <class Law>
std::unique_ptr<ForceKernel> make_kernel_with_tangential(const SystemConfig& c) {
  const bool rolling =
      c.particle_particle.rolling_friction > 0 || c.particle_wall.rolling_friction > 0;
  if (rolling) return make_kernel_with_cohesion<Law, ConstantTorqueRolling, CoulombFriction>(c);
  const bool friction = c.particle_particle.friction > 0 || c.particle_wall.friction > 0;
  return friction ? make_kernel_with_cohesion<Law, NoRollingResistance, CoulombFriction>(c)
                  : make_kernel_with_cohesion<Law, NoRollingResistance, Frictionless>(c);
}

// The only place where the scene's model choices become types.
std::unique_ptr<ForceKernel> make_kernel(const SystemConfig& c) {
  switch (c.contact_model) {
    case ContactModel::hertz_mindlin:
      return make_kernel_with_tangential<HertzMindlin>(c);
    case ContactModel::linear_spring_dashpot:
      return make_kernel_with_tangential<LinearSpringDashpot>(c);
    case ContactModel::walton_braun:
      return make_kernel_with_tangential<WaltonBraun>(c);
  }
  return nullptr;
}

}  // namespace

struct ParticleSystem::Impl {
  SystemConfig config;
  Walls walls;
  std::unique_ptr<ForceKernel> kernel;
  ParticleStore particles;
  NeighborList list, previous_list;
  std::unique_ptr<NeighborListBuilder> builder;
  std::vector<std::uint8_t> keep;            // 0 for a particle that left and awaits removal
  const std::vector<std::uint8_t> all_kept;  // empty: every particle stays
  std::size_t pending_exits = 0;
  std::vector<std::int32_t> old_to_new;
  std::vector<std::int8_t> wrap_shift;    // by new index, for the builder
  std::vector<std::int8_t> wrap_periods;  // by index before renumbering
  std::vector<std::int32_t> order;        // new particle k is old particle order[k]
  std::vector<Exit> exits;
  OverlapMonitor monitor;
  double max_radius = 0;
  double min_radius = std::numeric_limits<double>::infinity();
  double length_y = 0;
  double periodic_length_y = 0;  // 0 when y is not periodic: images are then all 0
  std::int64_t steps = 0;
  std::int64_t rebuilds = 0;
  std::int64_t next_id = 0;
  bool forces_valid = false;
  bool rebuild_pending = true;

  explicit Impl(SystemConfig c) : config(std::move(c)), walls(config), kernel(make_kernel(config)) {
    particles.walls_per_particle = walls.count();
    particles.keeps_wall_max_overlap = config.contact_model == ContactModel::walton_braun;
    length_y = config.domain.max_m.y - config.domain.min_m.y;
    if (config.periodic_y) periodic_length_y = length_y;
  }

  void rebuild(bool particles_left) {
    ParticleStore& p = particles;
    const std::size_t n = p.size();
    wrap_periods.assign(n, 0);
    if (config.periodic_y) {
      const double y0 = config.domain.min_m.y;
      for (std::size_t i = 0; i < n; ++i) {
        const double periods = std::floor((p.y[i] - y0) / length_y);
        // A particle of a run blowing up may be anywhere, or nowhere (NaN): it stays where it is
        // for check_health to report, rather than wrap by more periods than an int8 holds.
        if (!(std::abs(periods) <= 100)) continue;
        p.y[i] -= length_y * periods;
        wrap_periods[i] = static_cast<std::int8_t>(periods);
      }
    }
    if (!builder) builder = std::make_unique<NeighborListBuilder>(config, max_radius);
    if (config.reorder_in_space) {
      builder->order_by_cell(p, particles_left ? keep : all_kept, order);
    } else if (particles_left) {
      order.clear();
      for (std::size_t i = 0; i < n; ++i) {
        if (keep[i]) order.push_back(static_cast<std::int32_t>(i));
      }
    }
    if (config.reorder_in_space || particles_left) {
      p.permute(order, old_to_new, config.threads);
      wrap_shift.resize(order.size());
      for (std::size_t k = 0; k < order.size(); ++k) wrap_shift[k] = wrap_periods[order[k]];
    } else {
      old_to_new.clear();
      wrap_shift.swap(wrap_periods);
    }
    std::swap(list, previous_list);
    builder->build(p, walls, previous_list, old_to_new, wrap_shift, list);
    std::copy(p.x.begin(), p.x.end(), p.x_built.begin());
    std::copy(p.y.begin(), p.y.end(), p.y_built.begin());
    std::copy(p.z.begin(), p.z.end(), p.z_built.begin());
    ++rebuilds;
    keep.assign(p.size(), 1);
    pending_exits = 0;
    rebuild_pending = false;
  }

  // The tangential springs advance by v_t * spring_step_s: a step's dt after a drift, 0 when
  // forces are only re-evaluated in place (after adding particles or changing walls), or each
  // re-evaluation would stretch every spring once more.
  void compute_forces(double spring_step_s) {
    kernel->compute(particles, list, walls, spring_step_s, periodic_length_y, monitor);
    forces_valid = true;
  }

  void half_kick(double half_dt) {
    if (kernel->exerts_torques()) {
      half_kick_with<true>(half_dt);
    } else {
      half_kick_with<false>(half_dt);
    }
  }

  template <bool Spins>
  void half_kick_with(double half_dt) {
    ParticleStore& p = particles;
    const double gravity_kick = config.gravity_m_s2 * half_dt;
    double *vx = p.vx.data(), *vy = p.vy.data(), *vz = p.vz.data();
    double *wx = p.wx.data(), *wy = p.wy.data(), *wz = p.wz.data();
    const double *fx = p.fx.data(), *fy = p.fy.data(), *fz = p.fz.data();
    const double *tx = p.tx.data(), *ty = p.ty.data(), *tz = p.tz.data();
    const double *inv_mass = p.inv_mass.data(), *inv_inertia = p.inv_inertia.data();
#pragma omp parallel for num_threads(config.threads) if (config.threads > 1) schedule(static, 1)
    for (int t = 0; t < thread_ranges(list); ++t) {
      const std::size_t begin = list.thread_bounds[t], end = list.thread_bounds[t + 1];
#pragma GCC ivdep
      for (std::size_t i = begin; i < end; ++i) {
        const double a = half_dt * inv_mass[i];
        vx[i] += a * fx[i];
        vy[i] += a * fy[i];
        vz[i] += a * fz[i] - gravity_kick;
        if constexpr (Spins) {
          const double b = half_dt * inv_inertia[i];
          wx[i] += b * tx[i];
          wy[i] += b * ty[i];
          wz[i] += b * tz[i];
        }
      }
    }
  }

  // Moves the particles; returns whether the neighbour list must be rebuilt. A particle that
  // falls below the sink is recorded as an exit at once and removed at the next rebuild (or at
  // the end of advance()): removing it now would renumber the particles and force a rebuild at
  // every exit, about every 17 steps of a discharge, where the skin asks for one about every 30.
  // Until then it falls on below the sink, where it can touch only other leaving particles.
  bool drift(double dt) {
    ParticleStore& p = particles;
    const std::size_t n = p.size();
    double max_displacement2 = 0;
    bool newly_below_sink = false;
    // Each particle moves alone; the maximum and the "or" do not depend on the order.
#pragma omp parallel for num_threads(config.threads) if (config.threads > 1) schedule(static, 1) \
    reduction(max                                                                                \
              : max_displacement2) reduction(||                                                  \
                                             : newly_below_sink)
    for (int t = 0; t < thread_ranges(list); ++t) {
      for (std::size_t i = list.thread_bounds[t]; i < list.thread_bounds[t + 1]; ++i) {
        p.x[i] += dt * p.vx[i];
        p.y[i] += dt * p.vy[i];
        p.z[i] += dt * p.vz[i];
        const double dx = p.x[i] - p.x_built[i];
        const double dy = p.y[i] - p.y_built[i];
        const double dz = p.z[i] - p.z_built[i];
        max_displacement2 = std::max(max_displacement2, dx * dx + dy * dy + dz * dz);
        newly_below_sink = newly_below_sink || (p.z[i] < config.sink_z_m && keep[i] != 0);
      }
    }
    if (newly_below_sink) {
      for (std::size_t i = 0; i < n; ++i) {
        if (keep[i] && p.z[i] < config.sink_z_m) {
          keep[i] = 0;
          ++pending_exits;
          exits.push_back({steps, p.id[i], p.mass[i]});
        }
      }
    }
    const double half_skin = 0.5 * config.neighbor_skin_m;
    return max_displacement2 > half_skin * half_skin;
  }

  // Calls pair(i, k, j, centre_distance_m, image_shift_y_m) for each listed pair of particle i
  // (entry k, partner j at its periodic image) and wall(i, w, closest_point) for each listed wall:
  // the walk of the neighbour list that reports and frames read, never the force loop. Nothing
  // before the first step, when there is no list yet.
  template <class Pair, class Wall>
  void for_each_listed_contact(Pair&& pair, Wall&& wall) const {
    const ParticleStore& p = particles;
    if (list.offsets.size() != p.size() + 1) return;
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (std::int32_t k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
        const std::int32_t j = list.neighbors[k];
        const double image_shift_y = list.image[k] * periodic_length_y;
        const double dx = p.x[i] - p.x[j];
        const double dy = p.y[i] - p.y[j] + image_shift_y;
        const double dz = p.z[i] - p.z[j];
        pair(i, k, j, std::sqrt(dx * dx + dy * dy + dz * dz), image_shift_y);
      }
      for (std::int32_t k = list.wall_offsets[i]; k < list.wall_offsets[i + 1]; ++k) {
        const std::size_t w = list.walls[k];
        wall(i, w, walls.closest(w, p.x[i], p.y[i], p.z[i]));
      }
    }
  }

  void step() {
    const double dt = config.time_step_s;
    half_kick(0.5 * dt);
    if (drift(dt) || rebuild_pending) rebuild(pending_exits > 0);
    compute_forces(dt);
    half_kick(0.5 * dt);
    ++steps;
  }
};

ParticleSystem::ParticleSystem(SystemConfig config)
    : impl_(std::make_unique<Impl>(std::move(config))) {}
ParticleSystem::~ParticleSystem() = default;
ParticleSystem::ParticleSystem(ParticleSystem&&) noexcept = default;
ParticleSystem& ParticleSystem::operator=(ParticleSystem&&) noexcept = default;

std::int64_t ParticleSystem::add_particle(const Vec3& position_m, const Vec3& velocity_m_s,
                                          double radius_m, double density_kg_m3,
                                          const Vec3& spin_rad_s) {
  Impl& s = *impl_;
  if (s.builder && radius_m > s.max_radius) s.builder.reset();
  const double mass = density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * radius_m * radius_m * radius_m;
  const std::int64_t id = s.next_id++;
  s.particles.push(position_m, velocity_m_s, spin_rad_s, radius_m, mass, id);
  s.max_radius = std::max(s.max_radius, radius_m);
  s.min_radius = std::min(s.min_radius, radius_m);
  s.monitor.alarm_overlap_m = s.config.max_overlap_fraction * 2 * s.min_radius;
  s.rebuild_pending = true;
  s.forces_valid = false;
  return id;
}

void ParticleSystem::advance(std::int64_t steps) {
  Impl& s = *impl_;
  if (!s.forces_valid) {
    if (s.rebuild_pending) s.rebuild(false);
    s.compute_forces(0);
  }
  for (std::int64_t k = 0; k < steps; ++k) s.step();
  // Between calls every particle that left is gone, as the accessors promise.
  if (s.pending_exits > 0) s.rebuild(true);
}

std::size_t ParticleSystem::size() const {
  return impl_->particles.size();
}
std::int64_t ParticleSystem::steps_taken() const {
  return impl_->steps;
}
std::int64_t ParticleSystem::neighbor_rebuilds() const {
  return impl_->rebuilds;
}
const SystemConfig& ParticleSystem::config() const {
  return impl_->config;
}

ParticleState ParticleSystem::particle(std::size_t i) const {
  const ParticleStore& p = impl_->particles;
  ParticleState s;
  s.position_m = {p.x[i], p.y[i], p.z[i]};
  s.velocity_m_s = {p.vx[i], p.vy[i], p.vz[i]};
  s.spin_rad_s = {p.wx[i], p.wy[i], p.wz[i]};
  s.force_n = {p.fx[i], p.fy[i], p.fz[i]};
  s.torque_nm = {p.tx[i], p.ty[i], p.tz[i]};
  s.radius_m = p.radius[i];
  s.mass_kg = p.mass[i];
  s.id = p.id[i];
  return s;
}

std::span<const double> ParticleSystem::x() const {
  return impl_->particles.x;
}
std::span<const double> ParticleSystem::y() const {
  return impl_->particles.y;
}
std::span<const double> ParticleSystem::z() const {
  return impl_->particles.z;
}
std::span<const double> ParticleSystem::vx() const {
  return impl_->particles.vx;
}
std::span<const double> ParticleSystem::vy() const {
  return impl_->particles.vy;
}
std::span<const double> ParticleSystem::vz() const {
  return impl_->particles.vz;
}
std::span<const double> ParticleSystem::radius() const {
  return impl_->particles.radius;
}
std::span<const std::int64_t> ParticleSystem::ids() const {
  return impl_->particles.id;
}

std::span<const double> ParticleSystem::wx() const {
  return impl_->particles.wx;
}
std::span<const double> ParticleSystem::wy() const {
  return impl_->particles.wy;
}
std::span<const double> ParticleSystem::wz() const {
  return impl_->particles.wz;
}

bool ParticleSystem::segment_wall_enabled(std::size_t wall) const {
  return impl_->walls.enabled(wall);
}

void ParticleSystem::set_segment_wall_enabled(std::size_t wall, bool enabled) {
  Impl& s = *impl_;
  s.walls.segment_enabled.at(wall) = enabled;
  if (!enabled) {
    const std::size_t stride = s.particles.walls_per_particle;
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      s.particles.wall_spring[i * stride + wall] = {};
      s.particles.wall_bridge[i * stride + wall] = 0;
    }
  }
  s.rebuild_pending = true;
  s.forces_valid = false;
}

void ParticleSystem::set_velocity(std::size_t index, const Vec3& v) {
  ParticleStore& p = impl_->particles;
  p.vx.at(index) = v.x;
  p.vy[index] = v.y;
  p.vz[index] = v.z;
}

double ParticleSystem::kinetic_energy_j() const {
  const ParticleStore& p = impl_->particles;
  double energy = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    energy += p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]) +
              (p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i]) / p.inv_inertia[i];
  }
  return 0.5 * energy;
}

double ParticleSystem::potential_energy_j(double reference_z_m) const {
  const ParticleStore& p = impl_->particles;
  double energy = 0;
  for (std::size_t i = 0; i < p.size(); ++i) energy += p.mass[i] * (p.z[i] - reference_z_m);
  return energy * impl_->config.gravity_m_s2;
}

double ParticleSystem::total_mass_kg() const {
  double mass = 0;
  for (double m : impl_->particles.mass) mass += m;
  return mass;
}

std::vector<Exit> ParticleSystem::take_exits() {
  std::vector<Exit> taken;
  taken.swap(impl_->exits);
  impl_->exits.reserve(taken.capacity());
  return taken;
}

std::optional<HealthIssue> ParticleSystem::check_health() {
  Impl& s = *impl_;
  const double max_overlap_fraction = s.config.max_overlap_fraction;
  const ParticleStore& p = s.particles;
  const Box& box = s.config.domain;
  const double margin = 2 * s.max_radius;
  auto issue = [&s](std::int64_t id, std::string quantity) {
    return HealthIssue{s.steps, id, std::move(quantity)};
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (double value :
         {p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i]}) {
      if (!std::isfinite(value)) return issue(p.id[i], "position, velocity or spin is not finite");
    }
    const bool outside_y =
        !s.config.periodic_y && (p.y[i] < box.min_m.y - margin || p.y[i] > box.max_m.y + margin);
    if (p.x[i] < box.min_m.x - margin || p.x[i] > box.max_m.x + margin || outside_y ||
        p.z[i] > box.max_m.z + margin) {
      return issue(p.id[i], "position (" + text::significant(p.x[i], 4) + ", " +
                                text::significant(p.y[i], 4) + ", " + text::significant(p.z[i], 4) +
                                ") m is outside the domain");
    }
  }
  OverlapMonitor& m = s.monitor;
  const double smallest_diameter = 2 * s.min_radius;
  if (m.alarmed) {
    return issue(m.alarm_particle_id,
                 "overlap " + text::significant(m.alarm_overlap / smallest_diameter, 4) +
                     " of the diameter exceeds numerics.max_overlap_fraction = " +
                     text::significant(max_overlap_fraction, 4));
  }
  return std::nullopt;
}

std::int64_t ParticleSystem::bridge_count() const {
  std::int64_t bridges = 0;
  for (std::uint8_t b : impl_->list.bridge) bridges += b;
  for (std::uint8_t b : impl_->particles.wall_bridge) bridges += b;
  return bridges;
}

namespace {

// Offsets of a list into entries of `count`: n + 1 of them, from 0, never falling, to count.
void check_offsets(const std::vector<std::int32_t>& offsets, std::size_t n, std::size_t count) {
  if (offsets.size() != n + 1 || offsets.front() != 0 ||
      static_cast<std::size_t>(offsets.back()) != count) {
    throw CorruptState("the neighbour list's offsets do not span its entries");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (offsets[i + 1] < offsets[i]) throw CorruptState("the neighbour list's offsets fall");
  }
}

void check_size(std::size_t size, std::size_t expected, const char* what) {
  if (size != expected) throw CorruptState(std::string(what) + " has the wrong length");
}

// Every field of a system's state, in order, walked by write_state and read_state alike (a
// StateWriter or a StateReader), so that no field is written without being read.
void transfer_state(auto& io, auto& s) {
  auto& p = s.particles;
  for (std::vector<double>* column : p.columns()) io.field(*column);
  io.field(p.id);
  io.field(p.wall_spring);
  io.field(p.wall_bridge);
  io.field(p.wall_max_overlap);
  io.field(s.walls.segment_enabled);
  auto& list = s.list;
  io.field(list.offsets);
  io.field(list.neighbors);
  io.field(list.image);
  io.field(list.spring);
  io.field(list.max_overlap);
  io.field(list.touching);
  io.field(list.bridge);
  io.field(list.wall_offsets);
  io.field(list.walls);
  io.field(list.thread_bounds);
  io.field(s.monitor.max_overlap_m);
  io.field(s.monitor.alarmed);
  io.field(s.monitor.alarm_particle_id);
  io.field(s.monitor.alarm_overlap);
  io.field(s.max_radius);
  io.field(s.min_radius);
  io.field(s.steps);
  io.field(s.rebuilds);
  io.field(s.next_id);
  io.field(s.forces_valid);
  io.field(s.rebuild_pending);
}

}  // namespace

void ParticleSystem::write_state(StateWriter& out) const {
  // advance() returns with every exit removed, so nothing waits in keep or exits.
  transfer_state(out, *impl_);
}

void ParticleSystem::read_state(StateReader& in) {
  Impl& s = *impl_;
  transfer_state(in, s);
  ParticleStore& p = s.particles;
  NeighborList& list = s.list;

  // Every index the kernel and the builder will follow is checked, so that no state, however
  // damaged, reads outside the particles or the walls.
  const std::size_t n = p.x.size();
  for (std::vector<double>* column : p.columns())
    check_size(column->size(), n, "a particle column");
  check_size(p.id.size(), n, "the particle ids");
  const std::size_t wall_slots = n * p.walls_per_particle;
  check_size(p.wall_spring.size(), wall_slots, "the wall springs");
  check_size(p.wall_bridge.size(), wall_slots, "the wall bridges");
  check_size(p.wall_max_overlap.size(), p.keeps_wall_max_overlap ? wall_slots : 0,
             "the wall overlaps");
  check_size(s.walls.segment_enabled.size(), s.walls.segments.size(), "the walls' states");
  const std::size_t pairs = list.neighbors.size();
  check_offsets(list.offsets, n, pairs);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::int32_t k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
      if (list.neighbors[k] <= static_cast<std::int32_t>(i) ||
          static_cast<std::size_t>(list.neighbors[k]) >= n) {
        throw CorruptState("the neighbour list names a particle out of order or range");
      }
    }
  }
  check_size(list.image.size(), pairs, "the pair images");
  check_size(list.spring.size(), pairs, "the pair springs");
  check_size(list.max_overlap.size(), p.keeps_wall_max_overlap ? pairs : 0, "the pair overlaps");
  check_size(list.touching.size(), pairs, "the pair contacts");
  check_size(list.bridge.size(), pairs, "the pair bridges");
  // Flags the kernel compares as numbers (a pair that touched and no longer does is one whose
  // byte exceeds its contact's): anything but 0 or 1 would misread a contact's history.
  const auto is_flag = [](std::uint8_t b) { return b <= 1; };
  if (!std::all_of(list.touching.begin(), list.touching.end(), is_flag) ||
      !std::all_of(list.bridge.begin(), list.bridge.end(), is_flag) ||
      !std::all_of(p.wall_bridge.begin(), p.wall_bridge.end(), is_flag)) {
    throw CorruptState("a contact or bridge flag is neither 0 nor 1");
  }
  check_offsets(list.wall_offsets, n, list.walls.size());
  for (std::uint8_t w : list.walls) {
    if (w >= s.walls.count()) throw CorruptState("the neighbour list names a wall out of range");
  }
  if (list.thread_bounds.size() != static_cast<std::size_t>(std::max(1, s.config.threads)) + 1 ||
      list.thread_bounds.front() != 0 || list.thread_bounds.back() != n ||
      !std::is_sorted(list.thread_bounds.begin(), list.thread_bounds.end())) {
    throw CorruptState("the threads' particle ranges do not span the particles");
  }
  if (n > 0 && !(s.min_radius > 0 && s.max_radius >= s.min_radius && std::isfinite(s.max_radius))) {
    throw CorruptState("the particle radii's bounds are not positive and finite");
  }
  // The values the builder turns into cell indices and the kernel divides by: finite, positions
  // within the domain's margin (as check_health requires of a running system), radii within the
  // recorded bounds, masses and inertias positive.
  const Box& box = s.config.domain;
  // check_health's margin, or the skin: as far as a particle drifts between two rebuilds.
  const double margin = std::max(2 * s.max_radius, s.config.neighbor_skin_m);
  for (std::vector<double>* column : p.columns()) {
    for (double value : *column) {
      if (!std::isfinite(value)) throw CorruptState("a particle value is not finite");
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    // A periodic y is wrapped at rebuilds, so between them it strays no further than the others.
    const bool inside = p.x[i] >= box.min_m.x - margin && p.x[i] <= box.max_m.x + margin &&
                        p.y[i] >= box.min_m.y - margin && p.y[i] <= box.max_m.y + margin &&
                        p.z[i] >= box.min_m.z - margin && p.z[i] <= box.max_m.z + margin;
    if (!inside) throw CorruptState("a particle lies outside the domain");
    if (!(p.radius[i] >= s.min_radius && p.radius[i] <= s.max_radius && p.mass[i] > 0 &&
          p.inv_mass[i] > 0 && p.inv_inertia[i] > 0)) {
      throw CorruptState("a particle's radius, mass or inertia is out of range");
    }
  }
  for (const Vec3& spring : p.wall_spring) {
    if (!std::isfinite(spring.x) || !std::isfinite(spring.y) || !std::isfinite(spring.z)) {
      throw CorruptState("a wall spring is not finite");
    }
  }
  for (const Vec3& spring : list.spring) {
    if (!std::isfinite(spring.x) || !std::isfinite(spring.y) || !std::isfinite(spring.z)) {
      throw CorruptState("a pair spring is not finite");
    }
  }
  list.build_id = next_list_build_id();
  s.previous_list = NeighborList{};
  s.builder.reset();
  s.keep.assign(n, 1);
  s.pending_exits = 0;
  s.exits.clear();
  s.monitor.alarm_overlap_m = s.config.max_overlap_fraction * 2 * s.min_radius;
}

double LiquidConfig::rupture_distance_m() const {
  return wet() ? dem::rupture_distance_m(bridge_volume_m3, contact_angle_rad) : 0;
}

double ParticleSystem::max_overlap_fraction_seen() const {
  return impl_->min_radius > 0 ? impl_->monitor.max_overlap_m / (2 * impl_->min_radius) : 0;
}

OverlapStatistics ParticleSystem::overlap_statistics() const {
  const ParticleStore& p = impl_->particles;
  OverlapStatistics stats;
  double sum = 0;
  auto record = [&stats, &sum](double overlap, double smaller_diameter) {
    const double fraction = overlap / smaller_diameter;
    ++stats.contacts;
    sum += fraction;
    stats.max_fraction = std::max(stats.max_fraction, fraction);
  };
  impl_->for_each_listed_contact(
      [&](std::size_t i, std::int32_t, std::int32_t j, double distance_m, double) {
        const double overlap = p.radius[i] + p.radius[j] - distance_m;
        if (overlap > 0) record(overlap, 2 * std::min(p.radius[i], p.radius[j]));
      },
      [&](std::size_t i, std::size_t, const WallContactPoint& c) {
        const double overlap = p.radius[i] - c.distance_m;
        if (overlap > 0) record(overlap, 2 * p.radius[i]);
      });
  if (stats.contacts > 0) stats.mean_fraction = sum / static_cast<double>(stats.contacts);
  return stats;
}

double ParticleSystem::pair_capillary_force_n(double gap_m, double effective_radius_m) const {
  return impl_->kernel->pair_capillary_force_n(gap_m, effective_radius_m);
}

double ParticleSystem::wall_capillary_force_n(double gap_m, double radius_m,
                                              double edge_curvature_1_m) const {
  return impl_->kernel->wall_capillary_force_n(gap_m, radius_m, edge_curvature_1_m);
}

ContactSnapshot ParticleSystem::contact_snapshot() const {
  const Impl& s = *impl_;
  const ParticleStore& p = s.particles;
  ContactSnapshot snapshot;
  snapshot.contacts.assign(p.size(), 0);
  const bool wet = s.config.liquid.wet();
  s.for_each_listed_contact(
      [&](std::size_t i, std::int32_t k, std::int32_t j, double distance_m, double image_shift_y) {
        const double gap = distance_m - p.radius[i] - p.radius[j];
        if (gap < 0) ++snapshot.contacts[i], ++snapshot.contacts[j];
        if (!wet || !s.list.bridge[k]) return;
        const double effective_radius = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
        snapshot.bridges.push_back({static_cast<std::int32_t>(i),
                                    j,
                                    {p.x[j], p.y[j] - image_shift_y, p.z[j]},
                                    pair_capillary_force_n(gap, effective_radius)});
      },
      [&](std::size_t i, std::size_t w, const WallContactPoint& c) {
        if (c.distance_m < p.radius[i]) ++snapshot.contacts[i];
        if (!wet || !p.wall_bridge[i * p.walls_per_particle + w]) return;
        const Vec3 centre{p.x[i], p.y[i], p.z[i]};
        snapshot.bridges.push_back({static_cast<std::int32_t>(i), -1,
                                    centre - c.distance_m * c.normal,
                                    wall_capillary_force_n(c.distance_m - p.radius[i], p.radius[i],
                                                           c.edge_curvature_1_m)});
      });
  return snapshot;
}

}  // namespace dem

// A system of spheres among static walls, advanced by velocity Verlet: the DEM engine under the
// hopper simulation, usable alone for verification cases (a bounce, an impact, a slide).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dem/scene.hpp"
#include "dem/vec3.hpp"

namespace dem {

class StateWriter;
class StateReader;

// A wall segment in the xz-plane from (x0, z0) to (x1, z1), extruded along y: the hopper's side,
// inclined and gate walls. Its particles live to the left of the direction start -> end (a
// region's boundary runs counter-clockwise, seen with x to the right and z up); they touch its
// face or, past its ends, its edges. Its back face repels too, but holds no liquid bridge.
struct SegmentWall {
  double x0_m = 0, z0_m = 0, x1_m = 0, z1_m = 0;
  // The curvature 1/rho of the wall's edge at its start and at its end, 1/m, for the liquid bridge
  // a particle holds to it there (laws/lip_bridge.hpp): 0 bridges as a face does; infinite is a
  // sharp edge, which holds none.
  double start_edge_curvature_1_m = 0, end_edge_curvature_1_m = 0;
};

// A plane y = y_m whose particles live on the side normal_y (+1 or -1) points to.
struct PlaneWallY {
  double y_m = 0;
  double normal_y = 1;
};

struct Box {
  Vec3 min_m, max_m;
};

// Pendular liquid bridges between surfaces that have touched (docs/physics.md, Wet cohesion); dry
// when surface_tension_n_m is 0.
struct LiquidConfig {
  double surface_tension_n_m = 0;
  double contact_angle_rad = 0;
  double bridge_volume_m3 = 0;
  double reference_radius_m = 0;  // where the regression's V* = V/R^3 is evaluated
  double viscosity_pa_s = 0;      // 0: no squeeze film
  double min_gap_m = 0;           // h_min of the squeeze film

  bool wet() const { return surface_tension_n_m > 0; }
  double rupture_distance_m() const;  // 0 when dry
};

enum class VectorWidth { baseline, best };

struct SystemConfig {
  ContactModel contact_model = ContactModel::hertz_mindlin;
  double youngs_modulus_pa = 0;
  double poisson_ratio = 0;
  double normal_stiffness_n_m = 0;
  ContactSpec particle_particle;
  ContactSpec particle_wall;
  LiquidConfig liquid;

  double gravity_m_s2 = 0;  // along -z
  double time_step_s = 0;
  double neighbor_skin_m = 0;
  // The domain the cell grid covers. A particle outside it is reported by check_health.
  Box domain;
  // Periodic along y over [domain.min.y, domain.max.y] when true.
  bool periodic_y = false;
  std::vector<SegmentWall> segment_walls;
  std::vector<PlaneWallY> plane_walls;
  // A particle whose centre falls below this height is removed and recorded as an exit.
  double sink_z_m = -1e300;
  // An overlap above this fraction of the smallest diameter present is reported by check_health.
  double max_overlap_fraction = 0.05;
  // Renumber the particles in the order of the neighbour grid's cells at every rebuild, so that
  // the pair loop finds each particle's partners near it in memory as the bed flows. Indices
  // then change at rebuilds (ids do not); off, they change only when particles leave.
  bool reorder_in_space = false;
  // The vector instructions the contact law may use: `best` takes AVX2 where the processor has
  // it. Both give the same results to the bit (tested); `baseline` is there to show that.
  VectorWidth vector_width = VectorWidth::best;
  // Threads that share each step (>= 1). A run is deterministic for a given count; another count
  // sums the forces on a particle in another order, so its bits differ.
  int threads = 1;
};

struct ParticleState {
  Vec3 position_m, velocity_m_s, spin_rad_s;
  Vec3 force_n, torque_nm;  // from contacts at the last force evaluation (gravity excluded)
  double radius_m = 0, mass_kg = 0;
  std::int64_t id = 0;
};

struct Exit {
  std::int64_t step = 0;  // the step during which the particle crossed the sink
  std::int64_t id = 0;
  double mass_kg = 0;
};

struct HealthIssue {
  std::int64_t step = 0;
  std::int64_t particle_id = 0;
  std::string quantity;  // what failed, with its value and the limit
};

// What a frame shows of the contacts (vtk.hpp), computed on request from the neighbour list, never
// in the step loop.
struct ContactSnapshot {
  // Touching particles and walls of each particle, by index.
  std::vector<std::int32_t> contacts;
  struct Bridge {
    std::int32_t particle = 0;
    std::int32_t other_particle = -1;  // -1: the bridge holds to a wall
    // The other particle's centre (its periodic image nearest the particle), or the wall's point
    // closest to the particle's centre, m.
    Vec3 other_end_m;
    // The capillary attraction (laws/liquid_bridge.hpp, with laws/lip_bridge.hpp on a lip), N;
    // the squeeze film's share, which depends on the approach speed, is not in it.
    double capillary_force_n = 0;
  };
  std::vector<Bridge> bridges;
};

struct OverlapStatistics {
  std::int64_t contacts = 0;
  double mean_fraction = 0;  // overlap over the smaller diameter of the pair
  double max_fraction = 0;
};

class ParticleSystem {
 public:
  explicit ParticleSystem(SystemConfig config);
  ~ParticleSystem();
  ParticleSystem(ParticleSystem&&) noexcept;
  ParticleSystem& operator=(ParticleSystem&&) noexcept;

  // Returns the particle's id (its insertion order).
  std::int64_t add_particle(const Vec3& position_m, const Vec3& velocity_m_s, double radius_m,
                            double density_kg_m3, const Vec3& spin_rad_s = {});
  void advance(std::int64_t steps);

  std::size_t size() const;
  std::int64_t steps_taken() const;
  std::int64_t neighbor_rebuilds() const;
  const SystemConfig& config() const;
  ParticleState particle(std::size_t index) const;
  // Index order may change when particles leave; ids do not.
  std::span<const double> x() const;
  std::span<const double> y() const;
  std::span<const double> z() const;
  std::span<const double> vx() const;
  std::span<const double> vy() const;
  std::span<const double> vz() const;
  std::span<const double> radius() const;
  std::span<const std::int64_t> ids() const;
  std::span<const double> wx() const;  // angular velocity, rad/s
  std::span<const double> wy() const;
  std::span<const double> wz() const;

  void set_segment_wall_enabled(std::size_t wall, bool enabled);
  bool segment_wall_enabled(std::size_t wall) const;
  // For set-ups and tests: replaces a particle's velocity, m/s.
  void set_velocity(std::size_t index, const Vec3& velocity_m_s);

  double kinetic_energy_j() const;  // translational + rotational
  double potential_energy_j(double reference_z_m) const;
  double total_mass_kg() const;

  // Exits since the last take_exits().
  std::vector<Exit> take_exits();

  // NaN or infinite state, a particle outside the domain, or an overlap above
  // config().max_overlap_fraction seen since the last check.
  std::optional<HealthIssue> check_health();
  // Largest overlap seen since construction, as a fraction of the smallest diameter present.
  double max_overlap_fraction_seen() const;
  OverlapStatistics overlap_statistics() const;
  ContactSnapshot contact_snapshot() const;
  // The capillary attraction of a bridge at surface gap h between two particles of effective
  // radius R* = R_i R_j / (R_i + R_j), or between a particle of radius R and a wall whose edge has
  // the given curvature (0 on a face), N; 0 when dry (laws/liquid_bridge.hpp, laws/lip_bridge.hpp).
  double pair_capillary_force_n(double gap_m, double effective_radius_m) const;
  double wall_capillary_force_n(double gap_m, double radius_m, double edge_curvature_1_m) const;
  // Live liquid bridges: particle-particle and particle-wall.
  std::int64_t bridge_count() const;

  // The whole state between two advance() calls (particles, the gate's state, the contact and
  // bridge histories, the neighbour list and the counters), for checkpoints. read_state takes
  // what write_state wrote for a system of the same config and throws CorruptState (state_io.hpp)
  // for anything it cannot trust, leaving this system unusable.
  void write_state(StateWriter& out) const;
  void read_state(StateReader& in);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dem

// The pair and wall loops, written once and instantiated per combination of laws: the inner loop
// carries no branch on the physics model and no virtual call. A dry instantiation (NoCohesion)
// compiles to the loop without any bridge state, a frictionless one (Frictionless) to the loop
// without spins, springs or torques.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "block_exp.hpp"
#include "dem/laws/cohesion.hpp"
#include "dem/laws/contact.hpp"
#include "dem/laws/lip_bridge.hpp"
#include "neighbor_list.hpp"
#include "pair_geometry.hpp"
#include "particle_store.hpp"
#include "walls.hpp"

namespace dem {

// Watches overlaps inside the loops at the cost of one compare per contact.
struct OverlapMonitor {
  double alarm_overlap_m = 0;  // an overlap above this is reported
  double max_overlap_m = 0;    // since construction
  bool alarmed = false;
  std::int64_t alarm_particle_id = 0;
  double alarm_overlap = 0;

  // Takes in what another monitor (a thread's, of the same step) saw after this one.
  void merge(const OverlapMonitor& later) {
    if (later.max_overlap_m > max_overlap_m) max_overlap_m = later.max_overlap_m;
    if (later.alarmed && !alarmed) {
      alarmed = true;
      alarm_particle_id = later.alarm_particle_id;
      alarm_overlap = later.alarm_overlap;
    }
  }

  void observe(double overlap_m, std::int64_t particle_id) {
    if (overlap_m > max_overlap_m) max_overlap_m = overlap_m;
    if (overlap_m > alarm_overlap_m && !alarmed) {
      alarmed = true;
      alarm_particle_id = particle_id;
      alarm_overlap = overlap_m;
    }
  }
};

inline bool processor_has_avx2() {
#if defined(__x86_64__)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

// The force and torque columns, through pointers held in registers (see PositionColumns).
struct ForceColumns {
  double *fx, *fy, *fz, *tx, *ty, *tz;
  explicit ForceColumns(ParticleStore& p)
      : fx(p.fx.data()),
        fy(p.fy.data()),
        fz(p.fz.data()),
        tx(p.tx.data()),
        ty(p.ty.data()),
        tz(p.tz.data()) {}
};

class ForceKernel {
 public:
  virtual ~ForceKernel() = default;
  // Overwrites the particles' contact forces and torques; tangential springs advance by
  // v_t * dt.
  virtual void compute(ParticleStore& p, NeighborList& list, const Walls& walls, double dt,
                       double periodic_length_y_m, OverlapMonitor& monitor) const = 0;
  // False when no contact can exert a torque: the spins are then constant.
  virtual bool exerts_torques() const = 0;
  // The capillary attraction of a live bridge at surface gap h, N (0 when dry): for frames, which
  // show each bridge's force, not for the loop, which sums it with the squeeze film.
  virtual double pair_capillary_force_n(double gap_m, double effective_radius_m) const = 0;
  virtual double wall_capillary_force_n(double gap_m, double radius_m,
                                        double edge_curvature_1_m) const = 0;
};

template <class Law, class Rolling, class Cohesion, class Friction>
class ContactForceKernel final : public ForceKernel {
 public:
  using Params = ContactParams<Law, Rolling, Friction>;
  using CohesionParams = typename Cohesion::Params;

  ContactForceKernel(Params particle_particle, Params particle_wall,
                     CohesionParams cohesion_particle_particle,
                     CohesionParams cohesion_particle_wall, VectorWidth width)
      : particle_particle_(particle_particle),
        particle_wall_(particle_wall),
        cohesion_particle_particle_(cohesion_particle_particle),
        cohesion_particle_wall_(cohesion_particle_wall),
        wide_vectors_(width == VectorWidth::best && processor_has_avx2()) {}

  bool exerts_torques() const override { return Friction::enabled; }

  double pair_capillary_force_n(double gap_m, double effective_radius_m) const override {
    if constexpr (Cohesion::enabled) {
      return LiquidBridge::force_n(cohesion_particle_particle_.bridge, gap_m,
                                   Cohesion::pair_bridge_radius_m(effective_radius_m));
    }
    return 0;
  }

  double wall_capillary_force_n(double gap_m, double radius_m,
                                double edge_curvature_1_m) const override {
    if constexpr (Cohesion::enabled) {
      return LiquidBridge::force_n(cohesion_particle_wall_.bridge, gap_m, radius_m) *
             lip_bridge_factor(radius_m, edge_curvature_1_m);
    }
    return 0;
  }

  void compute(ParticleStore& p, NeighborList& list, const Walls& walls, double dt,
               double periodic_length_y_m, OverlapMonitor& monitor) const override {
    if (list.build_id != chunks_build_id_) {
      split_into_chunks(list);
      chunks_build_id_ = list.build_id;
    }
    const auto work = [&](Chunk& c) {
      if (!c.spill_known) c.find_spill_end(list);
      c.begin_step(p, monitor.alarm_overlap_m);
      collect_touching_pairs(c, p, list, periodic_length_y_m);
      for (std::size_t first = 0; first < c.touching_count; first += ContactBlock::kSize) {
        const int count =
            static_cast<int>(std::min<std::size_t>(ContactBlock::kSize, c.touching_count - first));
        gather_block(c, p, list, first, count, periodic_length_y_m);
        evaluate_block(c.block, count, dt);
        scatter_block(c, p, list, first, count);
      }
      compute_wall_contacts(c, p, list, walls, dt);
      if constexpr (Cohesion::enabled) compute_stretched_bridges(c, p, list, periodic_length_y_m);
    };
    const int threads = static_cast<int>(chunks_.size());
    if (threads == 1) {
      work(chunks_[0]);
    } else {
#pragma omp parallel num_threads(threads)
      {
#pragma omp for schedule(static, 1)
        for (int t = 0; t < threads; ++t) work(chunks_[t]);
          // The forces that earlier chunks' pairs put on a chunk's particles, added by its own
          // thread in the chunks' order: the result depends on the thread count only.
#pragma omp for schedule(static, 1)
        for (int u = 1; u < threads; ++u) {
          for (int t = 0; t < u; ++t) chunks_[u].add_spill_of(chunks_[t], p);
        }
      }
    }
    for (const Chunk& c : chunks_) monitor.merge(c.monitor);
  }

 private:
  struct ListedPair {
    std::int32_t particle;  // i
    std::int32_t entry;     // its pair's index in the neighbour list
  };

  // Touching pairs' inputs and results as arrays, a block at a time: the contact law then runs as
  // a loop without indirection or branches, which the compiler turns into vector code (two
  // contacts per instruction on any x86-64, four with AVX2), and whose independent iterations
  // the processor overlaps instead of waiting on one contact's chain of square roots. A block
  // stays in the L1 cache between its gather, its evaluation and its scatter.
  struct ContactBlock {
    static constexpr int kSize = 64;
    // In: separation x_i - x_j (m), radii (m), masses (kg), velocities (m/s), spins (rad/s).
    double dx[kSize], dy[kSize], dz[kSize], distance2[kSize];
    double radius_i[kSize], radius_j[kSize], mass_i[kSize], mass_j[kSize];
    double vx_i[kSize], vy_i[kSize], vz_i[kSize], vx_j[kSize], vy_j[kSize], vz_j[kSize];
    double wx_i[kSize], wy_i[kSize], wz_i[kSize], wx_j[kSize], wy_j[kSize], wz_j[kSize];
    // In and out: the tangential spring, m; the largest overlap so far, m, for a law with history
    // only (the others' blocks stay the size they were, for the L1 cache).
    double spring_x[kSize], spring_y[kSize], spring_z[kSize];
    struct NoHistory {};
    [[no_unique_address]] std::conditional_t<Law::has_history, std::array<double, kSize>, NoHistory>
        max_overlap;
    // Out: force on i (N; j gets its opposite), torques on i and j (N m), overlap (m).
    double fx[kSize], fy[kSize], fz[kSize];
    double tx_i[kSize], ty_i[kSize], tz_i[kSize], tx_j[kSize], ty_j[kSize], tz_j[kSize];
    double overlap[kSize];
  };

  // The stretched bridges (separated surfaces, a live bridge) a block at a time, for the same
  // reason: the bridge's force runs as vector code, its exponentials a block at once.
  struct BridgeBlock {
    static constexpr int kSize = 64;
    // In: separation x_i - x_j (m), radii (m), velocities (m/s).
    double dx[kSize], dy[kSize], dz[kSize], distance2[kSize];
    double radius_i[kSize], radius_j[kSize];
    double vx_i[kSize], vy_i[kSize], vz_i[kSize], vx_j[kSize], vy_j[kSize], vz_j[kSize];
    // Between the two halves: surface gap (m), unit normal, R* (m), normal speed (m/s), the
    // exponent and then its exponential.
    double gap[kSize], nx[kSize], ny[kSize], nz[kSize], effective_radius[kSize];
    double normal_speed[kSize], decay[kSize];
    // Out: force on i (N; j gets its opposite); the scatter skips a bridge that ruptured.
    double fx[kSize], fy[kSize], fz[kSize];
  };

  // One thread's share of a step: the particles [begin, end) and their pairs (i, j > i). Forces
  // and torques on its own particles go straight into the store; those on a later chunk's
  // particles j (in [end, spill_end)) go to its spill arrays and are added after the threads
  // join, so no two threads write one value. With particles renumbered by cell, a chunk is a slab
  // of space and its spill a thin layer beyond it.
  struct Chunk {
    std::size_t begin = 0, end = 0, spill_end = 0;
    bool spill_known = false;  // spill_end is found by the chunk's own thread, once per list
    std::vector<double> spill_fx, spill_fy, spill_fz, spill_tx, spill_ty, spill_tz;
    // The first touching_count (stretched_count) entries are this step's; the vectors only grow,
    // so that no step value-initialises entries it is about to overwrite.
    std::vector<ListedPair> touching;
    std::vector<ListedPair> stretched_bridges;
    std::size_t touching_count = 0, stretched_count = 0;
    ContactBlock block;
    BridgeBlock bridges;
    OverlapMonitor monitor;

    void begin_step(ParticleStore& p, double alarm_overlap_m) {
      for (auto* column : {&p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz}) {
        std::fill(column->begin() + begin, column->begin() + end, 0.0);
      }
      for (auto* column : spill_columns()) column->assign(spill_end - end, 0.0);
      monitor = OverlapMonitor{};
      monitor.alarm_overlap_m = alarm_overlap_m;
    }
    std::array<std::vector<double>*, 6> spill_columns() {
      return {&spill_fx, &spill_fy, &spill_fz, &spill_tx, &spill_ty, &spill_tz};
    }
    void add_force(const ForceColumns& f, std::size_t j, double x, double y, double z) {
      if (j < end) {
        f.fx[j] += x, f.fy[j] += y, f.fz[j] += z;
      } else {
        spill_fx[j - end] += x, spill_fy[j - end] += y, spill_fz[j - end] += z;
      }
    }
    void add_torque(const ForceColumns& f, std::size_t j, double x, double y, double z) {
      if (j < end) {
        f.tx[j] += x, f.ty[j] += y, f.tz[j] += z;
      } else {
        spill_tx[j - end] += x, spill_ty[j - end] += y, spill_tz[j - end] += z;
      }
    }
    // One past the last particle a pair of this chunk reaches.
    void find_spill_end(const NeighborList& list) {
      for (std::int32_t k = list.offsets[begin]; k < list.offsets[end]; ++k) {
        spill_end = std::max(spill_end, static_cast<std::size_t>(list.neighbors[k]) + 1);
      }
      spill_known = true;
    }
    void add_spill_of(const Chunk& earlier, ParticleStore& p) const {
      const std::size_t first = std::max(begin, earlier.end),
                        last = std::min(end, earlier.spill_end);
      for (std::size_t j = first; j < last; ++j) {
        const std::size_t s = j - earlier.end;
        p.fx[j] += earlier.spill_fx[s], p.fy[j] += earlier.spill_fy[s],
            p.fz[j] += earlier.spill_fz[s];
        p.tx[j] += earlier.spill_tx[s], p.ty[j] += earlier.spill_ty[s],
            p.tz[j] += earlier.spill_tz[s];
      }
    }
  };

  // One chunk per thread, over the list's split of the particles, which the integrator shares.
  void split_into_chunks(const NeighborList& list) const {
    const std::size_t threads = list.thread_bounds.size() - 1;
    chunks_.resize(threads);
    for (std::size_t t = 0; t < threads; ++t) {
      Chunk& c = chunks_[t];
      c.begin = list.thread_bounds[t];
      c.end = list.thread_bounds[t + 1];
      // One thread owns every partner: nothing to spill, and no pass over the list to learn so.
      // Otherwise the chunk's own thread finds its spill at the next step.
      c.spill_end = c.end;
      c.spill_known = threads == 1;
    }
  }

  // The first pass: which listed pairs touch, and in a wet scene which separated ones may hold a
  // bridge, each appended without a branch (whether a listed pair touches follows no pattern the
  // processor could predict). A pair that has just separated loses its spring: the only branch,
  // and one that is rarely taken.
  void collect_touching_pairs(Chunk& c, const ParticleStore& p, NeighborList& list,
                              double periodic_length_y_m) const {
    const auto listed = static_cast<std::size_t>(list.offsets[c.end] - list.offsets[c.begin]);
    if (c.touching.size() < listed) c.touching.resize(listed);
    if constexpr (Cohesion::enabled) {
      if (c.stretched_bridges.size() < listed) c.stretched_bridges.resize(listed);
    }
    const PositionColumns columns(p);
    const std::int32_t* neighbors = list.neighbors.data();
    const std::int8_t* image = list.image.data();
    std::uint8_t* was_touching = list.touching.data();
    const std::uint8_t* bridged = list.bridge.data();
    ListedPair* touching_pairs = c.touching.data();
    ListedPair* stretched_pairs = c.stretched_bridges.data();
    std::size_t touching = 0, stretched = 0;
    for (std::size_t i = c.begin; i < c.end; ++i) {
      const PairOrigin origin(columns, i);
      const std::int32_t first = list.offsets[i], last = list.offsets[i + 1];
      for (std::int32_t k = first; k < last; ++k) {
        const PairSeparation s =
            pair_separation(origin, columns, neighbors[k], image[k], periodic_length_y_m);
        const bool in_contact = s.touching();
        const ListedPair pair{static_cast<std::int32_t>(i), k};
        touching_pairs[touching] = pair;
        touching += in_contact;
        if constexpr (Friction::enabled || Law::has_history) {
          // One compare (it touched, now it does not): `was && !now` compiles to a branch on
          // whether it touched before, which is as unpredictable as whether it touches now.
          const bool separated_now = was_touching[k] > static_cast<std::uint8_t>(in_contact);
          was_touching[k] = in_contact;
          if (separated_now) {
            if constexpr (Friction::enabled) list.spring[k] = Vec3{};
            if constexpr (Law::has_history) list.max_overlap[k] = 0;
          }
        }
        if constexpr (Cohesion::enabled) {
          stretched_pairs[stretched] = pair;
          // `&`, not `&&`: a short circuit would branch on whether the pair touches.
          stretched += static_cast<std::size_t>(!in_contact) &
                       static_cast<std::size_t>(
                           Cohesion::may_hold_bridge(bridged[k] != 0, s.at_or_inside_contact()));
        }
      }
    }
    c.touching_count = touching;
    c.stretched_count = stretched;
  }

  void gather_block(Chunk& c, const ParticleStore& p, const NeighborList& list, std::size_t first,
                    int count, double periodic_length_y_m) const {
    ContactBlock& b = c.block;
    for (int t = 0; t < count; ++t) {
      const auto i = static_cast<std::size_t>(c.touching[first + t].particle);
      const std::int32_t k = c.touching[first + t].entry;
      const std::int32_t j = list.neighbors[k];
      const PairSeparation s = pair_separation(p, i, j, list.image[k], periodic_length_y_m);
      b.dx[t] = s.dx, b.dy[t] = s.dy, b.dz[t] = s.dz, b.distance2[t] = s.distance2;
      b.radius_i[t] = p.radius[i], b.radius_j[t] = p.radius[j];
      b.mass_i[t] = p.mass[i], b.mass_j[t] = p.mass[j];
      b.vx_i[t] = p.vx[i], b.vy_i[t] = p.vy[i], b.vz_i[t] = p.vz[i];
      b.vx_j[t] = p.vx[j], b.vy_j[t] = p.vy[j], b.vz_j[t] = p.vz[j];
      if constexpr (Friction::enabled) {
        b.wx_i[t] = p.wx[i], b.wy_i[t] = p.wy[i], b.wz_i[t] = p.wz[i];
        b.wx_j[t] = p.wx[j], b.wy_j[t] = p.wy[j], b.wz_j[t] = p.wz[j];
        const Vec3& spring = list.spring[k];
        b.spring_x[t] = spring.x, b.spring_y[t] = spring.y, b.spring_z[t] = spring.z;
      }
      if constexpr (Law::has_history) b.max_overlap[t] = list.max_overlap[k];
    }
  }

  // The same loop compiled twice: for the x86-64 baseline (SSE2) and for AVX2, chosen once by
  // the processor. Both give the same bits: each lane does the scalar operations in the scalar
  // order (no fused multiply-add, no reassociation), so a result does not depend on the host.
  void evaluate_block(ContactBlock& b, int count, double dt) const {
#if defined(__x86_64__)
    if (wide_vectors_) {
      evaluate_block_avx2(b, count, dt);
      return;
    }
#endif
    evaluate_block_baseline(b, count, dt);
  }
  void evaluate_block_baseline(ContactBlock& b, int count, double dt) const {
    evaluate_block_loop(b, count, dt);
  }
#if defined(__x86_64__)
  [[gnu::target("avx2")]] void evaluate_block_avx2(ContactBlock& b, int count, double dt) const {
    evaluate_block_loop(b, count, dt);
  }
#endif

  [[gnu::always_inline]] inline void evaluate_block_loop(ContactBlock& b, int count,
                                                         double dt) const {
    const Params params = particle_particle_;
    const CohesionParams cohesion = cohesion_particle_particle_;
    for (int t = 0; t < count; ++t) {
      PairSeparation s;
      s.dx = b.dx[t], s.dy = b.dy[t], s.dz = b.dz[t], s.distance2 = b.distance2[t];
      s.contact_distance = b.radius_i[t] + b.radius_j[t];
      const ContactGeometry g = pair_contact_geometry(s, std::sqrt(s.distance2), b.radius_i[t],
                                                      b.radius_j[t], b.mass_i[t], b.mass_j[t]);
      const Vec3 vi{b.vx_i[t], b.vy_i[t], b.vz_i[t]};
      const Vec3 vj{b.vx_j[t], b.vy_j[t], b.vz_j[t]};
      Vec3 wi{}, wj{}, spring{};
      if constexpr (Friction::enabled) {
        wi = {b.wx_i[t], b.wy_i[t], b.wz_i[t]};
        wj = {b.wx_j[t], b.wy_j[t], b.wz_j[t]};
        spring = {b.spring_x[t], b.spring_y[t], b.spring_z[t]};
      }
      double max_overlap_m = 0;
      if constexpr (Law::has_history) max_overlap_m = b.max_overlap[t];
      const ContactResult r =
          evaluate_contact(g, ContactMotion{vi, vj, wi, wj}, params, dt, spring, max_overlap_m);
      if constexpr (Law::has_history) b.max_overlap[t] = max_overlap_m;
      Vec3 force = r.force_on_i;
      if constexpr (Cohesion::enabled) {
        force += Cohesion::touching_normal_force_n(
                     cohesion, Cohesion::pair_bridge_radius_m(g.effective_radius_m),
                     g.effective_radius_m, dot(vi - vj, g.normal)) *
                 g.normal;
      }
      b.fx[t] = force.x, b.fy[t] = force.y, b.fz[t] = force.z;
      b.overlap[t] = g.overlap_m;
      if constexpr (Friction::enabled) {
        b.tx_i[t] = r.torque_on_i.x, b.ty_i[t] = r.torque_on_i.y, b.tz_i[t] = r.torque_on_i.z;
        b.tx_j[t] = r.torque_on_j.x, b.ty_j[t] = r.torque_on_j.y, b.tz_j[t] = r.torque_on_j.z;
        b.spring_x[t] = spring.x, b.spring_y[t] = spring.y, b.spring_z[t] = spring.z;
      }
    }
  }

  void scatter_block(Chunk& c, ParticleStore& p, NeighborList& list, std::size_t first,
                     int count) const {
    const ContactBlock& b = c.block;
    const ForceColumns f(p);
    const std::int64_t* ids = p.id.data();
    const std::int32_t* neighbors = list.neighbors.data();
    Vec3* springs = list.spring.data();
    std::uint8_t* bridged = list.bridge.data();
    const ListedPair* pairs = c.touching.data() + first;
    for (int t = 0; t < count; ++t) {
      const auto i = static_cast<std::size_t>(pairs[t].particle);
      const std::int32_t k = pairs[t].entry;
      const auto j = static_cast<std::size_t>(neighbors[k]);
      c.monitor.observe(b.overlap[t], ids[i]);
      f.fx[i] += b.fx[t], f.fy[i] += b.fy[t], f.fz[i] += b.fz[t];
      c.add_force(f, j, -b.fx[t], -b.fy[t], -b.fz[t]);
      if constexpr (Friction::enabled) {
        f.tx[i] += b.tx_i[t], f.ty[i] += b.ty_i[t], f.tz[i] += b.tz_i[t];
        c.add_torque(f, j, b.tx_j[t], b.ty_j[t], b.tz_j[t]);
        springs[k] = {b.spring_x[t], b.spring_y[t], b.spring_z[t]};
      }
      if constexpr (Law::has_history) list.max_overlap[k] = b.max_overlap[t];
      if constexpr (Cohesion::enabled) bridged[k] = 1;
    }
  }

  void compute_wall_contacts(Chunk& chunk, ParticleStore& p, const NeighborList& list,
                             const Walls& walls, double dt) const {
    for (std::size_t i = chunk.begin; i < chunk.end; ++i) {
      if (list.wall_offsets[i] == list.wall_offsets[i + 1]) continue;
      const double xi = p.x[i], yi = p.y[i], zi = p.z[i], ri = p.radius[i];
      const Vec3 vi{p.vx[i], p.vy[i], p.vz[i]};
      Vec3 wi{};
      if constexpr (Friction::enabled) wi = {p.wx[i], p.wy[i], p.wz[i]};
      Vec3 force_i{}, torque_i{};
      const std::size_t slots = i * p.walls_per_particle;
      for (std::int32_t k = list.wall_offsets[i]; k < list.wall_offsets[i + 1]; ++k) {
        const std::size_t w = list.walls[k];
        Vec3& spring = p.wall_spring[slots + w];
        double unused_history_m = 0;
        double& max_overlap_m = Law::has_history ? p.wall_max_overlap[slots + w] : unused_history_m;
        const WallContactPoint c = walls.closest(w, xi, yi, zi);
        const bool touching = c.distance_m < ri;
        if constexpr (Friction::enabled) {
          if (!touching) spring = Vec3{};
        }
        if constexpr (Law::has_history) {
          if (!touching) max_overlap_m = 0;
        }
        if constexpr (Cohesion::enabled) {
          if (!Cohesion::may_hold_bridge(p.wall_bridge[slots + w], c.distance_m <= ri)) continue;
        } else {
          if (!touching) continue;
        }
        if (touching) {
          ContactGeometry g;
          g.normal = c.normal;
          g.overlap_m = ri - c.distance_m;
          g.lever_i_m = ri;
          g.lever_j_m = 0;
          g.effective_radius_m = ri;
          g.effective_mass_kg = p.mass[i];
          chunk.monitor.observe(g.overlap_m, p.id[i]);
          const ContactResult r = evaluate_contact(g, ContactMotion{vi, {}, wi, {}}, particle_wall_,
                                                   dt, spring, max_overlap_m);
          force_i += r.force_on_i;
          if constexpr (Friction::enabled) torque_i += r.torque_on_i;
        }
        if constexpr (Cohesion::enabled) {
          const double gap = c.distance_m - ri;
          std::uint8_t& bridge = p.wall_bridge[slots + w];
          if (Cohesion::ruptured(cohesion_particle_wall_, gap) || c.back_face ||
              std::isinf(c.edge_curvature_1_m)) {
            bridge = 0;
          } else {
            bridge = 1;
            force_i +=
                Cohesion::normal_force_n(cohesion_particle_wall_, gap, ri, ri, dot(vi, c.normal)) *
                lip_bridge_factor(ri, c.edge_curvature_1_m) * c.normal;
          }
        }
      }
      p.fx[i] += force_i.x;
      p.fy[i] += force_i.y;
      p.fz[i] += force_i.z;
      if constexpr (Friction::enabled) {
        p.tx[i] += torque_i.x;
        p.ty[i] += torque_i.y;
        p.tz[i] += torque_i.z;
      }
    }
  }

  // The second pass of a wet scene: the bridges whose surfaces do not touch. Kept out of the
  // contact pass, whose register pressure it would raise, so that the contacts cost what they
  // cost dry.
  void compute_stretched_bridges(Chunk& c, ParticleStore& p, NeighborList& list,
                                 double periodic_length_y_m) const {
    for (std::size_t first = 0; first < c.stretched_count; first += BridgeBlock::kSize) {
      const int count =
          static_cast<int>(std::min<std::size_t>(BridgeBlock::kSize, c.stretched_count - first));
      gather_bridge_block(c, p, list, first, count, periodic_length_y_m);
      evaluate_bridge_block(c.bridges, count);
      scatter_bridge_block(c, p, list, first, count);
    }
  }

  void gather_bridge_block(Chunk& c, const ParticleStore& p, const NeighborList& list,
                           std::size_t first, int count, double periodic_length_y_m) const {
    BridgeBlock& b = c.bridges;
    const PositionColumns columns(p);
    const double *vx = p.vx.data(), *vy = p.vy.data(), *vz = p.vz.data();
    const std::int32_t* neighbors = list.neighbors.data();
    const std::int8_t* image = list.image.data();
    const ListedPair* pairs = c.stretched_bridges.data() + first;
    for (int t = 0; t < count; ++t) {
      const auto i = static_cast<std::size_t>(pairs[t].particle);
      const std::int32_t k = pairs[t].entry;
      const std::int32_t j = neighbors[k];
      const PairSeparation s =
          pair_separation(PairOrigin(columns, i), columns, j, image[k], periodic_length_y_m);
      b.dx[t] = s.dx, b.dy[t] = s.dy, b.dz[t] = s.dz, b.distance2[t] = s.distance2;
      b.radius_i[t] = columns.radius[i], b.radius_j[t] = columns.radius[j];
      b.vx_i[t] = vx[i], b.vy_i[t] = vy[i], b.vz_i[t] = vz[i];
      b.vx_j[t] = vx[j], b.vy_j[t] = vy[j], b.vz_j[t] = vz[j];
    }
  }

  // As evaluate_block: compiled for the baseline and for AVX2, the same bits on both.
  void evaluate_bridge_block(BridgeBlock& b, int count) const {
#if defined(__x86_64__)
    if (wide_vectors_) {
      evaluate_bridge_block_avx2(b, count);
      return;
    }
#endif
    bridge_exponents(b, count);
    exp_in_place_baseline(b.decay, count);
    bridge_forces(b, count);
  }
#if defined(__x86_64__)
  [[gnu::target("avx2")]] void evaluate_bridge_block_avx2(BridgeBlock& b, int count) const {
    bridge_exponents(b, count);
    exp_in_place_avx2(b.decay, count);
    bridge_forces(b, count);
  }
#endif

  [[gnu::always_inline]] inline void bridge_exponents(BridgeBlock& b, int count) const {
    const CohesionParams cohesion = cohesion_particle_particle_;
    for (int t = 0; t < count; ++t) {
      PairSeparation s;
      s.dx = b.dx[t], s.dy = b.dy[t], s.dz = b.dz[t], s.distance2 = b.distance2[t];
      s.contact_distance = b.radius_i[t] + b.radius_j[t];
      const double distance = std::sqrt(s.distance2);
      // Masses do not enter a bridge's force: the geometry's reduced mass is left unused.
      const ContactGeometry g =
          pair_contact_geometry(s, distance, b.radius_i[t], b.radius_j[t], 1.0, 1.0);
      b.gap[t] = distance - s.contact_distance;
      b.nx[t] = g.normal.x, b.ny[t] = g.normal.y, b.nz[t] = g.normal.z;
      b.effective_radius[t] = g.effective_radius_m;
      b.normal_speed[t] = (b.vx_i[t] - b.vx_j[t]) * g.normal.x +
                          (b.vy_i[t] - b.vy_j[t]) * g.normal.y +
                          (b.vz_i[t] - b.vz_j[t]) * g.normal.z;
      b.decay[t] = Cohesion::decay_exponent(cohesion, b.gap[t],
                                            Cohesion::pair_bridge_radius_m(g.effective_radius_m));
    }
  }

  [[gnu::always_inline]] inline void bridge_forces(BridgeBlock& b, int count) const {
    const CohesionParams cohesion = cohesion_particle_particle_;
    for (int t = 0; t < count; ++t) {
      const double force = Cohesion::normal_force_from_decay_n(
          cohesion, b.decay[t], b.gap[t], Cohesion::pair_bridge_radius_m(b.effective_radius[t]),
          b.effective_radius[t], b.normal_speed[t]);
      b.fx[t] = force * b.nx[t], b.fy[t] = force * b.ny[t], b.fz[t] = force * b.nz[t];
    }
  }

  void scatter_bridge_block(Chunk& c, ParticleStore& p, NeighborList& list, std::size_t first,
                            int count) const {
    const BridgeBlock& b = c.bridges;
    const ForceColumns f(p);
    const std::int32_t* neighbors = list.neighbors.data();
    std::uint8_t* bridged = list.bridge.data();
    const ListedPair* pairs = c.stretched_bridges.data() + first;
    for (int t = 0; t < count; ++t) {
      const auto i = static_cast<std::size_t>(pairs[t].particle);
      const std::int32_t k = pairs[t].entry;
      const bool ruptured = Cohesion::ruptured(cohesion_particle_particle_, b.gap[t]);
      bridged[k] = !ruptured;
      if (ruptured) continue;
      const auto j = static_cast<std::size_t>(neighbors[k]);
      f.fx[i] += b.fx[t], f.fy[i] += b.fy[t], f.fz[i] += b.fz[t];
      c.add_force(f, j, -b.fx[t], -b.fy[t], -b.fz[t]);
    }
  }

  // Scratch of compute(), one per thread, refilled every step; their capacity is kept, so no step
  // allocates once the bed's contact and bridge counts have been reached.
  mutable std::vector<Chunk> chunks_;
  // The list chunks_ was split for; builds are numbered from 1, so the first list is split too.
  mutable std::uint64_t chunks_build_id_ = 0;

  Params particle_particle_;
  Params particle_wall_;
  [[no_unique_address]] CohesionParams cohesion_particle_particle_;
  [[no_unique_address]] CohesionParams cohesion_particle_wall_;
  bool wide_vectors_ = false;
};

}  // namespace dem

// Google Benchmarks of the pair-force kernel: one contact evaluated alone, and full steps of a
// settled dense bed (pair loop, wall loop, integration and list maintenance together).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "dem/laws/contact.hpp"
#include "dem/laws/hertz_mindlin.hpp"
#include "dem/laws/linear_spring_dashpot.hpp"
#include "dem/laws/rolling_resistance.hpp"
#include "dem/system.hpp"
#include "random.hpp"

namespace {

constexpr double kRadius = 1.12e-3;  // m, the base scene's particles
constexpr double kDensity = 2500;    // kg/m^3

template <class Law>
typename Law::Params law_params() {
  if constexpr (std::is_same_v<Law, dem::HertzMindlin>) {
    return dem::HertzMindlin::Params::from_material(5e7, 0.3, 0.94);
  } else {
    return dem::LinearSpringDashpot::Params::from_material(2e3, 0.94);
  }
}

template <class Law, class Rolling>
void BM_EvaluateContact(benchmark::State& state) {
  dem::ContactParams<Law, Rolling> params;
  params.law = law_params<Law>();
  params.friction_coefficient = 0.2;
  if constexpr (Rolling::enabled) params.rolling.coefficient = 0.05;
  dem::ContactGeometry g{{0.6, 0, 0.8}, 1e-5, kRadius, kRadius, kRadius / 2, 7e-6};
  dem::ContactMotion m{{0.01, 0.002, -0.03}, {0, 0, 0.01}, {1, 2, 3}, {-1, 0, 2}};
  dem::Vec3 spring{1e-7, 0, 0};
  for (auto _ : state) {
    benchmark::DoNotOptimize(g);
    auto r = dem::evaluate_contact<Law, Rolling>(g, m, params, 5e-6, spring);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EvaluateContact<dem::HertzMindlin, dem::NoRollingResistance>);
BENCHMARK(BM_EvaluateContact<dem::LinearSpringDashpot, dem::NoRollingResistance>);
BENCHMARK(BM_EvaluateContact<dem::HertzMindlin, dem::ConstantTorqueRolling>);

// The base scene's material (E = 50 MPa, nu = 0.3, e = 0.94 and 0.9, mu = 0.2) under gravity.
dem::SystemConfig base_scene_material() {
  dem::SystemConfig c;
  c.youngs_modulus_pa = 5e7;
  c.poisson_ratio = 0.3;
  c.particle_particle = {0.94, 0.2, 0};
  c.particle_wall = {0.9, 0.2, 0};
  c.gravity_m_s2 = 9.81;
  return c;
}

// A bed of the base scene's particles settled on a floor in a periodic slab 2.5 d thick; the
// benchmark times steps of the settled bed and reports particle-steps per second. Argument 1
// wets it with water (gamma = 0.072 N/m, V/V_p = 0.01, eta = 1e-3 Pa s, h_min = d/100): the
// wet/dry cost ratio at equal particle count, measured in one process.
void BM_DenseBedStep(benchmark::State& state) {
  const auto columns = static_cast<int>(state.range(0));
  const bool wet = state.range(1) != 0;
  const double d = 2 * kRadius, spacing = 1.05 * d, width = columns * spacing;
  dem::SystemConfig c = base_scene_material();
  c.time_step_s = 1.7e-6;
  c.neighbor_skin_m = 0.2 * d;
  c.domain = {{-0.5 * width, 0, -d}, {0.5 * width, 2.5 * d, 60 * d}};
  c.periodic_y = true;
  if (wet) {
    c.liquid.surface_tension_n_m = 0.072;
    c.liquid.bridge_volume_m3 = 0.01 * 4.0 / 3.0 * std::numbers::pi * kRadius * kRadius * kRadius;
    c.liquid.reference_radius_m = kRadius;
    c.liquid.viscosity_pa_s = 1e-3;
    c.liquid.min_gap_m = 0.01 * d;
  }
  c.segment_walls = {{-0.5 * width, 0, 0.5 * width, 0},
                     {-0.5 * width, 60 * d, -0.5 * width, 0},
                     {0.5 * width, 0, 0.5 * width, 60 * d}};
  dem::ParticleSystem system(c);
  dem::SplitMix64 random(7);
  for (int layer = 0; layer < 40; ++layer) {
    for (int column = 0; column < columns - 1; ++column) {
      for (int row = 0; row < 2; ++row) {
        system.add_particle(
            {-0.5 * width + (column + 0.75) * spacing + 0.02 * d * random.symmetric(),
             (row + 0.5) * 1.25 * d, (layer + 0.6) * spacing},
            {}, kRadius, kDensity);
      }
    }
  }
  system.advance(60000);  // about 0.1 s: the bed falls and settles
  for (auto _ : state) system.advance(100);
  state.SetItemsProcessed(state.iterations() * 100 * static_cast<std::int64_t>(system.size()));
  state.counters["particles"] = static_cast<double>(system.size());
  state.counters["bridges"] = static_cast<double>(system.bridge_count());
}
BENCHMARK(BM_DenseBedStep)
    ->ArgNames({"columns", "wet"})
    ->Args({56, 0})
    ->Args({56, 1})
    ->Unit(benchmark::kMillisecond);

// Bytes resident in this process, from /proc/self/statm.
double resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE));
}

// Cost per particle-step and memory per particle against the particle count and the thread
// count, without a settling phase (which would take minutes at 10^6): the base scene's particles
// on a cubic lattice of spacing 0.995 d in a periodic box 16 d thick, on a floor, with random
// velocities of 0.1 m/s. Each particle touches its six lattice neighbours, about as many
// contacts as in a flowing hopper bed (4.6), and the bed rearranges as it falls and spreads.
void BM_LatticeBedStep(benchmark::State& state) {
  const auto target = static_cast<std::int64_t>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const double d = 2 * kRadius, spacing = 0.995 * d;
  const int across_y = 16;
  const int across_x = std::max<int>(8, static_cast<int>(std::sqrt(target / across_y)));
  const auto layers = static_cast<int>((target + across_x * across_y - 1) / (across_x * across_y));
  const double width = across_x * spacing, depth = across_y * spacing, height = (layers + 4) * d;
  dem::SystemConfig c = base_scene_material();
  c.time_step_s = 8.7e-6;
  c.neighbor_skin_m = 0.2 * d;
  c.domain = {{-0.5 * width - d, 0, -d}, {0.5 * width + d, depth, height}};
  c.periodic_y = true;
  c.reorder_in_space = true;
  c.threads = threads;
  c.segment_walls = {{-0.5 * width - 0.5 * d, 0, 0.5 * width + 0.5 * d, 0},
                     {-0.5 * width - 0.5 * d, height, -0.5 * width - 0.5 * d, 0},
                     {0.5 * width + 0.5 * d, 0, 0.5 * width + 0.5 * d, height}};
  const double before = resident_bytes();
  dem::ParticleSystem system(c);
  dem::SplitMix64 random(7);
  std::int64_t placed = 0;
  for (int layer = 0; layer < layers && placed < target; ++layer) {
    for (int row = 0; row < across_y && placed < target; ++row) {
      for (int column = 0; column < across_x && placed < target; ++column, ++placed) {
        system.add_particle(
            {-0.5 * width + (column + 0.5) * spacing, (row + 0.5) * spacing,
             0.5 * d + layer * spacing},
            {0.1 * random.symmetric(), 0.1 * random.symmetric(), 0.1 * random.symmetric()}, kRadius,
            kDensity);
      }
    }
  }
  system.advance(200);
  state.counters["bytes_per_particle"] = (resident_bytes() - before) / static_cast<double>(placed);
  const std::int64_t steps_before = system.steps_taken(),
                     builds_before = system.neighbor_rebuilds();
  for (auto _ : state) system.advance(20);
  state.SetItemsProcessed(state.iterations() * 20 * static_cast<std::int64_t>(system.size()));
  state.counters["steps_per_build"] =
      static_cast<double>(system.steps_taken() - steps_before) /
      static_cast<double>(std::max<std::int64_t>(1, system.neighbor_rebuilds() - builds_before));
  state.counters["particles"] = static_cast<double>(system.size());
  state.counters["threads"] = threads;
}
BENCHMARK(BM_LatticeBedStep)
    ->ArgNames({"particles", "threads"})
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {1}})
    ->Args({50000, 1})
    ->Args({50000, 2})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10)  // the same 200 steps of the bed's motion for every thread count
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

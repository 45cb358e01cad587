// The speed-accuracy trade of a study (docs/speed-accuracy.md): runs of one scene under different
// numerical settings (time-step fraction, stiffness, skin, domain size, ...), each setting with
// replicate seeds. For each setting: what it costs, the discharge rate it gives with its
// replicate confidence interval, and how far that rate is from the reference setting's; then
// the Pareto front of cost against deviation, and the cheapest setting within a tolerance.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace analysis {

// The numerical settings of one run: scene key -> value, in a fixed order (the seed excluded).
using TradeoffSetting = std::vector<std::pair<std::string, double>>;

// The scene key of the slab's thickness, m. A study whose settings carry it compares the rate per
// unit thickness, kg/(s m): the rate of a slot grows with the slab, and its accuracy is the
// question of whether the rate per metre has converged.
inline constexpr const char* kThicknessKey = "hopper.thickness_m";
// The keys that change how a run's M(t) is read, not the run.
inline constexpr const char* kReadingKeys[] = {"discharge.steady_window_start",
                                               "discharge.steady_window_end"};

struct TradeoffRun {
  TradeoffSetting setting;
  double rate_kg_s = 0;
  double wall_s = 0;                // the run's wall time, s
  double particle_steps_per_s = 0;  // its throughput, particle-steps per wall second
  std::int64_t seed = 0;  // the replicate's seed; pairs runs that differ only in their reading
  // Where the run ended jammed (an arch stopped the flow before the scene's end), the fraction of
  // the filled mass it had discharged: its rate is of the flow before the jam, which may be all of
  // the discharge but its last grains (a wet bed can hang at 79.7% of an 80% end) or a tenth of it.
  std::optional<double> jammed_at_fraction = std::nullopt;
};

struct TradeoffOptions {
  // The largest |deviation| from the reference that the recommendation accepts, as a fraction
  // of the reference rate (0.02: 2%).
  double tolerance = 0.02;
  // Index into the report's settings (in order of first appearance) of the reference; by
  // default the setting whose runs do the most work (particle-steps; among settings within 5% of
  // each other's work, the longest wall time), which in a study that includes a setting with
  // every knob at its most accurate value is that setting. The work, unlike the wall time, does
  // not change with what else the machine runs.
  std::optional<std::size_t> reference;
};

struct TradeoffSettingResult {
  TradeoffSetting setting;
  std::size_t replicates = 0;
  // The compared rate, in TradeoffReport::rate_unit: the discharge rate, or the rate per unit
  // thickness where the study varies the thickness.
  double mean_rate = 0;
  // Half-width of the rate's 95% interval, t(0.975, n - 1) s / sqrt(n), in rate_unit; absent for
  // one run.
  std::optional<double> rate_ci95_half_width;
  std::size_t jammed_runs = 0;                  // of the replicates
  std::optional<double> earliest_jam_fraction;  // the least jammed_at_fraction of those runs
  double mean_wall_s = 0;                       // mean over the replicates, s
  // The cost that the speed-ups, the Pareto front and the recommendation compare, s: the mean wall
  // time, or the reference's where `paired`, whose runs are the reference's own.
  double cost_s = 0;
  double mean_particle_steps_per_s = 0;
  // The work of a run, particle-steps (wall time times throughput), mean over the replicates.
  // Unlike the wall time it does not depend on what else the machine ran.
  double mean_particle_steps = 0;
  double speedup = 0;  // the reference's cost over this setting's
  // The reference's mean work over this setting's: the load-free speed-up wherever a step costs
  // the same in both settings (time-step fraction, stiffness), not where the knob changes a
  // step's cost (the neighbour skin).
  double work_speedup = 0;
  double deviation = 0;  // (rate - reference rate) / reference rate
  // Half-width of the deviation's 95% interval relative to the reference rate: from both
  // settings' intervals in quadrature, or, where `paired`, from the per-seed differences; absent
  // when either setting has one run.
  std::optional<double> deviation_ci95_half_width;
  // The setting differs from the reference only in the steady window (kReadingKeys) and has
  // the reference's seeds: its runs are the reference's, read over another window (the solver is
  // deterministic), so each seed's difference is the window's alone and the interval is theirs,
  // t(0.975, n - 1) s / sqrt(n), and it costs what the reference costs.
  bool paired = false;
  // |deviation| is inside that interval: the replicates cannot tell the rates apart.
  bool within_noise = false;
  // No other setting is at least as cheap and at least as close to the reference, and strictly
  // better in one of the two.
  bool pareto = false;
};

struct TradeoffReport {
  std::vector<TradeoffSettingResult> settings;  // in order of first appearance in the runs
  std::size_t reference = 0;
  // The cheapest setting with |deviation| <= tolerance (the reference qualifies itself).
  std::optional<std::size_t> recommended;
  double tolerance = 0;
  // Whether the settings carry kThicknessKey, so that the rates are compared per unit thickness.
  bool per_unit_thickness = false;
  const char* rate_unit = "kg/s";  // "kg/(s m)" per unit thickness
  // What limits the reading, e.g. a reference whose own interval is wider than the tolerance (the
  // study cannot then resolve deviations at that level: more seeds are needed).
  std::vector<std::string> notes;
  std::string error;  // set, and settings empty, when the runs cannot be reported
};

TradeoffReport report_tradeoff(std::span<const TradeoffRun> runs,
                               const TradeoffOptions& options = {});

}  // namespace analysis

// `hopper tradeoff SCENE` plans and submits a speed-accuracy study of one scene, and
// `hopper tradeoff-report ID` reports it (analysis::report_tradeoff; docs/speed-accuracy.md).
//
// The plan varies one numerical setting at a time around the scene's own values, adds the
// setting with every knob at its most accurate value (smallest time-step fraction, stiffest
// particles, thickest slab, most particles), and runs every setting for seeds K..K+N-1: a list
// sweep whose jobs carry the knobs and the seed as parameters. A study of the thickness scales
// the count with it, so that the fill height stays, and compares the rate per unit thickness.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "analysis/tradeoff.hpp"
#include "dem/scene.hpp"
#include "hopper/v1/service.pb.h"
#include "plot/svg_plot.hpp"
#include "service_commands.hpp"

namespace hopper {

// One numerical setting varied by the study, with the values to try.
struct TradeoffKnob {
  std::string key;
  std::vector<double> values;
};

struct TradeoffPlan {
  std::vector<TradeoffKnob> knobs;
  // Every setting, in order: the scene's own first, the most accurate last; each a value per knob.
  std::vector<std::vector<double>> settings;
  // Whether some knob has a more accurate value than the scene's, so that the last setting
  // differs from the first in accuracy; not for knobs without a more accurate direction (the
  // skin, the steady window, the thickness boundary), whose settings are alternatives.
  bool most_accurate_last = false;
  int seeds = 0;
  std::int64_t first_seed = 1;      // the replicates are seeds first_seed .. first_seed + seeds - 1
  std::vector<std::string> errors;  // "--vary ...: why" for a knob that cannot be varied
  std::vector<std::string> warnings;  // a plan that may not ask what the user means
};

// The keys a study may vary: the numerical axes of docs/sweeps.md.
const std::vector<std::string>& tradeoff_knob_keys();

// "KEY=V1,V2,..." -> a knob, or an error naming the text, the key and what is allowed.
std::optional<TradeoffKnob> parse_tradeoff_knob(const std::string& text, std::string& error);

// Where the knobs vary the thickness and not the count, the plan's last knob is particles.count,
// the scene's count scaled by each setting's thickness over the scene's (rounded).
// Without knobs: the time-step fraction (half, the scene's, twice up to the model's cap), the
// stiffness (a fifth, the scene's, five times) and the neighbour skin (half, the scene's, twice).
TradeoffPlan plan_tradeoff(const dem::Scene& base, std::vector<TradeoffKnob> knobs, int seeds,
                           std::int64_t first_seed = 1);

// The plan as a list sweep on the base scene.
hopper::v1::SweepSpec tradeoff_sweep(const TradeoffPlan& plan, const hopper::v1::Scene& base,
                                     const std::string& name);

struct TradeoffOptions {
  std::string scene_path;
  std::vector<std::string> vary;  // "KEY=V1,V2,..." each
  int seeds = 3;
  // Fresh seeds make an independent replicate study of the same settings (a new sweep, reported
  // on its own); raising seeds instead extends a study in one sweep, reusing the runs it has.
  std::int64_t first_seed = 1;
  bool dry_run = false;  // print the plan, submit nothing
  SubmitOptions submit;
};
int tradeoff_command(const Connection& connection, const TradeoffOptions& options);

struct TradeoffReportOptions {
  double tolerance = 0.02;
  // Default: the most work (analysis::TradeoffOptions), or the scene's own setting where no varied
  // knob has a more accurate value (the skin, the steady window, the thickness boundary).
  std::optional<std::size_t> reference;
  bool json = false;
  std::string plot_path;  // where to write the figure (SVG, and a PNG beside it); empty: none
};

// The report as a figure: each setting's deviation from the reference (%, with its 95% interval)
// against its cost, the wall time per run (the reference's for a steady window: the same runs),
// labelled with its index in the report's table and the knobs that differ from the reference's;
// the Pareto front (on |deviation|) as a line through its settings in order of cost, so it may
// cross zero; the tolerance as a band of two lines.
plot::Figure tradeoff_figure(const analysis::TradeoffReport& report, const std::string& title);
int tradeoff_report_command(const Connection& connection, std::int64_t sweep_id,
                            const TradeoffReportOptions& options);

}  // namespace hopper

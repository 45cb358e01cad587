#include "tradeoff_command.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "analysis/tradeoff.hpp"
#include "hopper/v1/service.grpc.pb.h"
#include "number_text.hpp"
#include "plot_command.hpp"
#include "scene_file.hpp"
#include "wire/enum_text.hpp"
#include "wire/scene_codec.hpp"
#include "wire/sweep_expansion.hpp"

namespace hopper {
namespace {

namespace v1 = hopper::v1;

constexpr int kExitNothingToReport = 3;  // as hopper fit's "nothing to fit"
constexpr int kMaxSeeds = 100;
constexpr const char* kCountKey = "particles.count";

// Which way a knob's value is more accurate, for the study's most accurate setting.
enum class Accurate { smaller, larger, either };

Accurate accurate_direction(const std::string& key) {
  if (key == "numerics.time_step_fraction") return Accurate::smaller;
  if (key == "material.youngs_modulus_pa" || key == "material.normal_stiffness_n_m" ||
      key == analysis::kThicknessKey || key == kCountKey) {
    return Accurate::larger;
  }
  // The skin changes the cost only; the steady window is a choice; periodic or walls is the
  // question of which thin slab stands for the experiment, not of accuracy.
  return Accurate::either;
}

// The scene's resolved value of every key (dem::canonical_scene_text: "key=value" lines).
std::map<std::string, double> resolved_values(const dem::Scene& scene) {
  std::map<std::string, double> values;
  std::istringstream lines(dem::canonical_scene_text(scene));
  for (std::string line; std::getline(lines, line);) {
    const auto equals = line.find('=');
    if (equals == std::string::npos) continue;
    const std::string key = line.substr(0, equals);
    double value = 0;
    const char* first = line.data() + equals + 1;
    const char* last = line.data() + line.size();
    if (std::from_chars(first, last, value).ptr == last) {
      values[key] = value;
    } else if (const auto named = wire::axis_value_of_name(key, std::string(first, last))) {
      values[key] = *named;
    }
  }
  return values;
}

// A thicker slab with the same particles is a lower bed, which ends its discharge with a
// shallower one: another hopper. So where the study varies the thickness and not the count, each
// setting's count scales with its thickness, which keeps the fill height, and the report compares
// the rate per unit thickness (analysis::kThicknessKey). Where it varies both, the counts are the
// user's, and the plan says what that means.
void scale_count_with_thickness(TradeoffPlan& plan, const std::map<std::string, double>& resolved) {
  std::optional<std::size_t> thickness_column;
  bool count_varied = false;
  for (std::size_t k = 0; k < plan.knobs.size(); ++k) {
    if (plan.knobs[k].key == kCountKey) count_varied = true;
    if (plan.knobs[k].key == analysis::kThicknessKey) thickness_column = k;
  }
  if (!thickness_column) return;
  if (count_varied) {
    plan.warnings.push_back(
        std::string("--vary ") + analysis::kThicknessKey + " with " + kCountKey +
        ": the counts are taken as given, so a thicker slab with the same count is a lower bed, "
        "and the most accurate setting (the thickest slab with the most particles) need not have "
        "the scene's fill height; vary the thickness alone to keep the fill height");
    return;
  }
  const double count_per_thickness = resolved.at(kCountKey) / resolved.at(analysis::kThicknessKey);
  TradeoffKnob count{kCountKey, {}};
  for (std::vector<double>& setting : plan.settings) {
    setting.push_back(std::round(count_per_thickness * setting[*thickness_column]));
    count.values.push_back(setting.back());
  }
  plan.knobs.push_back(std::move(count));
}

std::string short_key(const std::string& key) {
  return key.substr(key.rfind('.') + 1);
}

std::string setting_text(const analysis::TradeoffSetting& setting) {
  std::string text;
  for (const auto& [key, value] : setting) {
    if (!text.empty()) text += ' ';
    text += short_key(key);
    text += '=';
    text += parameter_text(key, value, 6);
  }
  return text;
}

// What sets a setting apart from the reference, for its point in the figure: the knobs whose
// values differ (a sweep's jobs all carry the same keys in the same order), or "reference".
std::string point_label(const analysis::TradeoffSetting& setting,
                        const analysis::TradeoffSetting& reference) {
  analysis::TradeoffSetting differing;
  for (std::size_t k = 0; k < setting.size(); ++k) {
    if (setting[k] != reference[k]) differing.push_back(setting[k]);
  }
  return differing.empty() ? "reference" : setting_text(differing);
}

}  // namespace

const std::vector<std::string>& tradeoff_knob_keys() {
  static const std::vector<std::string> keys = {"numerics.time_step_fraction",
                                                "numerics.neighbor_skin_m",
                                                "material.youngs_modulus_pa",
                                                "material.normal_stiffness_n_m",
                                                "hopper.thickness_m",
                                                "hopper.thickness_boundary",
                                                "particles.count",
                                                "discharge.steady_window_start",
                                                "discharge.steady_window_end"};
  return keys;
}

std::optional<TradeoffKnob> parse_tradeoff_knob(const std::string& text, std::string& error) {
  const auto equals = text.find('=');
  const std::string key = text.substr(0, equals);
  const auto& allowed = tradeoff_knob_keys();
  if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
    error = "--vary " + text + ": '" + key + "' is not a numerical setting; one of";
    for (const std::string& k : allowed) error += " " + k;
    return std::nullopt;
  }
  TradeoffKnob knob{key, {}};
  std::istringstream values(equals == std::string::npos ? "" : text.substr(equals + 1));
  const bool named = !wire::axis_value_names(key).empty();
  for (std::string item; std::getline(values, item, ',');) {
    if (named) {
      const auto value = wire::axis_value_of_name(key, item);
      if (!value) {
        error =
            "--vary " + text + ": '" + item + "' is not one of " + wire::axis_value_names_text(key);
        return std::nullopt;
      }
      knob.values.push_back(*value);
      continue;
    }
    double value = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
    if (ec != std::errc() || end != item.data() + item.size() || item.empty()) {
      error = "--vary " + text + ": '" + item + "' is not a number";
      return std::nullopt;
    }
    knob.values.push_back(value);
  }
  if (knob.values.empty()) {
    error = "--vary " + text + ": no values; write KEY=V1,V2,...";
    return std::nullopt;
  }
  return knob;
}

TradeoffPlan plan_tradeoff(const dem::Scene& base, std::vector<TradeoffKnob> knobs, int seeds,
                           std::int64_t first_seed) {
  TradeoffPlan plan;
  plan.seeds = seeds;
  plan.first_seed = first_seed;
  const std::map<std::string, double> resolved = resolved_values(base);
  const bool hertz = base.material.contact_model == dem::ContactModel::hertz_mindlin;
  if (knobs.empty()) {
    const double fraction = base.numerics.time_step_fraction;
    const double cap = dem::max_time_step_fraction(base.material.contact_model);
    const std::string stiffness =
        hertz ? "material.youngs_modulus_pa" : "material.normal_stiffness_n_m";
    const double modulus = resolved.at(stiffness);
    const double skin = base.numerics.neighbor_skin_m;
    knobs = {
        {"numerics.time_step_fraction", {0.5 * fraction, fraction, std::min(2 * fraction, cap)}},
        {stiffness, {0.2 * modulus, modulus, 5 * modulus}},
        {"numerics.neighbor_skin_m", {0.5 * skin, skin, 2 * skin}}};
  }
  const std::string unused_stiffness =
      hertz ? "material.normal_stiffness_n_m" : "material.youngs_modulus_pa";
  std::vector<double> own;
  for (const TradeoffKnob& knob : knobs) {
    const auto found = resolved.find(knob.key);
    if (found == resolved.end() || knob.key == unused_stiffness) {
      plan.errors.push_back("--vary " + knob.key + ": the scene's contact model does not use it (" +
                            (hertz ? "hertz_mindlin takes material.youngs_modulus_pa"
                                   : "linear_spring_dashpot takes material.normal_stiffness_n_m") +
                            ")");
      continue;
    }
    own.push_back(found->second);
  }
  if (!plan.errors.empty()) return plan;
  plan.knobs = knobs;

  auto add = [&plan](const std::vector<double>& setting) {
    if (std::find(plan.settings.begin(), plan.settings.end(), setting) == plan.settings.end()) {
      plan.settings.push_back(setting);
    }
  };
  add(own);
  std::vector<double> most_accurate = own;
  for (std::size_t k = 0; k < knobs.size(); ++k) {
    for (double value : knobs[k].values) {
      std::vector<double> setting = own;
      setting[k] = value;
      add(setting);
      const Accurate direction = accurate_direction(knobs[k].key);
      if ((direction == Accurate::smaller && value < most_accurate[k]) ||
          (direction == Accurate::larger && value > most_accurate[k])) {
        most_accurate[k] = value;
      }
    }
  }
  if (most_accurate != own) {
    std::erase(plan.settings, most_accurate);
    plan.settings.push_back(most_accurate);
    plan.most_accurate_last = true;
  }
  scale_count_with_thickness(plan, resolved);
  return plan;
}

v1::SweepSpec tradeoff_sweep(const TradeoffPlan& plan, const v1::Scene& base,
                             const std::string& name) {
  v1::SweepSpec spec;
  spec.set_name(name);
  *spec.mutable_base() = base;
  spec.set_combination(v1::LIST);
  for (std::size_t k = 0; k < plan.knobs.size(); ++k) {
    v1::Axis* axis = spec.add_axes();
    axis->set_key(plan.knobs[k].key);
    for (const auto& setting : plan.settings) {
      for (int replicate = 0; replicate < plan.seeds; ++replicate) axis->add_values(setting[k]);
    }
  }
  v1::Axis* seeds = spec.add_axes();
  seeds->set_key("seed");
  for (std::size_t s = 0; s < plan.settings.size(); ++s) {
    for (int replicate = 0; replicate < plan.seeds; ++replicate) {
      seeds->add_values(static_cast<double>(plan.first_seed + replicate));
    }
  }
  return spec;
}

int tradeoff_command(const Connection& connection, const TradeoffOptions& options) {
  if (options.seeds < 1 || options.seeds > kMaxSeeds) {
    std::cerr << "error: --seeds " << options.seeds << ": allowed 1 to " << kMaxSeeds << '\n';
    return kExitInvalid;
  }
  const auto text = read_text_file(options.scene_path);
  if (!text) {
    std::cerr << "error: " << options.scene_path << ": " << unreadable_reason(options.scene_path)
              << '\n';
    return kExitInvalid;
  }
  const SceneKeys keys = read_scene_keys(*text, options.scene_path);
  const SceneFileResult scene = read_scene_text(*text, options.scene_path);
  if (!scene.scene) {
    for (const std::string& e : scene.errors) std::cerr << "error: " << e << '\n';
    return kExitInvalid;
  }
  v1::Scene base;
  for (const dem::FieldError& e : wire::scene_from_keys(keys.keys, base)) {
    std::cerr << "error: " << options.scene_path << ": " << e.key << ": " << e.message << '\n';
    return kExitInvalid;
  }
  std::vector<TradeoffKnob> knobs;
  for (const std::string& vary : options.vary) {
    std::string error;
    auto knob = parse_tradeoff_knob(vary, error);
    if (!knob) {
      std::cerr << "error: " << error << '\n';
      return kExitInvalid;
    }
    knobs.push_back(std::move(*knob));
  }
  const TradeoffPlan plan =
      plan_tradeoff(*scene.scene, std::move(knobs), options.seeds, options.first_seed);
  for (const std::string& w : plan.warnings) std::cerr << "warning: " << w << '\n';
  for (const std::string& e : plan.errors) std::cerr << "error: " << e << '\n';
  if (!plan.errors.empty()) return kExitInvalid;

  const std::string name =
      "tradeoff: " + (scene.scene->name.empty() ? options.scene_path : scene.scene->name);
  const v1::SweepSpec spec = tradeoff_sweep(plan, base, name);
  const wire::SweepExpansion expansion = wire::expand_sweep(spec, {});
  for (const dem::FieldError& w : expansion.warnings)
    std::cerr << "warning: " << w.key << ": " << w.message << '\n';
  for (const dem::FieldError& e : expansion.errors)
    std::cerr << "error: " << e.key << ": " << e.message << '\n';
  if (!expansion.errors.empty()) return kExitInvalid;

  std::cout << "Speed-accuracy study of " << options.scene_path << ": " << plan.settings.size()
            << " settings x " << plan.seeds << " seeds (" << plan.first_seed << " to "
            << plan.first_seed + plan.seeds - 1 << ") = " << expansion.jobs.size() << " jobs\n";
  for (std::size_t s = 0; s < plan.settings.size(); ++s) {
    analysis::TradeoffSetting setting;
    for (std::size_t k = 0; k < plan.knobs.size(); ++k)
      setting.emplace_back(plan.knobs[k].key, plan.settings[s][k]);
    std::cout << "  " << s << ": " << setting_text(setting)
              << (s == 0                                                     ? "  (the scene's own)"
                  : plan.most_accurate_last && s + 1 == plan.settings.size() ? "  (most accurate)"
                                                                             : "")
              << '\n';
  }
  if (options.dry_run) return 0;
  std::int64_t sweep_id = 0;
  const int submitted = submit_sweep_spec(connection, spec, options.submit, &sweep_id);
  if (submitted == 0 && !options.submit.json) {
    std::cout << "report with: hopper tradeoff-report " << sweep_id << '\n';
  }
  return submitted;
}

plot::Figure tradeoff_figure(const analysis::TradeoffReport& report, const std::string& title) {
  plot::Figure figure;
  figure.title = title;
  figure.x_label = "wall time per run (s)";
  figure.y_label = "rate deviation from the reference (%)";
  figure.y_from_zero = true;
  plot::Series settings;
  settings.label = "settings (95% intervals)";
  settings.style = plot::Series::Style::markers;
  std::vector<const analysis::TradeoffSettingResult*> front;
  const analysis::TradeoffSetting& reference = report.settings[report.reference].setting;
  for (std::size_t i = 0; i < report.settings.size(); ++i) {
    const analysis::TradeoffSettingResult& s = report.settings[i];
    settings.x.push_back(s.cost_s);
    settings.y.push_back(100 * s.deviation);
    settings.y_error.push_back(s.deviation_ci95_half_width ? 100 * *s.deviation_ci95_half_width
                                                           : 0);
    settings.point_labels.push_back(std::to_string(i) + ": " + point_label(s.setting, reference));
    if (s.pareto) front.push_back(&s);
  }
  std::sort(front.begin(), front.end(),
            [](const auto* a, const auto* b) { return a->cost_s < b->cost_s; });
  plot::Series pareto;
  pareto.label = "Pareto front";
  for (const auto* s : front) {
    pareto.x.push_back(s->cost_s);
    pareto.y.push_back(100 * s->deviation);
  }
  const auto [cheapest, dearest] = std::minmax_element(settings.x.begin(), settings.x.end());
  const double tolerance_percent = 100 * report.tolerance;
  plot::Series band;
  band.label = "tolerance +/-" + text::significant(tolerance_percent, 3) + "%";
  if (cheapest != settings.x.end()) {
    // Settings of one cost (a steady-window study) would make the band a point: give it width.
    const bool one_cost = *dearest <= *cheapest;
    const double from = one_cost ? 0.9 * *cheapest : *cheapest;
    const double to = one_cost ? 1.1 * *dearest : *dearest;
    // One series broken by a NaN, so that both lines take one colour and one legend entry.
    band.x = {from, to, std::nan(""), from, to};
    band.y = {tolerance_percent, tolerance_percent, std::nan(""), -tolerance_percent,
              -tolerance_percent};
  }
  figure.series = {std::move(settings), std::move(pareto), std::move(band)};
  return figure;
}

int tradeoff_report_command(const Connection& connection, std::int64_t sweep_id,
                            const TradeoffReportOptions& options) {
  const auto fetched = fetch_results(connection, sweep_id, "tradeoff-report");
  if (!fetched) return kExitRpc;
  const v1::GetResultsResponse& response = *fetched;

  std::vector<analysis::TradeoffRun> runs;
  std::map<std::string, int> without_rate;  // setting text -> runs that gave no rate
  for (const auto& r : response.results()) {
    analysis::TradeoffSetting setting;
    std::int64_t seed = 0;  // a sweep without a seed axis: one seed, so nothing can be paired
    for (const auto& p : r.job().parameters()) {
      if (p.key() == "seed") {
        seed = static_cast<std::int64_t>(p.value());
      } else {
        setting.emplace_back(p.key(), p.value());
      }
    }
    const auto& summary = r.result().summary();
    if (r.has_result() && summary.has_discharge_rate_kg_s()) {
      std::optional<double> jammed_at;
      if (summary.status() == v1::RUN_STATUS_JAMMED && summary.filled_mass_kg() > 0) {
        jammed_at = summary.discharged_mass_kg() / summary.filled_mass_kg();
      }
      runs.push_back({setting, summary.discharge_rate_kg_s(), summary.wall_s(),
                      summary.particle_steps_per_s(), seed, jammed_at});
    } else {
      ++without_rate[setting_text(setting)];
    }
  }
  analysis::TradeoffOptions report_options;
  report_options.tolerance = options.tolerance;
  report_options.reference = options.reference;
  // Where no knob has a more accurate value (the skin, the window, the boundary), the settings are
  // alternatives to the scene's own, which comes first: the one to measure them from.
  const bool alternatives_only =
      !runs.empty() &&
      std::all_of(runs.front().setting.begin(), runs.front().setting.end(), [](const auto& knob) {
        return accurate_direction(knob.first) == Accurate::either;
      });
  if (!report_options.reference && alternatives_only) report_options.reference = 0;
  const analysis::TradeoffReport report = analysis::report_tradeoff(runs, report_options);
  if (!report.error.empty()) {
    std::cerr << "error: sweep " << sweep_id << ": " << report.error << '\n';
    return runs.empty() ? kExitNothingToReport : kExitInvalid;
  }

  // After the report, so that a figure that cannot be written loses nothing of it.
  const auto write_figure = [&]() -> int {
    if (options.plot_path.empty()) return 0;
    const plot::Figure figure =
        tradeoff_figure(report, "Speed against accuracy, sweep " + std::to_string(sweep_id));
    bool say_png_note = true;
    // On stderr: with --json, stdout is the report alone. A failure exits 1, as hopper plot's.
    return write_figure_files(figure, options.plot_path, std::cerr, say_png_note) ? 0 : 1;
  };

  if (options.json) {
    nlohmann::ordered_json j;
    j["sweep_id"] = sweep_id;
    j["reference"] = report.reference;
    j["tolerance"] = report.tolerance;
    j["rate_unit"] = report.rate_unit;
    j["recommended"] = report.recommended ? nlohmann::ordered_json(*report.recommended) : nullptr;
    j["settings"] = nlohmann::ordered_json::array();
    for (const auto& s : report.settings) {
      nlohmann::ordered_json setting = nlohmann::ordered_json::object();
      for (const auto& [key, value] : s.setting) setting[key] = parameter_json(key, value);
      auto optional = [](const std::optional<double>& v) {
        return v ? nlohmann::ordered_json(*v) : nullptr;
      };
      j["settings"].push_back({{"setting", setting},
                               {"replicates", s.replicates},
                               {"jammed_runs", s.jammed_runs},
                               {"earliest_jam_fraction", optional(s.earliest_jam_fraction)},
                               {"mean_wall_s", s.mean_wall_s},
                               {"cost_s", s.cost_s},
                               {"speedup", s.speedup},
                               {"particle_steps", s.mean_particle_steps},
                               {"work_speedup", s.work_speedup},
                               {"particle_steps_per_s", s.mean_particle_steps_per_s},
                               {"rate", s.mean_rate},
                               {"rate_ci95_half_width", optional(s.rate_ci95_half_width)},
                               {"deviation", s.deviation},
                               {"deviation_ci95_half_width", optional(s.deviation_ci95_half_width)},
                               {"paired", s.paired},
                               {"within_noise", s.within_noise},
                               {"pareto", s.pareto}});
    }
    j["runs_without_rate"] = without_rate;
    j["notes"] = report.notes;
    std::cout << j.dump(2) << '\n';
    return write_figure();
  }

  std::cout
      << "Speed-accuracy study, sweep " << sweep_id << ": " << runs.size()
      << " runs; deviation = rate / reference rate - 1; * = on the Pareto front (no setting is"
         " both cheaper and closer)"
      << (report.per_unit_thickness
              ? "; the thickness varies, so the rates compared are per unit thickness"
              : "")
      << '\n';
  for (std::size_t i = 0; i < report.settings.size(); ++i) {
    const auto& s = report.settings[i];
    std::cout << (s.pareto ? "* " : "  ") << i << ": " << setting_text(s.setting) << '\n'
              << "      " << s.replicates << " runs";
    if (s.jammed_runs > 0) {
      std::cout << " (" << s.jammed_runs << " jammed, the earliest with "
                << text::significant(100 * *s.earliest_jam_fraction, 3)
                << "% of the fill discharged)";
    }
    std::cout << ", " << text::significant(s.mean_wall_s, 3)
              << " s each; speed against the reference " << text::significant(s.speedup, 3)
              << "x by wall time, " << text::significant(s.work_speedup, 3) << "x by work ("
              << text::significant(s.mean_particle_steps, 3) << " particle-steps at "
              << text::significant(s.mean_particle_steps_per_s, 3) << "/s); rate "
              << text::significant(s.mean_rate, 4);
    if (s.rate_ci95_half_width)
      std::cout << " +/- " << text::significant(*s.rate_ci95_half_width, 2);
    std::cout << ' ' << report.rate_unit << ", deviation "
              << text::significant(100 * s.deviation, 3) << "%";
    if (s.deviation_ci95_half_width) {
      std::cout << " +/- " << text::significant(100 * *s.deviation_ci95_half_width, 2) << "% ("
                << (s.paired ? "paired by seed: the same runs read over another window; " : "")
                << (s.within_noise ? "inside" : "outside") << " the replicate noise)";
    }
    std::cout << (i == report.reference ? "  [reference]" : "") << '\n';
  }
  for (const auto& [setting, count] : without_rate) {
    std::cout << "  no rate from " << count << " run(s) of " << setting
              << " (not finished, failed, or jammed before the window: see hopper jobs " << sweep_id
              << ")\n";
  }
  for (const std::string& note : report.notes) std::cout << "note: " << note << '\n';
  if (report.recommended) {
    const auto& r = report.settings[*report.recommended];
    std::cout << "Recommended (the cheapest within " << text::significant(100 * report.tolerance, 3)
              << "% of the reference): " << *report.recommended << ", "
              << text::significant(r.speedup, 3) << "x the reference's speed at "
              << text::significant(100 * r.deviation, 3) << "% deviation\n";
  } else {
    std::cout << "No setting is within " << text::significant(100 * report.tolerance, 3)
              << "% of the reference\n";
  }
  return write_figure();
}

}  // namespace hopper

#include "analysis/tradeoff.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <optional>

#include "analysis/statistics.hpp"
#include "text/number_text.hpp"

namespace analysis {
namespace {

TradeoffReport refuse(std::string error) {
  TradeoffReport report;
  report.error = std::move(error);
  return report;
}

struct Group {
  TradeoffSetting setting;
  std::vector<const TradeoffRun*> runs;
};

// The slab's thickness of a setting, m, where the study varies it.
std::optional<double> varied_thickness(const TradeoffSetting& setting) {
  for (const auto& [key, value] : setting) {
    if (key == kThicknessKey) return value;
  }
  return std::nullopt;
}

// The rate a study compares: per unit thickness, kg/(s m), where the thickness varies; kg/s else.
double compared_rate(const TradeoffSetting& setting, const TradeoffRun& run) {
  return run.rate_kg_s / varied_thickness(setting).value_or(1.0);
}

bool only_the_reading_differs(const TradeoffSetting& setting, const TradeoffSetting& reference) {
  if (setting.size() != reference.size()) return false;
  for (std::size_t k = 0; k < setting.size(); ++k) {
    if (setting[k].first != reference[k].first) return false;
    const bool reading = std::find(std::begin(kReadingKeys), std::end(kReadingKeys),
                                   setting[k].first) != std::end(kReadingKeys);
    if (setting[k].second != reference[k].second && !reading) return false;
  }
  return true;
}

// The half-width of the 95% interval of the per-seed differences of the compared rate, where
// both groups hold the same seeds once each and there are at least two; nullopt otherwise.
std::optional<double> paired_half_width(const Group& group, const Group& reference) {
  if (group.runs.size() != reference.runs.size() || group.runs.size() < 2) return std::nullopt;
  std::map<std::int64_t, double> reference_rates;
  for (const TradeoffRun* run : reference.runs)
    reference_rates[run->seed] = compared_rate(reference.setting, *run);
  std::vector<double> differences;
  for (const TradeoffRun* run : group.runs) {
    const auto found = reference_rates.find(run->seed);
    if (found == reference_rates.end()) return std::nullopt;
    differences.push_back(compared_rate(group.setting, *run) - found->second);
    reference_rates.erase(found);
  }
  const double n = static_cast<double>(differences.size());
  double mean = 0;
  for (double d : differences) mean += d / n;
  double squares = 0;
  for (double d : differences) squares += (d - mean) * (d - mean);
  return student_t_quantile(0.975, n - 1) * std::sqrt(squares / (n - 1) / n);
}

TradeoffSettingResult summarise(const Group& group) {
  TradeoffSettingResult r;
  r.setting = group.setting;
  r.replicates = group.runs.size();
  const double n = static_cast<double>(r.replicates);
  for (const TradeoffRun* run : group.runs) {
    r.mean_rate += compared_rate(group.setting, *run) / n;
    if (run->jammed_at_fraction) {
      ++r.jammed_runs;
      r.earliest_jam_fraction =
          std::min(r.earliest_jam_fraction.value_or(1.0), *run->jammed_at_fraction);
    }
    r.mean_wall_s += run->wall_s / n;
    r.mean_particle_steps_per_s += run->particle_steps_per_s / n;
    r.mean_particle_steps += run->wall_s * run->particle_steps_per_s / n;
  }
  if (r.replicates >= 2) {
    double squares = 0;
    for (const TradeoffRun* run : group.runs) {
      const double deviation = compared_rate(group.setting, *run) - r.mean_rate;
      squares += deviation * deviation;
    }
    const double standard_error = std::sqrt(squares / (n - 1) / n);
    r.rate_ci95_half_width = student_t_quantile(0.975, n - 1) * standard_error;
  }
  return r;
}

}  // namespace

TradeoffReport report_tradeoff(std::span<const TradeoffRun> runs, const TradeoffOptions& options) {
  if (runs.empty()) return refuse("no runs to report");
  if (!(options.tolerance >= 0 && std::isfinite(options.tolerance))) {
    return refuse("the tolerance must be finite and >= 0, got " +
                  text::significant(options.tolerance, 6));
  }
  std::vector<Group> groups;
  for (const TradeoffRun& run : runs) {
    if (!(run.rate_kg_s > 0 && std::isfinite(run.rate_kg_s)) || !(run.wall_s > 0)) {
      return refuse("a run has rate " + text::significant(run.rate_kg_s, 6) +
                    " kg/s and wall time " + text::significant(run.wall_s, 6) +
                    " s; both must be > 0");
    }
    Group* group = nullptr;
    for (Group& g : groups) {
      if (g.setting == run.setting) group = &g;
    }
    if (!group) group = &groups.emplace_back(Group{run.setting, {}});
    group->runs.push_back(&run);
  }

  TradeoffReport report;
  report.tolerance = options.tolerance;
  for (const Group& group : groups) {
    if (varied_thickness(group.setting)) report.per_unit_thickness = true;
  }
  if (report.per_unit_thickness) report.rate_unit = "kg/(s m)";
  for (const Group& group : groups) report.settings.push_back(summarise(group));
  auto& settings = report.settings;
  if (options.reference) {
    if (*options.reference >= settings.size()) {
      return refuse("reference setting " + std::to_string(*options.reference) +
                    " does not exist; the study has " + std::to_string(settings.size()) +
                    " settings (0 to " + std::to_string(settings.size() - 1) + ")");
    }
    report.reference = *options.reference;
  } else {
    // The most work, which a loaded machine cannot reorder; where two settings do about the same
    // work (the skin changes a step's cost, not the steps), the longer wall time.
    constexpr double kSameWork = 1.05;
    for (std::size_t i = 1; i < settings.size(); ++i) {
      const TradeoffSettingResult& current = settings[report.reference];
      const bool more_work =
          settings[i].mean_particle_steps > kSameWork * current.mean_particle_steps;
      const bool same_work =
          !more_work && settings[i].mean_particle_steps * kSameWork >= current.mean_particle_steps;
      if (more_work || (same_work && settings[i].mean_wall_s > current.mean_wall_s))
        report.reference = i;
    }
  }

  const TradeoffSettingResult& reference = settings[report.reference];
  for (std::size_t i = 0; i < settings.size(); ++i) {
    TradeoffSettingResult& s = settings[i];
    const std::optional<double> paired =
        i != report.reference && only_the_reading_differs(s.setting, reference.setting)
            ? paired_half_width(groups[i], groups[report.reference])
            : std::nullopt;
    s.paired = paired.has_value();
    s.cost_s = s.paired ? reference.mean_wall_s : s.mean_wall_s;
    s.speedup = reference.mean_wall_s / s.cost_s;
    s.work_speedup = s.paired ? 1.0 : reference.mean_particle_steps / s.mean_particle_steps;
    s.deviation = (s.mean_rate - reference.mean_rate) / reference.mean_rate;
    if (paired) {
      s.deviation_ci95_half_width = *paired / reference.mean_rate;
      s.within_noise = std::abs(s.deviation) <= *s.deviation_ci95_half_width;
    } else if (s.rate_ci95_half_width && reference.rate_ci95_half_width) {
      const double own = *s.rate_ci95_half_width;
      const double theirs = &s == &reference ? 0.0 : *reference.rate_ci95_half_width;
      s.deviation_ci95_half_width = std::hypot(own, theirs) / reference.mean_rate;
      s.within_noise = std::abs(s.deviation) <= *s.deviation_ci95_half_width;
    }
  }
  for (TradeoffSettingResult& s : settings) {
    s.pareto = true;
    for (const TradeoffSettingResult& other : settings) {
      const bool as_cheap = other.cost_s <= s.cost_s;
      const bool as_close = std::abs(other.deviation) <= std::abs(s.deviation);
      const bool better =
          other.cost_s < s.cost_s || std::abs(other.deviation) < std::abs(s.deviation);
      if (&other != &s && as_cheap && as_close && better) s.pareto = false;
    }
  }
  if (!reference.deviation_ci95_half_width) {
    report.notes.push_back(
        "the reference has one run: no interval, so no deviation can be told from the noise");
  } else if (*reference.deviation_ci95_half_width > options.tolerance) {
    report.notes.push_back(
        "the reference's own 95% interval, +/- " +
        text::significant(100 * *reference.deviation_ci95_half_width, 6) +
        "% of its rate, is wider than the tolerance " +
        text::significant(100 * options.tolerance, 6) +
        "%: deviations at the tolerance's level are not resolved; run more seeds");
  }
  if (reference.jammed_runs > 0) {
    report.notes.push_back(
        std::to_string(reference.jammed_runs) + " of the reference's " +
        std::to_string(reference.replicates) + " runs jammed, the earliest with " +
        text::significant(100 * *reference.earliest_jam_fraction, 6) +
        "% of the fill discharged: a jammed run's rate is that of the flow before the jam");
  }
  for (std::size_t i = 0; i < settings.size(); ++i) {
    if (std::abs(settings[i].deviation) > options.tolerance) continue;
    if (!report.recommended || settings[i].cost_s < settings[*report.recommended].cost_s) {
      report.recommended = i;
    }
  }
  return report;
}

}  // namespace analysis

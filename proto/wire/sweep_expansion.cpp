#include "wire/sweep_expansion.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <set>

#include "text/closest_name.hpp"
#include "text/number_text.hpp"
#include "wire/scene_codec.hpp"
#include "wire/scene_hash.hpp"
#include "wire/scene_values.hpp"

namespace wire {
namespace {

constexpr std::size_t kMaxAxes = 8;
constexpr std::size_t kMaxValuesPerAxis = 1000;
constexpr std::size_t kMaxReportedErrors = 20;

// The schema's row of every key a sweep axis may vary: every scalar key (a number or a choice),
// with whether it is whole, its choices and its alternative.
const std::map<std::string, dem::FieldDoc>& sweepable_rows() {
  static const std::map<std::string, dem::FieldDoc> rows = [] {
    std::map<std::string, dem::FieldDoc> by_key;
    for (dem::FieldDoc& doc : dem::scene_field_docs()) {
      if (!doc.text) by_key.emplace(doc.key, std::move(doc));
    }
    return by_key;
  }();
  return rows;
}

bool sweepable(const std::string& key) {
  return sweepable_rows().count(key) > 0;
}

void apply(dem::RawScene& keys, const std::string& key, double value) {
  // The schema refuses a scene that gives both of two alternatives: the axis's value replaces
  // the base's other key.
  if (const std::string& other = sweepable_rows().at(key).alternative; !other.empty()) {
    keys.erase(other);
  }
  keys[key] = axis_value_text(key, value);
}

// Bo = 0 is the dry limit: no liquid at all, so the dry kernel runs. Applied after every axis, so
// that a later liquid axis cannot bring one liquid key back.
void dry_if_no_bond(dem::RawScene& keys,
                    const std::vector<std::pair<std::string, double>>& parameters) {
  for (const auto& [key, value] : parameters) {
    if (key == "liquid.bond_number" && value == 0) {
      std::erase_if(keys, [](const auto& entry) { return entry.first.rfind("liquid.", 0) == 0; });
    }
  }
}

std::string describe(const std::vector<std::pair<std::string, double>>& parameters) {
  if (parameters.empty()) return "the base scene";
  std::string text = "job (";
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    if (i) text += ", ";
    text +=
        parameters[i].first + " = " + axis_value_text(parameters[i].first, parameters[i].second);
  }
  return text + ")";
}

// Checks the axes themselves; returns the number of jobs they expand to (0 on an error).
std::size_t check_axes(const hopper::v1::SweepSpec& spec, const SweepLimits& limits,
                       SweepExpansion& out) {
  // Proto enums are open: an unknown number arrives as itself, and would run as a grid.
  if (!hopper::v1::Combination_IsValid(spec.combination())) {
    out.errors.push_back({"combination", std::to_string(spec.combination()) +
                                             " is not a combination; allowed GRID (1), LIST (2) "
                                             "or unset (GRID)"});
    return 0;
  }
  const auto& axes = spec.axes();
  if (static_cast<std::size_t>(axes.size()) > kMaxAxes) {
    out.errors.push_back({"axes", std::to_string(axes.size()) + " axes; at most " +
                                      std::to_string(kMaxAxes) + " are allowed"});
    return 0;
  }
  std::set<std::string> seen;
  for (int a = 0; a < axes.size(); ++a) {
    const auto& axis = axes[a];
    const std::string where = "axes[" + std::to_string(a) + "]";
    if (!sweepable(axis.key())) {
      const auto meant = text::closest_name(axis.key(), sweep_axis_keys());
      out.errors.push_back({where + ".key", dem::quoted_for_message(axis.key()) +
                                                " cannot be varied" +
                                                (meant ? " (did you mean '" + *meant + "'?)" : "") +
                                                "; an axis varies a scalar key of the scene "
                                                "schema (hopper scene-keys lists them)"});
      continue;
    }
    if (!seen.insert(axis.key()).second) {
      out.errors.push_back({where + ".key", axis.key() + " is varied by two axes"});
    }
    const auto count = static_cast<std::size_t>(axis.values_size());
    if (count == 0 || count > kMaxValuesPerAxis) {
      out.errors.push_back({where + ".values", std::to_string(count) + " values for " + axis.key() +
                                                   "; allowed 1 to " +
                                                   std::to_string(kMaxValuesPerAxis)});
    }
    const std::vector<std::string>& names = axis_value_names(axis.key());
    for (int v = 0; v < axis.values_size(); ++v) {
      const double value = axis.values(v);
      const bool whole = value == std::floor(value) && std::abs(value) <= 9.007199254740992e15;
      const bool named = names.empty() || (whole && value >= 0 && value < std::ssize(names));
      if (!std::isfinite(value) || (whole_number_key(axis.key()) && !whole) || !named) {
        std::string message = axis_value_text("", value) + " is not a valid " + axis.key();
        for (std::size_t code = 0; code < names.size(); ++code) {
          message += (code ? ", " : "; one of ") + std::to_string(code) + " (" + names[code] + ")";
        }
        out.errors.push_back({where + ".values[" + std::to_string(v) + "]", message});
      }
    }
  }
  if (!out.errors.empty()) return 0;

  const bool list = spec.combination() == hopper::v1::LIST;
  double jobs = 1;
  for (const auto& axis : axes) {
    if (list) {
      if (axis.values_size() != axes[0].values_size()) {
        out.errors.push_back({"axes", "a list sweep needs axes of equal length; " + axes[0].key() +
                                          " has " + std::to_string(axes[0].values_size()) +
                                          " values, " + axis.key() + " " +
                                          std::to_string(axis.values_size())});
        return 0;
      }
      jobs = axis.values_size();
    } else {
      jobs *= axis.values_size();
    }
  }
  const int seeds = spec.has_replicates() ? spec.replicates().max_seeds() : 1;
  if (jobs * seeds > static_cast<double>(limits.max_jobs)) {
    out.errors.push_back(
        {"axes", "the sweep expands to " + axis_value_text("", jobs * seeds) + " jobs" +
                     (seeds > 1 ? " (" + axis_value_text("", jobs) + " points, up to " +
                                      std::to_string(seeds) + " seeds each)"
                                : std::string()) +
                     "; this server accepts at most " + std::to_string(limits.max_jobs)});
    out.over_limit = true;
    return 0;
  }
  return static_cast<std::size_t>(jobs);
}

// Checks replicates by precision; false on an error.
bool check_replicates(const hopper::v1::SweepSpec& spec, SweepExpansion& out) {
  if (!spec.has_replicates()) return true;
  const hopper::v1::Replicates& r = spec.replicates();
  const std::size_t errors_before = out.errors.size();
  if (!(r.until_relative_ci95() > 0 && r.until_relative_ci95() <= 1)) {
    out.errors.push_back({"replicates.until_relative_ci95",
                          text::shortest(r.until_relative_ci95()) +
                              " is not a relative half-width; allowed (0, 1] (0.02 is 2% of the "
                              "mean rate)"});
  }
  if (r.min_seeds() < 2 || r.min_seeds() > static_cast<int>(kMaxValuesPerAxis)) {
    out.errors.push_back({"replicates.min_seeds", std::to_string(r.min_seeds()) +
                                                      " seeds; allowed 2 to " +
                                                      std::to_string(kMaxValuesPerAxis) +
                                                      " (an interval needs two rates)"});
  } else if (r.max_seeds() < r.min_seeds() || r.max_seeds() > static_cast<int>(kMaxValuesPerAxis)) {
    out.errors.push_back({"replicates.max_seeds", std::to_string(r.max_seeds()) +
                                                      " seeds; allowed min_seeds (" +
                                                      std::to_string(r.min_seeds()) + ") to " +
                                                      std::to_string(kMaxValuesPerAxis)});
  }
  for (const auto& axis : spec.axes()) {
    if (axis.key() == "seed") {
      out.errors.push_back({"replicates",
                            "replicates by precision choose the seeds (1, 2, ...) and cannot be "
                            "combined with a seed axis; remove one of them"});
    }
  }
  return out.errors.size() == errors_before;
}

}  // namespace

bool whole_number_key(const std::string& key) {
  const auto row = sweepable_rows().find(key);
  return row != sweepable_rows().end() && row->second.whole_number;
}

const std::vector<std::string>& axis_value_names(const std::string& key) {
  static const std::vector<std::string> none;
  const auto row = sweepable_rows().find(key);
  return row == sweepable_rows().end() ? none : row->second.choices;
}

std::string axis_value_names_text(const std::string& key) {
  std::string text;
  for (const std::string& name : axis_value_names(key)) text += (text.empty() ? "" : ", ") + name;
  return text;
}

std::optional<double> axis_value_of_name(const std::string& key, const std::string& name) {
  const std::vector<std::string>& names = axis_value_names(key);
  const auto found = std::find(names.begin(), names.end(), name);
  if (found == names.end()) return std::nullopt;
  return static_cast<double>(found - names.begin());
}

std::string axis_value_text(const std::string& key, double value) {
  const std::vector<std::string>& names = axis_value_names(key);
  if (!names.empty() && value >= 0 && value < std::ssize(names)) {
    return names[static_cast<std::size_t>(value)];
  }
  if (whole_number_key(key)) return std::to_string(static_cast<std::int64_t>(value));
  return text::shortest(value);
}

std::string parameter_text(const std::string& key, double value, int digits) {
  return axis_value_names(key).empty() ? text::significant(value, digits)
                                       : axis_value_text(key, value);
}

const std::vector<std::string>& sweep_axis_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const auto& [key, row] : sweepable_rows()) k.push_back(key);
    return k;
  }();
  return keys;
}

namespace {

// The spec as it runs: a choice axis given by name (Axis.names) by the names' positions in the
// schema's list, and the replicates' defaults filled in. nullopt on an error (in `out`).
std::optional<hopper::v1::SweepSpec> normalized(const hopper::v1::SweepSpec& spec,
                                                SweepExpansion& out) {
  hopper::v1::SweepSpec numbered = spec;
  if (numbered.has_replicates()) {
    *numbered.mutable_replicates() = effective_replicates(numbered.replicates());
  }
  for (int a = 0; a < numbered.axes_size(); ++a) {
    hopper::v1::Axis& axis = *numbered.mutable_axes(a);
    if (axis.names().empty()) continue;
    const std::string where = "axes[" + std::to_string(a) + "].names";
    if (axis_value_names(axis.key()).empty()) {
      out.errors.push_back({where, dem::quoted_for_message(axis.key()) +
                                       " is not a choice key; give its values as numbers"});
      continue;
    }
    if (!axis.values().empty()) {
      out.errors.push_back({where, "give " + axis.key() + " values or names, not both"});
      continue;
    }
    for (int n = 0; n < axis.names_size(); ++n) {
      if (const auto value = axis_value_of_name(axis.key(), axis.names(n))) {
        axis.add_values(*value);
      } else {
        out.errors.push_back({where + "[" + std::to_string(n) + "]",
                              dem::quoted_for_message(axis.names(n)) + " is not a " + axis.key() +
                                  "; one of " + axis_value_names_text(axis.key())});
      }
    }
    axis.clear_names();
  }
  if (!out.errors.empty()) return std::nullopt;
  return numbered;
}

}  // namespace

hopper::v1::Replicates effective_replicates(const hopper::v1::Replicates& asked) {
  constexpr int kDefaultMinSeeds = 5;  // docs/sweeps.md: the coverage it buys
  constexpr int kDefaultMaxSeeds = 24;
  hopper::v1::Replicates effective = asked;
  if (effective.min_seeds() == 0) effective.set_min_seeds(kDefaultMinSeeds);
  if (effective.max_seeds() == 0) effective.set_max_seeds(kDefaultMaxSeeds);
  return effective;
}

SweepExpansion expand_sweep(const hopper::v1::SweepSpec& named_spec, const SweepLimits& limits) {
  SweepExpansion out;
  const std::optional<hopper::v1::SweepSpec> numbered = normalized(named_spec, out);
  if (!numbered) return out;
  const hopper::v1::SweepSpec& spec = *numbered;
  if (!check_replicates(spec, out)) return out;
  const std::size_t point_count = check_axes(spec, limits, out);
  if (point_count == 0) return out;
  // Replicates by precision: every point once per seed, seeds varying slowest, so that the queue
  // (in index order) runs each point's first seeds before anyone's later ones.
  const bool replicates = spec.has_replicates();
  const std::size_t seeds =
      replicates ? static_cast<std::size_t>(spec.replicates().max_seeds()) : 1;
  const std::size_t job_count = point_count * seeds;

  const dem::RawScene base = scene_to_keys(spec.base());
  const bool list = spec.combination() == hopper::v1::LIST;
  std::set<std::pair<std::string, std::string>> reported;
  std::size_t suppressed_errors = 0;
  auto report = [&](std::vector<dem::FieldError>& into, const dem::FieldError& problem,
                    const std::string& job) {
    if (!reported.insert({problem.key, problem.message}).second) return;
    if (into.size() >= kMaxReportedErrors) {
      if (&into == &out.errors) ++suppressed_errors;
      return;
    }
    into.push_back({problem.key, job + ": " + problem.message});
  };

  for (std::size_t index = 0; index < job_count; ++index) {
    ExpandedJob job;
    job.index = static_cast<int>(index);
    dem::RawScene keys = base;
    const std::size_t point = index % point_count;
    if (replicates) {
      const auto seed = static_cast<int>(index / point_count) + 1;
      job.replicate_point = static_cast<int>(point);
      job.held = seed > spec.replicates().min_seeds();
      job.parameters.emplace_back("seed", seed);
      apply(keys, "seed", seed);
    }
    // Grid order: the last axis varies fastest.
    std::size_t rest = point;
    std::vector<int> position(spec.axes_size());
    for (int a = spec.axes_size() - 1; a >= 0; --a) {
      const int size = spec.axes(a).values_size();
      position[a] = list ? static_cast<int>(point) : static_cast<int>(rest % size);
      rest /= size;
    }
    for (int a = 0; a < spec.axes_size(); ++a) {
      const auto& axis = spec.axes(a);
      const double value = axis.values(position[a]);
      job.parameters.emplace_back(axis.key(), value);
      apply(keys, axis.key(), value);
    }
    dry_if_no_bond(keys, job.parameters);
    const std::string name = describe(job.parameters);
    dem::SceneParseResult parsed = dem::parse_scene(keys);
    for (const dem::FieldError& error : parsed.errors) report(out.errors, error, name);
    for (const dem::FieldError& warning : parsed.warnings) report(out.warnings, warning, name);
    if (!parsed.scene) continue;
    if (parsed.scene->particles.count > limits.max_particles) {
      report(out.errors,
             {"particles.count", std::to_string(parsed.scene->particles.count) +
                                     " particles; this server accepts at most " +
                                     std::to_string(limits.max_particles) + " per scene"},
             name);
      out.over_limit = true;
      continue;
    }
    if (!out.errors.empty()) continue;
    for (const dem::FieldError& error : scene_from_keys(keys, job.scene)) {
      report(out.errors, error, name);
    }
    job.resolved = *parsed.scene;
    job.scene_hash = scene_hash(job.resolved);
    job.run_hash = run_hash(job.resolved);
    job.values = scene_values(job.resolved);
    out.jobs.push_back(std::move(job));
  }
  if (suppressed_errors > 0) {
    out.errors.push_back({"axes", "and " + std::to_string(suppressed_errors) + " more problems"});
  }
  if (!out.errors.empty()) out.jobs.clear();
  return out;
}

}  // namespace wire

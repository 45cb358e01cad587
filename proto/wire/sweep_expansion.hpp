// A sweep (a base scene and the axes to vary) expanded into its jobs, each validated by the
// solver's schema. The client calls it to check a sweep before submitting it, the server to
// accept it: the same code gives the same messages on both sides.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dem/scene.hpp"
#include "hopper/v1/service.pb.h"
#include "wire/new_job.hpp"

namespace wire {

struct ExpandedJob : NewJob {
  dem::Scene resolved;  // the scene the job's wire scene parses to
};

struct SweepLimits {
  std::size_t max_jobs = 10000;
  std::int64_t max_particles = 2000000;  // per scene
};

struct SweepExpansion {
  std::vector<ExpandedJob> jobs;  // empty when there are errors
  // The key is the sweep field or scene key at fault; each distinct problem appears once, naming
  // the first job (by its parameters) that has it.
  std::vector<dem::FieldError> errors;
  std::vector<dem::FieldError> warnings;
  bool over_limit = false;  // an error is a limit of SweepLimits, not an invalid value
};

// The scene keys an axis may vary: every scalar key of the schema (all but the free-text name).
const std::vector<std::string>& sweep_axis_keys();

// An axis carries numbers. A choice key's values are the positions of its names in the schema
// (hopper.thickness_boundary 0 is periodic, 1 is walls). Empty for every other key.
const std::vector<std::string>& axis_value_names(const std::string& key);

// Those names for a message: "periodic, walls".
std::string axis_value_names_text(const std::string& key);

// The number of a name of an enumerated key; nullopt for a numeric key or an unknown name.
std::optional<double> axis_value_of_name(const std::string& key, const std::string& name);

// An axis whose values must be whole numbers: the schema's integer keys (seed, particles.count,
// ...) and its choice keys.
bool whole_number_key(const std::string& key);

// An axis value as a scene file writes it: the name of a choice key's value, a whole number for
// an integer key, the shortest exact decimal otherwise.
std::string axis_value_text(const std::string& key, double value);

// An axis value for a table or a legend: the name of a choice key's value ("walls"), else the
// number to `digits` significant digits.
std::string parameter_text(const std::string& key, double value, int digits = 4);

// Replicates by precision as they run: min_seeds 5 and max_seeds 24 where the request leaves them
// unset (0).
hopper::v1::Replicates effective_replicates(const hopper::v1::Replicates& asked);

SweepExpansion expand_sweep(const hopper::v1::SweepSpec& spec, const SweepLimits& limits);

}  // namespace wire

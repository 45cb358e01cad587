// Sweep files (scenes/*.sweep.yaml): a base scene file and the axes to vary, read into the wire's
// SweepSpec and checked by the same expansion the server runs (docs/sweeps.md).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hopper/v1/service.pb.h"
#include "wire/sweep_expansion.hpp"

namespace hopper {

struct SweepFileResult {
  std::optional<hopper::v1::SweepSpec> spec;  // set exactly when errors is empty
  std::size_t jobs = 0;                       // what the sweep expands to
  std::vector<std::string> errors;            // "file[:line]: key: message"
  std::vector<std::string> warnings;
};

SweepFileResult read_sweep_file(const std::filesystem::path& path,
                                const wire::SweepLimits& limits = {});
// The same on a sweep file's text: `source` (a file name) prefixes each message, and a relative
// `scene` is read from `base_directory`.
SweepFileResult read_sweep_text(const std::string& text, const std::string& source,
                                const std::filesystem::path& base_directory,
                                const wire::SweepLimits& limits = {});

}  // namespace hopper

// `hopper export ID --out DIR`: a sweep's (or with --job, one job's) results as files, each job
// with its summary, its resolved scene (a scene file that `hopper run` reproduces the job from, to
// the bit) and its M(t) curve, the sweep with its results table and fit (docs/cli.md).
#pragma once

#include <cstdint>
#include <string>

#include "service_commands.hpp"

namespace hopper {

struct ExportOptions {
  std::int64_t id = 0;
  bool job = false;  // id is a job's, not a sweep's
  std::string out_dir;
};

int export_command(const Connection& connection, const ExportOptions& options);

}  // namespace hopper

// `hopper demo`: a server on a local SQLite file, workers on this machine's cores, the default
// sweep submitted and watched, the results printed. The README's first command.
#pragma once

#include <string>

namespace hopper {

struct DemoOptions {
  std::string directory = "out/demo";  // database, tokens, logs (kept afterwards)
  std::string sweep_path = "scenes/demo.sweep.yaml";
  int workers = 0;  // 0: one per core
};

// Exit codes as `watch`: 0 every job succeeded, 4 some did not, 1 the service could not start,
// 2 an invalid sweep file.
int demo_command(const DemoOptions& options);

}  // namespace hopper

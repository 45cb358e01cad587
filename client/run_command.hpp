// `hopper run SCENE.yaml`: one scene in-process, no server.
#pragma once

#include <optional>
#include <string>

namespace hopper {

struct RunOptions {
  std::string scene_path;
  bool json = false;
  std::string vtk_dir;     // empty: no frames
  std::string output_dir;  // empty: no files
  bool quiet = false;
  int threads = 1;  // solver threads for the one scene
};

// Exit codes (docs/cli.md): 0 completed or jammed, 1 I/O error, 2 invalid scene, 3 diverged,
// 130 cancelled by SIGINT. (Usage errors exit 64 from main.)
int run_command(const RunOptions& options);

}  // namespace hopper

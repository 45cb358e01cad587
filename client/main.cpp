// hopper: the command-line client. For now `run` (one scene in-process) and `scene-keys`.
#include <CLI/CLI.hpp>
#include <iostream>

#include "dem/scene.hpp"
#include "run_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"hopper: wet, cohesive granular discharge from a rectangular hopper by DEM"};
  app.require_subcommand(1);

  hopper::RunOptions run;
  CLI::App* run_cmd = app.add_subcommand("run", "Run one scene in-process and print its summary");
  run_cmd->add_option("scene", run.scene_path, "Scene file (YAML); see docs/scene.md")
      ->required()
      ->check(CLI::ExistingFile);
  run_cmd->add_flag("--json", run.json, "Print only the JSON summary on stdout");
  run_cmd->add_option("--vtk", run.vtk_dir, "Write VTK particle frames into this directory");
  run_cmd->add_option("--out", run.output_dir,
                      "Write summary.json and discharge.csv (M(t)) into this directory");
  run_cmd->add_flag("--quiet", run.quiet, "No progress on stderr");

  CLI::App* keys_cmd =
      app.add_subcommand("scene-keys", "Print every scene key with its unit, range and default");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end here with 0; every usage error exits 64 (EX_USAGE).
    return app.exit(e) == 0 ? 0 : 64;
  }
  if (*run_cmd) return hopper::run_command(run);
  if (*keys_cmd) {
    std::cout << dem::scene_schema_markdown();
    return 0;
  }
  return 1;
}

// hopper: the command-line client. `run` and `scene-keys` work alone; the other commands talk to
// a hopper-server (docs/cli.md).
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>

#include "dem/scene.hpp"
#include "dem/version.hpp"
#include "demo_command.hpp"
#include "export_command.hpp"
#include "fit_command.hpp"
#include "plot_command.hpp"
#include "predict_command.hpp"
#include "run_command.hpp"
#include "service_commands.hpp"
#include "tradeoff_command.hpp"

namespace {

// --server, --token-file and TLS, on every command that talks to a server and before the
// command's name (`hopper --server H:P watch 3`). Precedence: the flag after the name, the flag
// before it, the environment (resolved in main once the command line is parsed).
void add_connection(CLI::App* command, hopper::Connection& connection) {
  command->add_option("--server", connection.channel.address,
                      "HOST:PORT of the hopper-server (default: $HOPPER_SERVER)");
  command
      ->add_option("--token-file", connection.token_file,
                   "file holding a client token (default: $HOPPER_TOKEN_FILE)")
      ->check(CLI::ExistingFile);
  command
      ->add_option("--tls-ca", connection.channel.tls_ca_file,
                   "PEM roots to verify the server's certificate; enables TLS")
      ->check(CLI::ExistingFile);
  command->add_option("--tls-server-name", connection.channel.tls_server_name,
                      "name to check in the server's certificate, if not the --server host");
}

// The choices a fit depends on, alike on every command that fits (fit, predict, plot); the
// angle threshold only where the critical angle is shown.
void add_fit_choices(CLI::App* command, hopper::FitChoices& choices, bool angle_threshold = true) {
  command
      ->add_option("--form", choices.form,
                   "C(Bo) form: best (by AIC), linear, exponential, power_law")
      ->check(CLI::IsMember({"best", "linear", "exponential", "power_law"}))
      ->capture_default_str();
  if (angle_threshold) {
    command
        ->add_option("--angle-threshold", choices.angle_threshold,
                     "Fraction above the high-angle plateau that marks the critical angle")
        ->check(CLI::Range(0.001, 10.0))
        ->capture_default_str();
  }
  command->add_flag("--include-jammed", choices.include_jammed,
                    "Fit the jammed runs too (left out by default: an arch slowed each before it "
                    "stopped the flow)");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hopper: wet, cohesive granular discharge from a rectangular hopper by DEM"};
  app.set_version_flag("--version", std::string("hopper ") + dem::version_line());
  app.require_subcommand(1);

  hopper::RunOptions run;
  CLI::App* run_cmd = app.add_subcommand("run", "Run one scene in-process and print its summary");
  run_cmd->add_option("scene", run.scene_path, "Scene file (YAML); see docs/scene.md")->required();
  run_cmd->add_flag("--json", run.json, "Print only the JSON summary on stdout");
  run_cmd->add_option("--vtk", run.vtk_dir, "Write VTK particle frames into this directory");
  run_cmd->add_option("--out", run.output_dir,
                      "Write summary.json and discharge.csv (M(t)) into this directory");
  run_cmd->add_flag("--quiet", run.quiet, "No progress on stderr");
  run_cmd
      ->add_option("--threads", run.threads,
                   "Solver threads for this scene; the result is deterministic for a given count")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();

  CLI::App* keys_cmd =
      app.add_subcommand("scene-keys", "Print every scene key with its unit, range and default");

  hopper::Connection connection;
  hopper::SubmitOptions submit;
  CLI::App* submit_cmd =
      app.add_subcommand("submit", "Validate a sweep file, submit it and print the sweep id");
  submit_cmd->add_option("sweep", submit.sweep_path, "Sweep file (YAML); see docs/sweeps.md")
      ->required()
      ->check(CLI::ExistingFile);
  submit_cmd->add_flag("--json", submit.json, R"(Print {"sweep_id": ..., "jobs": N} only)");
  submit_cmd->add_flag("--force", submit.force, "Run every job even if its scene has a result");
  submit_cmd->add_option("--request-id", submit.request_id,
                         "Idempotency key: submitting again with it returns the same sweep");
  add_connection(submit_cmd, connection);

  std::int64_t sweep_id = 0;
  auto add_sweep_id = [&](CLI::App* command) {
    command->add_option("id", sweep_id, "Sweep id")->required()->check(CLI::PositiveNumber);
    add_connection(command, connection);
  };
  CLI::App* watch_cmd = app.add_subcommand(
      "watch", "Follow a sweep's job states and progress until it ends (exit 4 if a job failed)");
  add_sweep_id(watch_cmd);
  std::string format = "table";
  CLI::App* results_cmd = app.add_subcommand("results", "One row per job: parameters, state, rate");
  add_sweep_id(results_cmd);
  results_cmd->add_option("--format", format, "table, csv or json")
      ->check(CLI::IsMember({"table", "csv", "json"}))
      ->capture_default_str();
  hopper::FitOptions fit;
  CLI::App* fit_cmd = app.add_subcommand(
      "fit", "Beverloo C and k per Bond number, C(Bo) and the critical half-angle of a sweep");
  add_sweep_id(fit_cmd);
  fit_cmd->add_flag("--json", fit.json, "Print the fits as JSON");
  add_fit_choices(fit_cmd, fit.choices);
  hopper::PredictOptions predict;
  CLI::App* predict_cmd = app.add_subcommand(
      "predict",
      "The rate the sweep's fitted correlation gives at a Bond number and outlet width, with its "
      "95% prediction interval, or the outlet width for a rate");
  add_sweep_id(predict_cmd);
  predict_cmd->add_option("--bond-number", predict.bond_number, "Bond number Bo (0 for dry)")
      ->required()
      ->check(CLI::Range(0.0, 1e6));
  CLI::Option* width_option =
      predict_cmd->add_option("--outlet-width-m", predict.outlet_width_m, "Outlet width W_o, m")
          ->check(CLI::Range(1e-9, 100.0));
  CLI::Option* rate_option =
      predict_cmd
          ->add_option("--rate-kg-s", predict.rate_kg_s,
                       "Target discharge rate, kg/s: predict the outlet width that gives it")
          ->check(CLI::Range(1e-12, 1e9))
          ->excludes(width_option);
  width_option->excludes(rate_option);
  predict_cmd
      ->add_option("--half-angle-deg", predict.half_angle_deg,
                   "Hopper half-angle, degrees; needed when the sweep has several")
      ->check(CLI::Range(0.0, 90.0));
  predict_cmd
      ->add_option("--liquid-content", predict.liquid_content,
                   "Liquid content V/V_p; needed when the sweep has several at that Bo")
      ->check(CLI::Range(0.0, 1.0));
  add_fit_choices(predict_cmd, predict.fit, /*angle_threshold=*/false);
  predict_cmd->add_flag("--json", predict.json, "Print the prediction as JSON");
  predict_cmd->callback([&] {
    if (width_option->count() == 0 && rate_option->count() == 0) {
      throw CLI::RequiredError("--outlet-width-m or --rate-kg-s (one of them)");
    }
  });
  std::string plot_dir = "plots";
  CLI::App* plot_cmd = app.add_subcommand(
      "plot", "Write the sweep's figures as SVG (PNG too where rsvg-convert is installed)");
  add_sweep_id(plot_cmd);
  plot_cmd->add_option("--out", plot_dir, "Directory for the figures")->capture_default_str();
  hopper::FitChoices plot_fit;
  add_fit_choices(plot_cmd, plot_fit);
  CLI::App* cancel_cmd = app.add_subcommand("cancel", "Cancel a sweep's queued and running jobs");
  add_sweep_id(cancel_cmd);
  std::int64_t job_id = 0;
  CLI::App* cancel_job_cmd = app.add_subcommand(
      "cancel-job", "Cancel one job: at once if queued, at its next heartbeat if running");
  cancel_job_cmd->add_option("job", job_id, "Job id (hopper jobs SWEEP lists them)")
      ->required()
      ->check(CLI::PositiveNumber);
  add_connection(cancel_job_cmd, connection);
  hopper::ExportOptions export_options;
  CLI::App* export_cmd = app.add_subcommand(
      "export", "Write a sweep's (or one job's) summaries, resolved scenes, M(t) and fit as files");
  export_cmd->add_option("id", export_options.id, "Sweep id, or with --job a job id")
      ->required()
      ->check(CLI::PositiveNumber);
  export_cmd->add_flag("--job", export_options.job,
                       "The id is a job's (hopper jobs SWEEP lists them)");
  export_cmd->add_option("--out", export_options.out_dir, "Directory to write into (created)")
      ->required();
  add_connection(export_cmd, connection);
  CLI::App* jobs_cmd = app.add_subcommand("jobs", "List a sweep's jobs and their states");
  add_sweep_id(jobs_cmd);
  CLI::App* sweeps_cmd = app.add_subcommand("sweeps", "List the server's sweeps, newest first");
  add_connection(sweeps_cmd, connection);
  std::string health_service;
  CLI::App* health_cmd = app.add_subcommand(
      "health", "Ask the server's gRPC health service; exit 0 only if it is SERVING (a probe)");
  health_cmd->add_option("--service", health_service,
                         "one service by name (hopper.v1.HopperService); default: the server");
  add_connection(health_cmd, connection);

  hopper::TradeoffOptions tradeoff;
  CLI::App* tradeoff_cmd = app.add_subcommand(
      "tradeoff", "Plan and submit a speed-accuracy study of a scene (docs/speed-accuracy.md)");
  tradeoff_cmd->add_option("scene", tradeoff.scene_path, "Scene file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  tradeoff_cmd->add_option("--vary", tradeoff.vary,
                           "KEY=V1,V2,...: a numerical setting and its values (repeatable); "
                           "default: time-step fraction, stiffness and skin around the scene's");
  tradeoff_cmd
      ->add_option("--seeds", tradeoff.seeds, "Replicates of every setting (seeds K..K+N-1)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  tradeoff_cmd
      ->add_option("--first-seed", tradeoff.first_seed,
                   "K: the first replicate's seed (fresh seeds add replicates to a study)")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{1} << 50))
      ->capture_default_str();
  tradeoff_cmd->add_flag("--dry-run", tradeoff.dry_run, "Print the plan and submit nothing");
  tradeoff_cmd->add_flag("--json", tradeoff.submit.json,
                         R"(Print {"sweep_id": ..., "jobs": N} after the plan)");
  tradeoff_cmd->add_flag("--force", tradeoff.submit.force,
                         "Run every job even if its scene has a result");
  add_connection(tradeoff_cmd, connection);
  hopper::TradeoffReportOptions tradeoff_report;
  std::size_t reference = 0;
  CLI::App* tradeoff_report_cmd =
      app.add_subcommand("tradeoff-report",
                         "Per setting of a study: cost, rate with its interval, deviation, Pareto "
                         "front, recommendation");
  add_sweep_id(tradeoff_report_cmd);
  tradeoff_report_cmd
      ->add_option("--tolerance", tradeoff_report.tolerance,
                   "Largest |rate deviation| from the reference to recommend, as a fraction")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  CLI::Option* reference_option = tradeoff_report_cmd->add_option(
      "--reference", reference,
      "Index of the reference setting (default: the one doing the most work, in particle-steps)");
  tradeoff_report_cmd->add_flag("--json", tradeoff_report.json, "Print the report as JSON");
  tradeoff_report_cmd->add_option("--plot", tradeoff_report.plot_path,
                                  "Also write the report's figure to this SVG file (and a PNG "
                                  "beside it where a converter is installed)");

  hopper::DemoOptions demo;
  CLI::App* demo_cmd = app.add_subcommand(
      "demo", "Start a local server and workers, run the default sweep, print the results");
  demo_cmd->add_option("--dir", demo.directory, "Database, tokens and logs (kept afterwards)")
      ->capture_default_str();
  demo_cmd->add_option("--sweep", demo.sweep_path, "Sweep file to run")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  demo_cmd->add_option("--workers", demo.workers, "Worker processes; 0 is one per core")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();

  hopper::Connection before_command;
  add_connection(&app, before_command);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end here with 0; every usage error exits 64 (EX_USAGE).
    return app.exit(e) == 0 ? 0 : 64;
  }
  for (CLI::App* command : app.get_subcommands()) {
    auto resolve = [&](const char* flag, std::string& value, const std::string& before,
                       const char* variable) {
      const CLI::Option* own = command->get_option_no_throw(flag);
      if (!own || own->count() > 0) return;
      if (app.get_option(flag)->count() > 0) {
        value = before;
      } else if (const char* from_environment = variable ? std::getenv(variable) : nullptr) {
        value = from_environment;
      }
    };
    resolve("--server", connection.channel.address, before_command.channel.address,
            "HOPPER_SERVER");
    resolve("--token-file", connection.token_file, before_command.token_file, "HOPPER_TOKEN_FILE");
    resolve("--tls-ca", connection.channel.tls_ca_file, before_command.channel.tls_ca_file,
            nullptr);
    resolve("--tls-server-name", connection.channel.tls_server_name,
            before_command.channel.tls_server_name, nullptr);
  }
  if (*run_cmd) return hopper::run_command(run);
  if (*keys_cmd) {
    std::cout << dem::scene_schema_markdown();
    return 0;
  }
  if (*submit_cmd) return hopper::submit_command(connection, submit);
  if (*watch_cmd) return hopper::watch_command(connection, sweep_id);
  if (*results_cmd) {
    const auto f = format == "csv"    ? hopper::ResultsFormat::csv
                   : format == "json" ? hopper::ResultsFormat::json
                                      : hopper::ResultsFormat::table;
    return hopper::results_command(connection, sweep_id, f);
  }
  if (*cancel_cmd) return hopper::cancel_command(connection, sweep_id);
  if (*cancel_job_cmd) return hopper::cancel_job_command(connection, job_id);
  if (*fit_cmd) return hopper::fit_command(connection, sweep_id, fit);
  if (*plot_cmd) return hopper::plot_command(connection, sweep_id, plot_dir, plot_fit);
  if (*predict_cmd) return hopper::predict_command(connection, sweep_id, predict);
  if (*jobs_cmd) return hopper::jobs_command(connection, sweep_id);
  if (*export_cmd) return hopper::export_command(connection, export_options);
  if (*sweeps_cmd) return hopper::sweeps_command(connection);
  if (*health_cmd) return hopper::health_command(connection, health_service);
  if (*tradeoff_cmd) return hopper::tradeoff_command(connection, tradeoff);
  if (*tradeoff_report_cmd) {
    if (reference_option->count() > 0) tradeoff_report.reference = reference;
    return hopper::tradeoff_report_command(connection, sweep_id, tradeoff_report);
  }
  if (*demo_cmd) return hopper::demo_command(demo);
  return 1;
}

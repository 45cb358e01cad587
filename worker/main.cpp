// hopper-worker: leases jobs from a hopper-server, runs the solver, streams progress back.
// docs/service.md describes the flags, shutdown and the exit codes.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <iostream>
#include <thread>

#include "dem/version.hpp"
#include "lease_loop.hpp"
#include "wire/signals.hpp"

namespace {

constexpr int kExitConfig = 2;
constexpr int kExitUsage = 64;

std::string host_name() {
  char name[256] = {};
  gethostname(name, sizeof name - 1);
  return name;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hopper-worker: runs hopper jobs leased from a hopper-server"};
  app.set_version_flag("--version", std::string("hopper-worker ") + dem::version_line());
  worker::WorkerOptions options;
  std::string token_file;
  std::string log_level = "info";
  double grace_s = 30;
  options.host = host_name();
  options.worker_id = options.host + "-" + std::to_string(getpid());
  options.solver_version = dem::solver_version();
  app.add_option("--server", options.channel.address, "HOST:PORT of the hopper-server")
      ->envname("HOPPER_SERVER")
      ->required();
  app.add_option("--token-file", token_file, "file holding this worker's token")
      ->envname("HOPPER_TOKEN_FILE")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--slots", options.slots, "jobs run at once")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_option("--threads", options.threads,
                 "solver threads of each job (slots x threads should not exceed the cores)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--tls-ca", options.channel.tls_ca_file,
                 "PEM roots to verify the server's certificate; enables TLS")
      ->envname("HOPPER_TLS_CA")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-server-name", options.channel.tls_server_name,
                 "name to check in the server's certificate, if not the --server host");
  app.add_option("--worker-id", options.worker_id, "unique id of this worker")
      ->capture_default_str();
  app.add_option(
         "--grace-s", grace_s,
         "on SIGTERM, seconds running jobs may take to finish before they are checkpointed and "
         "handed back")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();
  app.add_option("--checkpoint-interval-s", options.checkpoint_interval_s,
                 "wall seconds between checkpoints of a running job, from which its next attempt "
                 "continues (0: only when a job is handed back)")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();
  app.add_option("--sample-interval-s", options.sample_interval_s,
                 "wall seconds between progress samples sent to the server")
      ->check(CLI::Range(0.05, 3600.0))
      ->capture_default_str();
  app.add_option("--idle-poll-s", options.idle_poll_s,
                 "seconds between lease requests while the queue is empty")
      ->check(CLI::Range(0.01, 600.0))
      ->capture_default_str();
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitUsage;
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ worker " + options.worker_id + ": %v");
  try {
    options.token = wire::read_token_file(token_file);
  } catch (const std::exception& e) {
    std::cerr << "hopper-worker: " << e.what() << '\n';
    return kExitConfig;
  }

  sigset_t signals = wire::block_termination_signals();

  worker::Worker worker(options);
  std::thread signal_thread([&] {
    int signal_number = 0;
    sigwait(&signals, &signal_number);
    spdlog::info("{}: no new leases; running jobs have {} s to finish", strsignal(signal_number),
                 grace_s);
    worker.stop_leasing();
    // A second signal, or the end of the grace period, hands running jobs back at once.
    timespec timeout{static_cast<time_t>(grace_s),
                     static_cast<long>((grace_s - static_cast<time_t>(grace_s)) * 1e9)};
    sigtimedwait(&signals, nullptr, &timeout);
    worker.hand_back_now();
  });
  signal_thread.detach();
  spdlog::info("serving {} with {} slot(s) of {} thread(s), solver {}", options.channel.address,
               options.slots, options.threads, options.solver_version);
  const unsigned cores = std::thread::hardware_concurrency();
  if (cores > 0 && static_cast<unsigned>(options.slots * options.threads) > cores) {
    spdlog::warn(
        "{} slot(s) x {} thread(s) = {} solver threads on {} cores: oversubscribed, each "
        "job runs slower than it would with fewer",
        options.slots, options.threads, options.slots * options.threads, cores);
  }
  worker.run();
  spdlog::info("stopped");
  return 0;
}

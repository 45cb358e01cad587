// hopper-server: the job queue (SQLite) behind the client and worker gRPC services.
// docs/service.md describes the flags, the tokens file, TLS and the exit codes.
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>
#include <vector>

#include "dashboard.hpp"
#include "dem/version.hpp"
#include "hopper/v1/service.grpc.pb.h"
#include "job_store.hpp"
#include "malformed_request.hpp"
#include "port_holder.hpp"
#include "service.hpp"
#include "solver_result_rules.hpp"
#include "store_health.hpp"
#include "tokens.hpp"
#include "wire/clock.hpp"
#include "wire/rpc.hpp"
#include "wire/signals.hpp"

namespace {

constexpr int kExitConfig = 2;
constexpr int kExitUsage = 64;
constexpr int kKeptServerThreads = 64;  // idle gRPC threads kept for the next calls

struct Flags {
  std::string db;
  std::string listen = "127.0.0.1:50051";
  std::string tokens;
  std::string tls_cert;
  std::string tls_key;
  bool insecure = false;
  std::string log_level = "info";
  double lease_s = 30;
  int max_attempts = 3;
  std::size_t max_sweep_jobs = 10000;
  std::int64_t max_particles = 500000;
  int max_message_bytes = 16 << 20;
  std::string durability = "full";
  double sample_interval_s = 1;
  int max_samples_per_job = 2000;
  std::uint64_t min_free_disk_bytes = 64ull << 20;
  int max_watch_streams = 256;
  std::int64_t max_checkpoint_bytes = 512ll << 20;
  std::string port_file;
  std::string http;
  std::string http_port_file;
};

std::shared_ptr<grpc::ServerCredentials> credentials(const Flags& flags) {
  if (flags.tls_cert.empty()) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions ssl;
  wire::require_private_file(flags.tls_key, "the TLS key");
  ssl.pem_key_cert_pairs.push_back(
      {wire::read_file(flags.tls_key), wire::read_file(flags.tls_cert)});
  return grpc::SslServerCredentials(ssl);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "hopper-server: queues hopper scenes in SQLite and serves them to workers over gRPC"};
  app.set_version_flag("--version", std::string("hopper-server ") + dem::version_line());
  Flags flags;
  app.add_option("--db", flags.db, "SQLite file of the job store (created if absent)")->required();
  app.add_option("--listen", flags.listen, "HOST:PORT to listen on; port 0 picks a free one")
      ->capture_default_str();
  app.add_option("--tokens", flags.tokens, "file of 'ROLE TOKEN' lines, ROLE client or worker")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--tls-cert", flags.tls_cert, "PEM certificate chain; enables TLS")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-key", flags.tls_key, "PEM private key of --tls-cert")
      ->check(CLI::ExistingFile);
  app.add_flag("--insecure", flags.insecure,
               "allow plain TCP on a non-loopback address (tokens travel in clear text)");
  app.add_option("--log-level", flags.log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
  app.add_option("--lease-s", flags.lease_s, "seconds a lease lasts without a heartbeat")
      ->check(CLI::Range(1.0, 3600.0))
      ->capture_default_str();
  app.add_option("--max-attempts", flags.max_attempts, "leases of a job before it is dead")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--max-sweep-jobs", flags.max_sweep_jobs, "jobs one sweep may expand to")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--max-particles", flags.max_particles, "particles one scene may have")
      ->check(CLI::Range(1, 2000000))
      ->capture_default_str();
  app.add_option("--max-message-bytes", flags.max_message_bytes, "largest request accepted")
      ->check(CLI::Range(1 << 12, 1 << 30))
      ->capture_default_str();
  app.add_option("--durability", flags.durability,
                 "full: a commit survives power loss; normal: it survives a crash of the process")
      ->check(CLI::IsMember({"full", "normal"}))
      ->capture_default_str();
  app.add_option("--sample-interval-s", flags.sample_interval_s,
                 "worker wall seconds between stored progress samples of a job")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  app.add_option("--max-samples-per-job", flags.max_samples_per_job,
                 "progress samples stored per job (the final M(t) curve is kept whole)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  app.add_option("--min-free-disk-bytes", flags.min_free_disk_bytes,
                 "health is NOT_SERVING while the database's file system has less free space")
      ->check(CLI::Range(std::uint64_t{0}, std::uint64_t{1} << 50))
      ->capture_default_str();
  app.add_option("--max-watch-streams", flags.max_watch_streams,
                 "watch streams served at once (each holds a thread); more are refused")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--max-checkpoint-bytes", flags.max_checkpoint_bytes,
                 "largest checkpoint stored per job; a larger one is refused, its job goes on")
      ->check(CLI::Range(std::int64_t{1} << 12, std::int64_t{1000000000}))
      ->capture_default_str();
  app.add_option("--port-file", flags.port_file, "write the port listened on to this file");
  app.add_option("--http", flags.http,
                 "HOST:PORT of the web dashboard (docs/dashboard.md); HTTPS with --tls-cert; "
                 "port 0 picks a free one; none by default");
  app.add_option("--http-port-file", flags.http_port_file,
                 "write the dashboard's port to this file");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitUsage;
  }
  spdlog::set_level(spdlog::level::from_str(flags.log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ server: %v");

  if (flags.tls_cert.empty() != flags.tls_key.empty()) {
    std::cerr << "hopper-server: --tls-cert and --tls-key go together\n";
    return kExitUsage;
  }
  if (flags.tls_cert.empty() && !flags.insecure && !wire::is_loopback_address(flags.listen)) {
    std::cerr << "hopper-server: refusing to listen on " << flags.listen
              << " without TLS: tokens would cross the network in clear text. Give --tls-cert "
                 "and --tls-key, or --insecure to accept that.\n";
    return kExitConfig;
  }

  if (!flags.http.empty() && flags.tls_cert.empty() && !flags.insecure &&
      !wire::is_loopback_address(flags.http)) {
    std::cerr << "hopper-server: refusing to serve the dashboard on " << flags.http
              << " without TLS: tokens and session cookies would cross the network in clear "
                 "text. Give --tls-cert and --tls-key, or --insecure to accept that.\n";
    return kExitConfig;
  }

  sigset_t signals = wire::block_termination_signals();

  std::unique_ptr<server::JobStore> store;
  std::optional<server::TokenTable> tokens;
  try {
    tokens = server::TokenTable::load(flags.tokens);
    server::StoreOptions options;
    options.path = flags.db;
    options.durability =
        flags.durability == "full" ? server::Durability::full : server::Durability::normal;
    options.max_attempts = flags.max_attempts;
    options.lease_duration_s = flags.lease_s;
    options.min_sample_interval_s = flags.sample_interval_s;
    options.max_samples_per_job = flags.max_samples_per_job;
    options.solver_version = dem::solver_version();
    options.rules = std::make_shared<server::SolverResultRules>();
    options.on_transition = [](const server::TransitionRecord& t) {
      spdlog::info("job {} (sweep {}): {} -> {}, worker '{}', attempt {}{}{}", t.job_id, t.sweep_id,
                   server::job_state_name(t.from), server::job_state_name(t.to), t.worker,
                   t.attempt, t.error.empty() ? "" : ": ", t.error);
    };
    store = std::make_unique<server::JobStore>(options);
  } catch (const std::exception& e) {
    std::cerr << "hopper-server: " << e.what() << '\n';
    return kExitConfig;
  }

  server::ServiceLimits limits;
  limits.sweeps.max_jobs = flags.max_sweep_jobs;
  limits.sweeps.max_particles = flags.max_particles;
  limits.max_watch_streams = flags.max_watch_streams;
  limits.max_checkpoint_bytes = flags.max_checkpoint_bytes;
  server::Services services(*store, std::move(*tokens), limits);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  try {
    builder.AddListeningPort(flags.listen, credentials(flags), &port);
  } catch (const std::exception& e) {
    std::cerr << "hopper-server: " << e.what() << '\n';
    return kExitConfig;
  }
  // gRPC sets SO_REUSEPORT by default: a second server on a busy port would start, and the kernel
  // would split clients and workers between two databases. One port, one queue.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.SetMaxReceiveMessageSize(flags.max_message_bytes);
  // gRPC's synchronous server keeps 2 idle threads by default and starts a thread for each call
  // beyond them, which ends when its call does: with 64 workers, a profile showed the server
  // creating and tearing down threads on every call. Keep enough of them.
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MAX_POLLERS,
                              kKeptServerThreads);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(server::malformed_request_interceptor_factory());
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  builder.RegisterService(services.client_service());
  builder.RegisterService(services.worker_service());
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || port == 0) {
    std::cerr << "hopper-server: cannot listen on " << flags.listen;
    if (const auto wanted = server::port_of_address(flags.listen); wanted && *wanted != 0) {
      std::optional<std::string> holder;
      try {
        holder = server::process_listening_on(*wanted);
      } catch (const std::exception&) {
        // Naming the holder is a courtesy; the refusal stands without it.
      }
      if (holder) std::cerr << ": port " << *wanted << " is already in use by " << *holder;
    }
    std::cerr << '\n';
    return 1;
  }
  // By name too, as probes ask (`grpc_health_probe -service hopper.v1.HopperService`); the
  // calls below without a name then set every one of them.
  for (const char* service : {hopper::v1::HopperService::service_full_name(),
                              hopper::v1::WorkerService::service_full_name()}) {
    server->GetHealthCheckService()->SetServingStatus(service, true);
  }
  server->GetHealthCheckService()->SetServingStatus(true);
  spdlog::info("listening on {} (port {}), database {}, {} durability, solver {}", flags.listen,
               port, flags.db, flags.durability, dem::solver_version());

  std::unique_ptr<server::Dashboard> dashboard;
  if (!flags.http.empty()) {
    grpc::ChannelArguments channel_arguments;
    channel_arguments.SetMaxReceiveMessageSize(-1);  // a sweep's results with every curve
    try {
      dashboard = std::make_unique<server::Dashboard>(
          server->InProcessChannel(channel_arguments),
          server::DashboardOptions{flags.http, flags.tls_cert, flags.tls_key});
    } catch (const std::exception& e) {
      std::cerr << "hopper-server: " << e.what() << '\n';
      server->Shutdown();
      return 1;
    }
    spdlog::info("dashboard on {}://{} (port {})", flags.tls_cert.empty() ? "http" : "https",
                 flags.http, dashboard->port());
    if (!flags.http_port_file.empty()) {
      std::ofstream(flags.http_port_file) << dashboard->port() << '\n';
    }
  }
  if (!flags.port_file.empty()) std::ofstream(flags.port_file) << port << '\n';

  // Every second: a write to learn that the store still takes them, and the expired leases back
  // to the queue even when no worker asks for work.
  server::StoreHealth store_health(*store, {flags.db, flags.min_free_disk_bytes});
  std::atomic<bool> stopping{false};
  const auto pause_unless_stopping = [&](int tenths) {
    for (int i = 0; i < tenths && !stopping; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  };
  std::thread maintenance([&] {
    while (!stopping) {
      store_health.probe(wire::now_s());
      try {
        if (store->expire_leases(wire::now_s()) > 0) services.changes().notify();
      } catch (const std::exception& e) {
        spdlog::error("lease expiry: {}", e.what());
      }
      pause_unless_stopping(10);
    }
  });
  // Apart from the maintenance thread, which a blocked disk blocks too.
  std::thread health_reporter([&] {
    bool serving = true;
    while (!stopping) {
      const std::optional<std::string> problem = store_health.problem();
      if (problem.has_value() == serving) {
        serving = !problem;
        server->GetHealthCheckService()->SetServingStatus(serving);
        if (serving) {
          spdlog::info("health: SERVING again: the database takes writes");
        } else {
          spdlog::warn("health: NOT_SERVING: {}", *problem);
        }
      }
      pause_unless_stopping(2);
    }
  });

  int signal_number = 0;
  sigwait(&signals, &signal_number);
  spdlog::info("{}: shutting down; running jobs stay leased and go on after a restart",
               signal_number == SIGTERM ? "SIGTERM" : "SIGINT");
  stopping = true;
  health_reporter.join();
  server->GetHealthCheckService()->SetServingStatus(false);
  services.begin_shutdown();
  if (dashboard) dashboard->stop();
  maintenance.join();
  // In-flight calls finish (each is one transaction); calls still open after the deadline are
  // cancelled, and their transactions roll back.
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(5));
  server->Wait();
  spdlog::info("stopped");
  return 0;
}

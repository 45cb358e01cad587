// The job service under repeated crashes, measured from outside: a real hopper-server on loopback
// with its SQLite file in a temp dir, two real hopper-workers running the solver on a sweep of
// small jobs, and both killed with SIGKILL at random moments (the server restarted on the same
// file and port, a worker started anew) until the kill counts are reached and the sweep is done.
// After each server kill the file's PRAGMA integrity_check must be "ok". At the end every job must
// have succeeded exactly once: one result, one terminal transition in the sweep's event log.
// Bounded: it gives up after --timeout-s. Exit 0 when every check held, 1 otherwise.
//
//   bench_chaos_soak [--jobs 200] [--server-kills 50] [--worker-kills 50] [--lease-s 2]
//                    [--seed 1] [--timeout-s 1200]
#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "hopper/v1/service.grpc.pb.h"
#include "sqlite.hpp"
#include "wire/rpc.hpp"
#include "wire/scene_codec.hpp"

namespace {

namespace fs = std::filesystem;
namespace v1 = hopper::v1;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

const std::string kClient = "soak-client-token-0001";
const std::string kWorker = "soak-worker-token-0001";

std::string integrity_check(const fs::path& db) {
  return server::sqlite::integrity_check_file(db.string());
}

// 120 particles through a flat 5 d slot: well under a second of solver time.
v1::SweepSpec small_sweep(int jobs) {
  v1::SweepSpec spec;
  spec.set_name("chaos-soak");
  const dem::RawScene keys = {{"particles.count", "120"},
                              {"particles.diameter_m", "0.002"},
                              {"particles.density_kg_m3", "2500"},
                              {"material.youngs_modulus_pa", "5e7"},
                              {"hopper.bin_width_m", "0.02"},
                              {"hopper.bin_height_m", "0.06"},
                              {"hopper.outlet_width_m", "0.01"},
                              {"hopper.half_angle_deg", "90"},
                              {"hopper.thickness_m", "0.005"},
                              {"fill.max_settle_time_s", "0.5"},
                              {"discharge.end_mass_fraction", "0.6"}};
  wire::scene_from_keys(keys, *spec.mutable_base());
  auto* axis = spec.add_axes();
  axis->set_key("seed");
  for (int s = 1; s <= jobs; ++s) axis->add_values(s);
  return spec;
}

std::unique_ptr<grpc::ClientContext> context(std::chrono::milliseconds deadline = 10s) {
  auto c = std::make_unique<grpc::ClientContext>();
  wire::prepare_call(*c, kClient, deadline);
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  int jobs = 200, server_kills_wanted = 50, worker_kills_wanted = 50, lease_s = 2, seed = 1;
  int timeout_s = 1200;
  CLI::App app{
      "Chaos soak: a sweep of small jobs while the server and the workers are killed "
      "with kill -9 at random; checks that every job succeeds exactly once."};
  app.add_option("--jobs", jobs, "jobs in the sweep")->check(CLI::Range(1, 100000));
  app.add_option("--server-kills", server_kills_wanted, "server kills")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--worker-kills", worker_kills_wanted, "worker kills")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--lease-s", lease_s, "the server's --lease-s, s")->check(CLI::Range(1, 3600));
  app.add_option("--seed", seed, "seed of the kill schedule");
  app.add_option("--timeout-s", timeout_s, "give up after this long, s")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  const fs::path dir = fs::temp_directory_path() / ("hopper-soak-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& [name, text] : {std::pair{"tokens", "client " + kClient + "\nworker " + kWorker},
                                   std::pair{"worker.token", kWorker}}) {
    std::ofstream(dir / name) << text << "\n";
    fs::permissions(dir / name, fs::perms::owner_read | fs::perms::owner_write);
  }

  int port = 0;
  const auto start_server = [&] {
    fs::remove(dir / "port");
    auto server = std::make_unique<hopper::ChildProcess>(
        std::vector<std::string>{HOPPER_SERVER_BINARY, "--db", (dir / "jobs.db").string(),
                                 "--listen", "127.0.0.1:" + std::to_string(port), "--tokens",
                                 (dir / "tokens").string(), "--port-file", (dir / "port").string(),
                                 "--lease-s", std::to_string(lease_s),
                                 // Kills take attempts; here a job must never run out of them.
                                 "--max-attempts", "100", "--log-level", "warn"},
        dir / "server.log");
    for (int i = 0; i < 400; ++i) {
      std::this_thread::sleep_for(25ms);
      int listening = 0;
      std::ifstream(dir / "port") >> listening;
      if (listening > 0) {
        port = listening;
        return server;
      }
    }
    std::fprintf(stderr, "bench_chaos_soak: the server did not start (%s)\n",
                 (dir / "server.log").c_str());
    std::exit(1);
  };
  int worker_serial = 0;
  const auto start_worker = [&] {
    const std::string id = "soak-" + std::to_string(worker_serial++);
    return std::make_unique<hopper::ChildProcess>(
        std::vector<std::string>{HOPPER_WORKER_BINARY, "--server",
                                 "127.0.0.1:" + std::to_string(port), "--token-file",
                                 (dir / "worker.token").string(), "--worker-id", id,
                                 "--idle-poll-s", "0.1", "--log-level", "warn"},
        dir / "workers.log");
  };

  const auto started = Clock::now();
  auto server = start_server();
  std::vector<std::unique_ptr<hopper::ChildProcess>> workers;
  workers.push_back(start_worker());
  workers.push_back(start_worker());
  const auto channel = wire::make_channel({"127.0.0.1:" + std::to_string(port), "", ""});
  const auto stub = v1::HopperService::NewStub(channel);

  v1::SubmitSweepRequest submit;
  submit.set_request_id("chaos-soak");
  *submit.mutable_sweep() = small_sweep(jobs);
  v1::SubmitSweepResponse submitted;
  if (const grpc::Status s = stub->SubmitSweep(context().get(), submit, &submitted); !s.ok()) {
    std::fprintf(stderr, "bench_chaos_soak: submit failed: %s\n", s.error_message().c_str());
    return 1;
  }

  const auto finished = [&] {
    v1::GetSweepRequest request;
    request.set_sweep_id(submitted.sweep_id());
    v1::Sweep sweep;
    return stub->GetSweep(context(2s).get(), request, &sweep).ok() && sweep.finished();
  };
  std::mt19937 random(static_cast<unsigned>(seed));
  std::uniform_int_distribution<int> pause_ms(150, 900);
  int server_kills = 0, worker_kills = 0, integrity_failures = 0;
  const auto deadline = started + std::chrono::seconds(timeout_s);
  while (Clock::now() < deadline) {
    const bool kills_done =
        server_kills >= server_kills_wanted && worker_kills >= worker_kills_wanted;
    if (kills_done && finished()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms(random)));
    if (kills_done) continue;
    const bool server_behind =
        server_kills * worker_kills_wanted < worker_kills * server_kills_wanted;
    const bool kill_server =
        worker_kills >= worker_kills_wanted ||
        (server_kills < server_kills_wanted && (server_behind || random() % 2));
    if (kill_server) {
      server.reset();  // SIGKILL
      ++server_kills;
      if (const std::string report = integrity_check(dir / "jobs.db"); report != "ok") {
        ++integrity_failures;
        std::fprintf(stderr, "after server kill %d: integrity_check: %s\n", server_kills,
                     report.c_str());
      }
      server = start_server();
    } else {
      auto& victim = workers[random() % workers.size()];
      victim.reset();  // SIGKILL
      ++worker_kills;
      victim = start_worker();
    }
  }
  const double wall_s = std::chrono::duration<double>(Clock::now() - started).count();

  // Every job: succeeded, with its result, and one terminal transition in the event log.
  int succeeded = 0, with_result = 0, twice = 0, never = 0, most_attempts = 0;
  v1::GetResultsRequest results_request;
  results_request.set_sweep_id(submitted.sweep_id());
  v1::GetResultsResponse results;
  stub->GetResults(context(30s).get(), results_request, &results);
  std::map<std::int64_t, int> terminal;
  for (const auto& r : results.results()) {
    succeeded += r.job().state() == v1::SUCCEEDED;
    with_result += r.has_result();
    most_attempts = std::max(most_attempts, r.job().attempts());
    terminal[r.job().job_id()] = 0;
  }
  v1::WatchSweepRequest watch;
  watch.set_sweep_id(submitted.sweep_id());
  auto watch_context = context(60s);
  auto reader = stub->WatchSweep(watch_context.get(), watch);
  v1::Event event;
  while (reader->Read(&event)) {
    if (!event.has_transition()) continue;
    const v1::JobState to = event.transition().to();
    terminal[event.job_id()] +=
        to == v1::SUCCEEDED || to == v1::FAILED || to == v1::CANCELLED || to == v1::DEAD;
  }
  const grpc::Status watched = reader->Finish();
  for (const auto& [job, count] : terminal) {
    twice += count > 1;
    never += count == 0;
  }
  const std::string final_integrity = integrity_check(dir / "jobs.db");
  workers.clear();
  server.reset();

  const bool held = results.results_size() == jobs && succeeded == jobs && with_result == jobs &&
                    twice == 0 && never == 0 && integrity_failures == 0 &&
                    final_integrity == "ok" && watched.ok() &&
                    server_kills >= server_kills_wanted && worker_kills >= worker_kills_wanted;
  std::printf(
      "| jobs | server kills | worker kills | integrity failures | succeeded | with a result "
      "| terminal transitions: twice / none | most leases of a job | wall s | verdict |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  std::printf("| %d | %d | %d | %d | %d | %d | %d / %d | %d | %.0f | %s |\n", jobs, server_kills,
              worker_kills, integrity_failures, succeeded, with_result, twice, never, most_attempts,
              wall_s, held ? "held" : "FAILED");
  if (held)
    fs::remove_all(dir);
  else
    std::fprintf(stderr, "logs kept in %s\n", dir.c_str());
  return held ? 0 : 1;
}

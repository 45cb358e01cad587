// Real hopper-server and hopper-worker processes on loopback, with a real SQLite file in a temp
// dir, and typed gRPC stubs to drive them.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "hopper/v1/service.grpc.pb.h"
#include "wire/health.hpp"
#include "wire/rpc.hpp"
#include "wire/scene_codec.hpp"

namespace service_test {

namespace v1 = hopper::v1;
using namespace std::chrono_literals;

inline const std::string kClientToken = "client-token-0123456789";
inline const std::string kWorkerToken = "worker-token-0123456789";

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Polls a condition until it holds or the timeout passes.
inline bool eventually(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (condition()) return true;
    std::this_thread::sleep_for(50ms);
  }
  return condition();
}

using Process = hopper::ChildProcess;

// A context for a call with a token and a deadline.
inline std::unique_ptr<grpc::ClientContext> call(const std::string& token = kClientToken,
                                                 std::chrono::milliseconds deadline = 10s) {
  auto context = std::make_unique<grpc::ClientContext>();
  wire::prepare_call(*context, token, deadline);
  return context;
}

// The server's health (service empty) or one service's: 1 SERVING, 2 NOT_SERVING, 0 unknown; -1
// when the call fails (NOT_FOUND for an unknown name).
inline int health_status(const std::shared_ptr<grpc::Channel>& channel,
                         const std::string& service = "") {
  const wire::HealthAnswer answer = wire::check_health(channel, service, 5s);
  return answer.call.ok() ? answer.serving_status : -1;
}

// A temp dir with a tokens file, a server on a free port, and workers on demand.
class ServiceFixture : public ::testing::Test {
 public:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("hopper-service-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ / "tokens")
        << "# role token\nclient " << kClientToken << "\nworker " << kWorkerToken << "\n";
    std::ofstream(dir_ / "client.token") << kClientToken << "\n";
    std::ofstream(dir_ / "worker.token") << kWorkerToken << "\n";
    for (const char* name : {"tokens", "client.token", "worker.token"}) {
      std::filesystem::permissions(
          dir_ / name, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
    }
  }
  void TearDown() override {
    workers_.clear();
    server_.reset();
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }

  // Starts (or restarts, on the same file and port) the server and waits until it listens.
  // `launcher`: words run before the server's own (a namespace, a wrapper script); `database`:
  // the file, dir_/jobs.db when empty.
  void start_server(std::vector<std::string> extra = {}, std::vector<std::string> launcher = {},
                    const std::filesystem::path& database = {}) {
    std::filesystem::remove(dir_ / "port");
    std::vector<std::string> args = launcher;
    const std::vector<std::string> own = {HOPPER_SERVER_BINARY,
                                          "--db",
                                          (database.empty() ? dir_ / "jobs.db" : database).string(),
                                          "--listen",
                                          "127.0.0.1:" + std::to_string(port_),
                                          "--tokens",
                                          (dir_ / "tokens").string(),
                                          "--port-file",
                                          (dir_ / "port").string(),
                                          "--log-level",
                                          "debug"};
    args.insert(args.end(), own.begin(), own.end());
    args.insert(args.end(), extra.begin(), extra.end());
    server_ = std::make_unique<Process>(args, dir_ / "server.log");
    ASSERT_TRUE(
        eventually([&] { return !slurp(dir_ / "port").empty() || !server_->running(); }, 20s))
        << server_->log();
    ASSERT_TRUE(server_->running()) << server_->log();
    port_ = std::stoi(slurp(dir_ / "port"));
    const std::string address = "127.0.0.1:" + std::to_string(port_);
    channel_ = wire::make_channel({address, "", ""});
    client_ = v1::HopperService::NewStub(channel_);
    worker_stub_ = v1::WorkerService::NewStub(channel_);
  }

  Process& start_worker(std::vector<std::string> extra = {}) {
    const std::string n = std::to_string(workers_.size());
    std::string id = "w";
    id += n;
    std::string log = "worker";
    log += n;
    log += ".log";
    std::vector<std::string> args = {HOPPER_WORKER_BINARY,
                                     "--server",
                                     address(),
                                     "--token-file",
                                     (dir_ / "worker.token").string(),
                                     "--worker-id",
                                     id,
                                     "--idle-poll-s",
                                     "0.1",
                                     "--sample-interval-s",
                                     "0.1",
                                     "--log-level",
                                     "debug"};
    args.insert(args.end(), extra.begin(), extra.end());
    workers_.push_back(std::make_unique<Process>(args, dir_ / log));
    return *workers_.back();
  }

  std::string address() const {
    std::string text = "127.0.0.1:";
    text += std::to_string(port_);
    return text;
  }

  // SubmitSweep as the client token sends it, whatever the answer.
  grpc::Status try_submit(const v1::SweepSpec& spec, const std::string& request_id,
                          v1::SubmitSweepResponse& response, bool force = false) {
    v1::SubmitSweepRequest request;
    request.set_request_id(request_id);
    *request.mutable_sweep() = spec;
    request.set_force(force);
    return client_->SubmitSweep(call().get(), request, &response);
  }

  // A submission that must be accepted.
  v1::SubmitSweepResponse submit(const v1::SweepSpec& spec, const std::string& request_id,
                                 bool force = false) {
    v1::SubmitSweepResponse response;
    const grpc::Status status = try_submit(spec, request_id, response, force);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return response;
  }

  v1::Sweep sweep(std::int64_t id) {
    v1::GetSweepRequest request;
    request.set_sweep_id(id);
    v1::Sweep response;
    const grpc::Status status = client_->GetSweep(call().get(), request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return response;
  }

  std::vector<v1::JobResult> results(std::int64_t id) {
    v1::GetResultsRequest request;
    request.set_sweep_id(id);
    v1::GetResultsResponse response;
    const grpc::Status status = client_->GetResults(call().get(), request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return {response.results().begin(), response.results().end()};
  }

  bool finished_within(std::int64_t id, std::chrono::milliseconds timeout) {
    return eventually([&] { return sweep(id).finished(); }, timeout);
  }

  int count(const v1::Sweep& s, v1::JobState state) {
    for (const auto& c : s.counts()) {
      if (c.state() == state) return c.jobs();
    }
    return 0;
  }

  std::filesystem::path dir_;
  int port_ = 0;
  std::unique_ptr<Process> server_;
  std::vector<std::unique_ptr<Process>> workers_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::HopperService::Stub> client_;
  std::unique_ptr<v1::WorkerService::Stub> worker_stub_;
};

// A scene that runs in well under a second: 120 particles through a flat 5 d slot.
inline v1::Scene tiny_scene() {
  v1::Scene scene;
  const dem::RawScene keys = {
      {"name", "tiny"},
      {"particles.count", "120"},
      {"particles.diameter_m", "0.002"},
      {"particles.density_kg_m3", "2500"},
      {"material.youngs_modulus_pa", "5e7"},
      {"hopper.bin_width_m", "0.02"},
      {"hopper.bin_height_m", "0.06"},
      {"hopper.outlet_width_m", "0.01"},
      {"hopper.half_angle_deg", "90"},
      {"hopper.thickness_m", "0.005"},
      {"fill.max_settle_time_s", "0.5"},
      {"discharge.end_mass_fraction", "0.6"},
  };
  EXPECT_TRUE(wire::scene_from_keys(keys, scene).empty());
  return scene;
}

// A sweep of the tiny scene over seeds: `jobs` jobs.
inline v1::SweepSpec seed_sweep(int jobs, const v1::Scene& base = tiny_scene()) {
  v1::SweepSpec spec;
  spec.set_name("seeds");
  *spec.mutable_base() = base;
  auto* axis = spec.add_axes();
  axis->set_key("seed");
  for (int s = 1; s <= jobs; ++s) axis->add_values(s);
  return spec;
}

// Every event of a sweep from the cursor until the server ends the stream.
inline std::vector<v1::Event> watch(v1::HopperService::Stub& stub, std::int64_t sweep_id,
                                    std::int64_t after_cursor, grpc::Status* status = nullptr,
                                    std::chrono::milliseconds deadline = 120s) {
  auto context = call(kClientToken, deadline);
  v1::WatchSweepRequest request;
  request.set_sweep_id(sweep_id);
  request.set_after_cursor(after_cursor);
  auto reader = stub.WatchSweep(context.get(), request);
  std::vector<v1::Event> events;
  v1::Event event;
  while (reader->Read(&event)) events.push_back(event);
  const grpc::Status finished = reader->Finish();
  if (status) *status = finished;
  return events;
}

// Transitions of each job, in the order the stream gave them.
inline std::map<std::int64_t, std::vector<v1::JobTransition>> transitions_by_job(
    const std::vector<v1::Event>& events) {
  std::map<std::int64_t, std::vector<v1::JobTransition>> by_job;
  for (const v1::Event& e : events) {
    if (e.has_transition()) by_job[e.job_id()].push_back(e.transition());
  }
  return by_job;
}

inline int terminal_transitions(const std::vector<v1::JobTransition>& transitions) {
  int terminal = 0;
  for (const auto& t : transitions) {
    terminal += t.to() == v1::SUCCEEDED || t.to() == v1::FAILED || t.to() == v1::CANCELLED ||
                t.to() == v1::DEAD;
  }
  return terminal;
}

// The sanitized build runs the solver about twelve times slower (measured: a 1500-particle job of
// 10 s in the Release build took 115 s there). A test whose scene must outlast seconds of faults,
// and then finish, sizes it by the build it runs in.
#ifdef HOPPER_SANITIZED_BUILD
inline constexpr bool kSanitizedBuild = true;
#else
inline constexpr bool kSanitizedBuild = false;
#endif

// A scene of about 1.5 s of solver time (500 particles), long enough to be caught running.
inline v1::Scene slow_scene(int particles = 500) {
  v1::Scene scene = tiny_scene();
  scene.mutable_particles()->set_count(particles);
  scene.mutable_hopper()->set_bin_width_m(0.04);
  scene.mutable_hopper()->set_bin_height_m(0.08 * std::max(1.0, particles / 500.0));
  scene.mutable_discharge()->set_end_mass_fraction(0.9);
  return scene;
}

inline std::optional<v1::Job> job_at(v1::HopperService::Stub& stub, std::int64_t sweep_id,
                                     int index) {
  v1::ListJobsRequest request;
  request.set_sweep_id(sweep_id);
  v1::ListJobsResponse response;
  if (!stub.ListJobs(call().get(), request, &response).ok()) return std::nullopt;
  for (const auto& job : response.jobs()) {
    if (job.index() == index) return job;
  }
  return std::nullopt;
}

struct CliOutcome {
  int exit_code = -1;
  std::string out, err;
};

// `environment`: VAR=value words set for the command alone.
inline CliOutcome hopper_cli(const std::filesystem::path& dir, const std::string& arguments,
                             const std::string& environment = "") {
  const auto out = dir / "cli.out", err = dir / "cli.err";
  const std::string command = "env " + environment + " " + std::string(HOPPER_BINARY) + " " +
                              arguments + " >" + out.string() + " 2>" + err.string() +
                              " </dev/null";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

// A private CA and a server certificate for localhost, made with the openssl command.
inline bool make_certificates(const std::filesystem::path& dir) {
  const std::string d = dir.string();
  const std::string script =
      "cd " + d +
      " && openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=test-ca "
      "-keyout ca.key -out ca.crt && openssl req -newkey rsa:2048 -nodes -subj /CN=localhost "
      "-keyout server.key -out server.csr && printf 'subjectAltName=DNS:localhost' > san && "
      "openssl x509 -req -in server.csr -CA ca.crt -CAkey ca.key -CAcreateserial -days 2 "
      "-extfile san -out server.crt";
  return std::system((script + " >openssl.log 2>&1").c_str()) == 0;
}

}  // namespace service_test

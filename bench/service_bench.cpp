// Throughput of the job service with trivial jobs: a real hopper-server on loopback and a SQLite
// file in a temp dir, N fake workers (threads) that lease and complete jobs without running the
// solver, then the same workers streaming metric samples. Prints one table row per durability.
//
//   bench_service [--workers 16] [--jobs 4000] [--samples-per-report 100] [--reports 200]
//   bench_service --samples-per-job 1000 [--workers 16] [--jobs 10000]
//   bench_service --idle-watchers 256
//   bench_service --load-workers 500 --job-s 1 --run-s 30
// The third opens that many watch streams on a sweep that never moves and reads the server's CPU
// time over 20 s.
// The fourth is a load run (measure_load below): workers that behave as real ones on jobs of
// --job-s seconds, to check docs/service.md's capacity model.
// The second form stores that many samples with every job (one report before its completion) at
// full durability, and prints the server's memory as the store grows instead.
#include <grpcpp/grpcpp.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "hopper/v1/service.grpc.pb.h"
#include "wire/rpc.hpp"
#include "wire/scene_codec.hpp"

extern char** environ;

namespace {

namespace v1 = hopper::v1;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

const std::string kClient = "bench-client-token-0001";
const std::string kWorker = "bench-worker-token-0001";

struct Server {
  pid_t pid = -1;
  int port = 0;
  ~Server() {
    if (pid > 0) {
      kill(pid, SIGTERM);
      waitpid(pid, nullptr, 0);
    }
  }
};

// A fresh temp folder for one measurement, with the tokens file the server reads (private to
// its owner, as the server requires).
std::filesystem::path bench_directory(const std::string& suffix) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("hopper-bench-" + std::to_string(getpid()) + "-" + suffix);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "tokens") << "client " << kClient << "\nworker " << kWorker << "\n";
  std::filesystem::permissions(
      dir / "tokens", std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  return dir;
}

void start_server(Server& server, const std::filesystem::path& dir, const std::string& durability,
                  int max_watch_streams = 256) {
  const auto port_file = dir / "port";
  std::vector<std::string> args = {HOPPER_SERVER_BINARY,
                                   "--db",
                                   (dir / "jobs.db").string(),
                                   "--listen",
                                   "127.0.0.1:0",
                                   "--tokens",
                                   (dir / "tokens").string(),
                                   "--port-file",
                                   port_file.string(),
                                   "--log-level",
                                   "warn",
                                   "--durability",
                                   durability,
                                   "--sample-interval-s",
                                   "0",
                                   "--max-samples-per-job",
                                   "1000000",
                                   "--max-watch-streams",
                                   std::to_string(max_watch_streams)};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn(&server.pid, argv[0], nullptr, nullptr, argv.data(), environ);
  for (int i = 0; i < 200 && server.port == 0; ++i) {
    std::this_thread::sleep_for(50ms);
    std::ifstream in(port_file);
    in >> server.port;
  }
}

v1::SweepSpec trivial_sweep(int jobs) {
  v1::SweepSpec spec;
  const dem::RawScene keys = {
      {"particles.count", "10"},           {"particles.diameter_m", "0.002"},
      {"particles.density_kg_m3", "2500"}, {"material.youngs_modulus_pa", "5e7"},
      {"hopper.bin_width_m", "0.02"},      {"hopper.bin_height_m", "0.06"},
      {"hopper.outlet_width_m", "0.01"},   {"hopper.half_angle_deg", "90"},
      {"hopper.thickness_m", "0.005"}};
  wire::scene_from_keys(keys, *spec.mutable_base());
  auto* axis = spec.add_axes();
  axis->set_key("seed");
  for (int s = 1; s <= jobs; ++s) axis->add_values(s);
  return spec;
}

std::unique_ptr<grpc::ClientContext> context(const std::string& token) {
  auto c = std::make_unique<grpc::ClientContext>();
  wire::prepare_call(*c, token, 30s);
  return c;
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(p * (values.size() - 1))];
}

struct Figures {
  double cycles_per_s = 0;
  double lease_p50_ms = 0, lease_p99_ms = 0;
  double samples_per_s = 0;
  int cycles = 0;
  // With samples per job: the samples stored with the jobs, the server's resident memory after a
  // quarter, half and all of the jobs and its peak, and the database with its WAL, MiB.
  long job_samples = 0;
  double rss_quarter_mib = 0, rss_half_mib = 0, rss_end_mib = 0, rss_peak_mib = 0;
  double database_mib = 0;
};

// A line of /proc/PID/status ("VmRSS", "VmHWM") in MiB.
double process_memory_mib(pid_t pid, const std::string& field) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind(field + ":", 0) == 0) return std::stod(line.substr(field.size() + 1)) / 1024;
  }
  return 0;
}

Figures measure(const std::string& durability, int workers, int jobs, int samples_per_report,
                int reports_per_worker, int samples_per_job) {
  const auto dir = bench_directory(durability);
  Figures figures;
  {
    Server server;
    start_server(server, dir, durability);
    if (server.port == 0) {
      std::fprintf(stderr, "bench_service: the server did not start\n");
      return figures;
    }
    auto channel = wire::make_channel({"127.0.0.1:" + std::to_string(server.port), "", ""});
    auto client = v1::HopperService::NewStub(channel);
    // Sweeps of at most 1000 jobs (the largest axis), all queued before the workers start.
    v1::SubmitSweepRequest submit;
    v1::SubmitSweepResponse submitted;
    for (int first = 0; first < jobs; first += 1000) {
      submit.set_request_id("bench-" + std::to_string(first));
      *submit.mutable_sweep() = trivial_sweep(std::min(1000, jobs - first));
      if (const grpc::Status status =
              client->SubmitSweep(context(kClient).get(), submit, &submitted);
          !status.ok()) {
        std::fprintf(stderr, "bench_service: submit failed: %s\n", status.error_message().c_str());
        return figures;
      }
    }

    std::mutex mutex;
    std::vector<double> lease_ms;
    std::atomic<int> cycles{0};
    std::atomic<long> job_samples{0};
    v1::RunSummary summary;
    summary.set_status(v1::RUN_STATUS_COMPLETED);
    summary.set_end_reason(v1::END_REASON_MASS_FRACTION);
    const auto start = Clock::now();
    std::vector<std::thread> threads;
    for (int w = 0; w < workers; ++w) {
      threads.emplace_back([&, w] {
        auto stub = v1::WorkerService::NewStub(channel);
        std::vector<double> mine;
        while (true) {
          v1::LeaseJobRequest lease;
          lease.set_worker_id("bench-" + std::to_string(w));
          lease.set_free_slots(1);
          v1::LeaseJobResponse granted;
          const auto t0 = Clock::now();
          if (!stub->LeaseJob(context(kWorker).get(), lease, &granted).ok() || !granted.granted())
            break;
          mine.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
          if (samples_per_job > 0) {
            v1::ReportMetricsRequest report;
            *report.mutable_lease() = granted.lease();
            for (int s = 0; s < samples_per_job; ++s) {
              auto* sample = report.add_samples();
              sample->set_phase(v1::PHASE_DISCHARGE);
              sample->set_wall_s(0.01 * (s + 1));
              sample->set_discharged_mass_kg(1e-5 * s);
            }
            v1::ReportMetricsResponse response;
            if (stub->ReportMetrics(context(kWorker).get(), report, &response).ok()) {
              job_samples += response.stored();
            }
          }
          v1::CompleteJobRequest complete;
          *complete.mutable_lease() = granted.lease();
          *complete.mutable_summary() = summary;
          v1::JobStateResponse state;
          if (!stub->CompleteJob(context(kWorker).get(), complete, &state).ok()) continue;
          const int done = ++cycles;
          if (done == jobs / 4) figures.rss_quarter_mib = process_memory_mib(server.pid, "VmRSS");
          if (done == jobs / 2) figures.rss_half_mib = process_memory_mib(server.pid, "VmRSS");
        }
        std::lock_guard lock(mutex);
        lease_ms.insert(lease_ms.end(), mine.begin(), mine.end());
      });
    }
    for (auto& t : threads) t.join();
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    figures.cycles = cycles;
    figures.cycles_per_s = cycles / elapsed;
    if (samples_per_job > 0) {
      figures.job_samples = job_samples;
      figures.rss_end_mib = process_memory_mib(server.pid, "VmRSS");
      figures.rss_peak_mib = process_memory_mib(server.pid, "VmHWM");
      double bytes = 0;
      for (const char* file : {"jobs.db", "jobs.db-wal"}) {
        std::error_code error;
        const auto size = std::filesystem::file_size(dir / file, error);
        if (!error) bytes += static_cast<double>(size);
      }
      figures.database_mib = bytes / (1 << 20);
      std::filesystem::remove_all(dir);
      return figures;
    }
    figures.lease_p50_ms = percentile(lease_ms, 0.5);
    figures.lease_p99_ms = percentile(lease_ms, 0.99);

    // Metric ingestion: each fake worker holds a lease on a fresh job and streams samples.
    v1::SubmitSweepRequest more = submit;
    more.set_request_id("bench-samples");
    *more.mutable_sweep() = trivial_sweep(workers);
    more.set_force(true);
    client->SubmitSweep(context(kClient).get(), more, &submitted);
    std::atomic<long> stored{0};
    threads.clear();
    const auto samples_start = Clock::now();
    for (int w = 0; w < workers; ++w) {
      threads.emplace_back([&, w] {
        auto stub = v1::WorkerService::NewStub(channel);
        v1::LeaseJobRequest lease;
        lease.set_worker_id("sampler-" + std::to_string(w));
        lease.set_free_slots(1);
        v1::LeaseJobResponse granted;
        if (!stub->LeaseJob(context(kWorker).get(), lease, &granted).ok() || !granted.granted())
          return;
        double wall = 0;
        for (int r = 0; r < reports_per_worker; ++r) {
          v1::ReportMetricsRequest report;
          *report.mutable_lease() = granted.lease();
          for (int s = 0; s < samples_per_report; ++s) {
            auto* sample = report.add_samples();
            sample->set_phase(v1::PHASE_DISCHARGE);
            sample->set_wall_s(wall += 0.01);
            sample->set_discharged_mass_kg(wall * 1e-3);
          }
          v1::ReportMetricsResponse response;
          if (stub->ReportMetrics(context(kWorker).get(), report, &response).ok()) {
            stored += response.stored();
          }
        }
      });
    }
    for (auto& t : threads) t.join();
    figures.samples_per_s =
        stored / std::chrono::duration<double>(Clock::now() - samples_start).count();
  }
  std::filesystem::remove_all(dir);
  return figures;
}

// CPU seconds (user + system) the process has used.
double process_cpu_s(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  std::istringstream fields(text.substr(text.rfind(')') + 2));  // past "pid (comm) "
  std::string field;
  double ticks = 0;
  for (int n = 3; fields >> field; ++n) {
    if (n == 14 || n == 15) ticks += std::stod(field);
    if (n == 15) break;
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

int measure_idle_watchers(int watchers) {
  const auto dir = bench_directory("watchers");
  int opened = 0;
  double cpu_share = 0, rss_mib = 0;
  {
    Server server;
    start_server(server, dir, "full", watchers);
    if (server.port == 0) return 1;
    auto channel = wire::make_channel({"127.0.0.1:" + std::to_string(server.port), "", ""});
    auto client = v1::HopperService::NewStub(channel);
    v1::SubmitSweepRequest submit;
    submit.set_request_id("bench-watched");
    *submit.mutable_sweep() = trivial_sweep(1);  // no worker: it never moves
    v1::SubmitSweepResponse submitted;
    if (!client->SubmitSweep(context(kClient).get(), submit, &submitted).ok()) return 1;
    struct Watcher {
      std::unique_ptr<grpc::ClientContext> context;
      std::unique_ptr<grpc::ClientReader<v1::Event>> reader;
    };
    std::vector<Watcher> open(static_cast<std::size_t>(watchers));
    for (Watcher& w : open) {
      w.context = std::make_unique<grpc::ClientContext>();
      wire::prepare_call(*w.context, kClient, 10min);
      v1::WatchSweepRequest request;
      request.set_sweep_id(submitted.sweep_id());
      w.reader = client->WatchSweep(w.context.get(), request);
      v1::Event event;
      opened += w.reader->Read(&event);  // the submission's event: the stream is served
    }
    std::this_thread::sleep_for(2s);
    const double cpu_before = process_cpu_s(server.pid);
    const auto start = Clock::now();
    std::this_thread::sleep_for(20s);
    cpu_share = (process_cpu_s(server.pid) - cpu_before) /
                std::chrono::duration<double>(Clock::now() - start).count();
    rss_mib = process_memory_mib(server.pid, "VmRSS");
    for (Watcher& w : open) w.context->TryCancel();
  }
  std::filesystem::remove_all(dir);
  std::printf("| idle watch streams | server CPU (share of one core) | server RSS (MiB) |\n");
  std::printf("|---|---|---|\n| %d | %.1f%% | %.0f |\n", opened, 100 * cpu_share, rss_mib);
  return opened == watchers ? 0 : 1;
}

// A load run: `workers` fake workers that each behave as a real worker with the defaults on jobs of
// `job_s` of wall time (a lease, one ReportMetrics with one sample a second, a Heartbeat every
// 10 s, the completion), for `run_s`. Prints what they asked of the server, what it did, and how
// long the workers waited for it.
int measure_load(int workers, double job_s, double run_s) {
  const auto dir = bench_directory("load");
  Server server;
  start_server(server, dir, "full");
  if (server.port == 0) {
    std::fprintf(stderr, "bench_service: the server did not start\n");
    return 1;
  }
  auto channel = wire::make_channel({"127.0.0.1:" + std::to_string(server.port), "", ""});
  auto client = v1::HopperService::NewStub(channel);
  const int jobs = static_cast<int>(1.5 * workers * (run_s / job_s + 2)) + workers;
  for (int first = 0; first < jobs; first += 1000) {
    v1::SubmitSweepRequest submit;
    v1::SubmitSweepResponse submitted;
    submit.set_request_id("load-" + std::to_string(first));
    *submit.mutable_sweep() = trivial_sweep(std::min(1000, jobs - first));
    if (!client->SubmitSweep(context(kClient).get(), submit, &submitted).ok()) {
      std::fprintf(stderr, "bench_service: submit failed\n");
      return 1;
    }
  }

  // The window skips the first job of every worker (their starts are staggered over one job); the
  // latencies are of every call.
  const auto start = Clock::now();
  const auto seconds = [](double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  };
  const Clock::time_point window_start = start + seconds(job_s + 2);
  const Clock::time_point end = window_start + seconds(run_s);
  std::atomic<long> completed{0}, calls{0}, failed{0};
  double waited_s = 0;  // under mutex
  std::mutex mutex;
  std::vector<double> lease_ms, report_ms;
  const auto elapsed_ms = [](Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  };
  std::vector<std::thread> threads;
  for (int w = 0; w < workers; ++w) {
    threads.emplace_back([&, w] {
      auto stub = v1::WorkerService::NewStub(channel);
      std::vector<double> my_leases, my_reports;
      double my_wait_ms = 0;
      std::this_thread::sleep_until(start + seconds(job_s * w / workers));
      while (Clock::now() < end) {
        v1::LeaseJobRequest lease;
        lease.set_worker_id("load-" + std::to_string(w));
        lease.set_free_slots(1);
        v1::LeaseJobResponse granted;
        auto t0 = Clock::now();
        if (!stub->LeaseJob(context(kWorker).get(), lease, &granted).ok() || !granted.granted()) {
          ++failed;
          return;
        }
        const double lease_wait = elapsed_ms(t0);
        const auto job_start = Clock::now();
        const Clock::time_point job_end = job_start + seconds(job_s);
        auto next_report = job_start + 1s;
        auto next_heartbeat = job_start + 10s;
        double wait = lease_wait;
        long my_calls = 2;
        for (int sample = 1;; ++sample) {
          std::this_thread::sleep_until(std::min(next_report, job_end));
          if (Clock::now() >= job_end) break;
          v1::ReportMetricsRequest report;
          *report.mutable_lease() = granted.lease();
          auto* progress = report.add_samples();
          progress->set_phase(v1::PHASE_DISCHARGE);
          progress->set_wall_s(sample);
          progress->set_discharged_mass_kg(1e-4 * sample);
          v1::ReportMetricsResponse reported;
          t0 = Clock::now();
          if (!stub->ReportMetrics(context(kWorker).get(), report, &reported).ok()) ++failed;
          const double report_wait = elapsed_ms(t0);
          wait += report_wait;
          my_reports.push_back(report_wait);
          ++my_calls;
          next_report += 1s;
          if (Clock::now() >= next_heartbeat) {
            v1::HeartbeatRequest heartbeat;
            *heartbeat.mutable_lease() = granted.lease();
            *heartbeat.mutable_progress() = *progress;
            v1::HeartbeatResponse beat;
            t0 = Clock::now();
            if (!stub->Heartbeat(context(kWorker).get(), heartbeat, &beat).ok()) ++failed;
            wait += elapsed_ms(t0);
            ++my_calls;
            next_heartbeat += 10s;
          }
        }
        v1::CompleteJobRequest complete;
        *complete.mutable_lease() = granted.lease();
        complete.mutable_summary()->set_status(v1::RUN_STATUS_COMPLETED);
        complete.mutable_summary()->set_end_reason(v1::END_REASON_MASS_FRACTION);
        v1::JobStateResponse state;
        t0 = Clock::now();
        if (!stub->CompleteJob(context(kWorker).get(), complete, &state).ok()) ++failed;
        wait += elapsed_ms(t0);
        // A job counts where it ends: the window's rate is the server's, whatever the job length.
        if (const auto now = Clock::now(); now >= window_start && now < end) {
          ++completed;
          calls += my_calls;
          my_wait_ms += wait;
          my_leases.push_back(lease_wait);
        }
      }
      std::lock_guard lock(mutex);
      lease_ms.insert(lease_ms.end(), my_leases.begin(), my_leases.end());
      report_ms.insert(report_ms.end(), my_reports.begin(), my_reports.end());
      waited_s += my_wait_ms / 1000;
    });
  }
  std::this_thread::sleep_until(window_start);
  const double cpu_before = process_cpu_s(server.pid);
  std::this_thread::sleep_until(end);
  const double server_cpu = (process_cpu_s(server.pid) - cpu_before) / run_s;
  for (auto& t : threads) t.join();
  const double achieved = completed / run_s;
  std::printf(
      "| workers | job s | jobs/s asked (workers / job s) | jobs/s done | server calls/s | "
      "worker time waiting for the server | lease p50, p99 ms | report p50, p99 ms | "
      "server CPU (cores) | failed calls |\n|---|---|---|---|---|---|---|---|---|---|\n");
  std::printf(
      "| %d | %.3g | %.0f | %.0f | %.0f | %.1f%% | %.1f, %.1f | %.1f, %.1f | %.2f | %ld |\n",
      workers, job_s, workers / job_s, achieved, calls / run_s,
      100 * waited_s / (completed * job_s + waited_s), percentile(lease_ms, 0.5),
      percentile(lease_ms, 0.99), percentile(report_ms, 0.5), percentile(report_ms, 0.99),
      server_cpu, static_cast<long>(failed));
  std::filesystem::remove_all(dir);
  return failed == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  int workers = 16, jobs = 4000, samples_per_report = 100, reports = 200, samples_per_job = 0;
  int idle_watchers = 0, load_workers = 0;
  double job_s = 1, run_s = 30;
  CLI::App app{
      "Throughput of the job service with trivial jobs: a real hopper-server on loopback, "
      "fake workers as threads (see the comment at the top of bench/service_bench.cpp)."};
  app.add_option("--workers", workers, "fake workers")->check(CLI::Range(1, 4096));
  app.add_option("--jobs", jobs, "jobs queued")->check(CLI::Range(1, 1000000));
  app.add_option("--samples-per-report", samples_per_report, "samples in each ReportMetrics")
      ->check(CLI::Range(1, 100000));
  app.add_option("--reports", reports, "ReportMetrics calls of each worker")
      ->check(CLI::Range(1, 1000000));
  app.add_option("--samples-per-job", samples_per_job,
                 "store this many samples with every job and print the server's memory instead")
      ->check(CLI::Range(1, 1000));
  app.add_option("--idle-watchers", idle_watchers,
                 "open this many idle watch streams and print the server's CPU share instead")
      ->check(CLI::Range(1, 100000));
  app.add_option("--load-workers", load_workers,
                 "a load run: this many workers on jobs of --job-s, for --run-s")
      ->check(CLI::Range(1, 4096));
  app.add_option("--job-s", job_s, "wall time of one job in the load run, s")
      ->check(CLI::Range(0.1, 600.0));
  app.add_option("--run-s", run_s, "length of the load run's measured window, s")
      ->check(CLI::Range(5.0, 3600.0));
  CLI11_PARSE(app, argc, argv);
  if (load_workers > 0) return measure_load(load_workers, job_s, run_s);
  if (idle_watchers > 0) return measure_idle_watchers(idle_watchers);
  if (samples_per_job > 0) {
    const Figures f = measure("full", workers, jobs, 0, 0, samples_per_job);
    std::printf(
        "| jobs | samples stored with them | server RSS after 1/4, 1/2, all (MiB) | peak RSS "
        "(MiB) | database + WAL (MiB) | jobs/s |\n|---|---|---|---|---|---|\n");
    std::printf("| %d | %ld | %.0f, %.0f, %.0f | %.0f | %.0f | %.0f |\n", f.cycles, f.job_samples,
                f.rss_quarter_mib, f.rss_half_mib, f.rss_end_mib, f.rss_peak_mib, f.database_mib,
                f.cycles_per_s);
    return 0;
  }
  std::printf(
      "| durability | workers | jobs | lease+complete cycles/s | lease p50 ms | lease p99 ms | "
      "samples stored/s |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const char* durability : {"full", "normal"}) {
    const Figures f = measure(durability, workers, jobs, samples_per_report, reports, 0);
    std::printf("| %s | %d | %d | %.0f | %.2f | %.2f | %.0f |\n", durability, workers, f.cycles,
                f.cycles_per_s, f.lease_p50_ms, f.lease_p99_ms, f.samples_per_s);
    std::fflush(stdout);
  }
  return 0;
}

#include "lease_loop.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <optional>
#include <thread>
#include <vector>

#include "dem/memory.hpp"
#include "dem/simulation.hpp"
#include "lease_client.hpp"
#include "wire/clock.hpp"
#include "wire/run_enums.hpp"
#include "wire/run_summary.hpp"
#include "wire/scene_codec.hpp"
#include "wire/steady_rate.hpp"

namespace worker {
namespace {

namespace v1 = hopper::v1;
using Clock = std::chrono::steady_clock;

// The discharge events ride with the result up to this size (16 bytes a discharged particle:
// 262 144 of them), so that a CompleteJob stays well inside the server's default
// --max-message-bytes (16 MiB). A larger run's result is whole; only a re-reading of it over
// another window needs them.
constexpr std::size_t kMaxDischargeEventBytes = 4u << 20;

v1::MetricSample to_sample(const dem::Progress& p) {
  v1::MetricSample s;
  s.set_phase(wire::to_proto(p.phase));
  s.set_time_s(p.time_s);
  s.set_step(p.step);
  s.set_discharged_mass_kg(p.discharged_mass_kg);
  s.set_filled_mass_kg(p.filled_mass_kg);
  s.set_particles_left(p.particles_left);
  s.set_bridges(p.bridges);
  s.set_particle_steps_per_s(p.particle_steps_per_s);
  s.set_wall_s(p.wall_s);
  return s;
}

}  // namespace

// One leased job: the solver's thread writes progress and checkpoints, the slot's thread reads
// them and reports.
struct Worker::Job final : dem::RunObserver {
  double sample_interval_s;
  double checkpoint_interval_s;
  LeaseFlags lease_flags;                 // what the lease's calls learnt
  std::atomic<bool> handing_back{false};  // the worker is shutting down
  std::atomic<bool> final_checkpoint_taken{false};
  std::mutex mutex;
  std::vector<v1::MetricSample> unsent;
  v1::MetricSample latest;
  double last_queued_wall_s = -1e300;
  Clock::time_point last_checkpoint = Clock::now();
  std::optional<dem::Checkpoint> unstored;  // the latest checkpoint, until the slot sends it

  Job(double sample_interval, double checkpoint_interval)
      : sample_interval_s(sample_interval), checkpoint_interval_s(checkpoint_interval) {}

  void on_progress(const dem::Progress& progress) override {
    std::lock_guard lock(mutex);
    latest = to_sample(progress);
    if (progress.wall_s - last_queued_wall_s >= sample_interval_s) {
      unsent.push_back(latest);
      last_queued_wall_s = progress.wall_s;
    }
  }
  // A job handed back stops only once its last checkpoint is taken, so that its next attempt
  // loses nothing.
  bool stop_requested() override {
    return lease_flags.cancel_requested || lease_flags.lost ||
           (handing_back && final_checkpoint_taken);
  }
  bool checkpoint_requested() override {
    if (lease_flags.cancel_requested || lease_flags.lost) return false;
    if (handing_back) return !final_checkpoint_taken;
    return checkpoint_interval_s > 0 &&
           Clock::now() - last_checkpoint >= std::chrono::duration<double>(checkpoint_interval_s);
  }
  void on_checkpoint(dem::Checkpoint checkpoint) override {
    std::lock_guard lock(mutex);
    unstored = std::move(checkpoint);
    last_checkpoint = Clock::now();
    if (handing_back) final_checkpoint_taken = true;
  }

  std::vector<v1::MetricSample> take_unsent() {
    std::lock_guard lock(mutex);
    std::vector<v1::MetricSample> out;
    out.swap(unsent);
    return out;
  }
  std::optional<dem::Checkpoint> take_unstored() {
    std::lock_guard lock(mutex);
    std::optional<dem::Checkpoint> out;
    out.swap(unstored);
    return out;
  }
  v1::MetricSample progress() {
    std::lock_guard lock(mutex);
    return latest;
  }
};

Worker::Worker(WorkerOptions options)
    : options_(std::move(options)),
      stub_(v1::WorkerService::NewStub(wire::make_channel(options_.channel))) {}

Worker::~Worker() = default;

void Worker::stop_leasing() {
  stop_leasing_ = true;
  wake_.notify_all();
}

void Worker::hand_back_now() {
  hand_back_ = true;
  stop_leasing();
}

bool Worker::sleep_unless_stopping(double seconds) {
  std::unique_lock lock(mutex_);
  return !wake_.wait_for(lock, std::chrono::duration<double>(seconds),
                         [&] { return stop_leasing_.load(); });
}

void Worker::run() {
  std::vector<std::thread> slots;
  for (int slot = 0; slot < options_.slots; ++slot) {
    slots.emplace_back([this, slot] { slot_loop(slot); });
  }
  for (std::thread& t : slots) t.join();
}

void Worker::slot_loop(int slot) {
  double backoff_s = 0.2;
  while (!stop_leasing_) {
    v1::LeaseJobRequest request;
    request.set_worker_id(options_.worker_id);
    request.set_host(options_.host);
    request.set_free_slots(1);
    request.set_solver_version(options_.solver_version);
    v1::LeaseJobResponse response;
    // A lease request holds nothing: it fails fast and backs off, where the lease's own calls
    // (lease_client.hpp) wait for a reconnecting channel.
    grpc::ClientContext context;
    wire::prepare_call(context, options_.token, kCallDeadline);
    const grpc::Status status = stub_->LeaseJob(&context, request, &response);
    if (!status.ok()) {
      if (!transient(status)) {
        spdlog::error("slot {}: lease refused: {} ({}); stopping this worker", slot,
                      status.error_message(), static_cast<int>(status.error_code()));
        stop_leasing();
        return;
      }
      spdlog::warn("slot {}: server unavailable ({}); retrying in {:.1f} s", slot,
                   status.error_message(), backoff_s);
      sleep_unless_stopping(backoff_s);
      backoff_s = std::min(2 * backoff_s, 5.0);
      continue;
    }
    backoff_s = 0.2;
    if (!response.granted()) {
      sleep_unless_stopping(options_.idle_poll_s);
      continue;
    }
    run_job(response);
  }
}

void Worker::run_job(const v1::LeaseJobResponse& granted) {
  const std::int64_t job_id = granted.lease().job_id();
  const double started_at = wire::now_s();
  spdlog::info("job {}: leased, attempt {}", job_id, granted.attempt());

  Job job(options_.sample_interval_s, options_.checkpoint_interval_s);
  LeaseClient client(*stub_, options_.token, granted, job.lease_flags, hand_back_,
                     [&job] { return job.progress(); });

  const dem::SceneParseResult parsed = wire::parse_wire_scene(granted.scene());
  if (!parsed.scene) {
    std::string error = "the scene is invalid for solver " + options_.solver_version + ":";
    for (const dem::FieldError& e : parsed.errors) error += " " + e.key + ": " + e.message + ";";
    spdlog::error("job {}: {}", job_id, error);
    client.fail(error, false, options_.report_give_up_s);
    return;
  }
  const dem::Scene scene = *parsed.scene;
  // Another worker may have the memory this one lacks, so the attempt is retryable.
  if (const auto available = dem::available_memory_bytes()) {
    if (const auto refusal = dem::memory_refusal(scene, *available)) {
      spdlog::error("job {}: {}", job_id, *refusal);
      client.fail("refused on worker " + options_.worker_id + ": " + *refusal, true,
                  options_.report_give_up_s);
      return;
    }
  }

  std::optional<dem::RunResult> result;
  std::string solver_error;
  std::atomic<bool> solver_done{false};
  auto simulation =
      std::make_unique<dem::Simulation>(scene, dem::SolverOptions{.threads = options_.threads});
  if (granted.checkpoint().size_bytes() > 0) {
    const v1::CheckpointInfo& info = granted.checkpoint();
    std::string state;
    std::optional<std::string> refusal = client.fetch_checkpoint(state);
    if (!refusal) refusal = simulation->restore(state);
    if (refusal) {
      spdlog::warn(
          "job {}: not resuming from the checkpoint at {} t = {:.4g} s: {}; starting at "
          "t = 0",
          job_id, wire::enum_text(info.phase()), info.time_s(), *refusal);
    } else {
      spdlog::info("job {}: resuming from the checkpoint at {} t = {:.4g} s (step {})", job_id,
                   wire::enum_text(info.phase()), info.time_s(), info.step());
    }
    client.report_resume(refusal, options_.report_give_up_s);
    if (job.lease_flags.lost) return;
  }
  std::thread solver([&] {
    try {
      result = simulation->run(&job);
    } catch (const std::exception& e) {
      solver_error = e.what();
    }
    solver_done = true;
  });

  auto next_report = Clock::now() + std::chrono::duration<double>(options_.sample_interval_s);
  while (!solver_done) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (hand_back_) job.handing_back = true;
    client.heartbeat_if_due();
    const auto now = Clock::now();
    if (now >= next_report && !job.lease_flags.lost) {
      client.send_samples(job.take_unsent());
      next_report = now + std::chrono::duration<double>(options_.sample_interval_s);
    }
    if (auto checkpoint = job.take_unstored(); checkpoint && !job.lease_flags.lost) {
      client.store_checkpoint(*checkpoint);
    }
  }
  solver.join();
  if (job.lease_flags.lost) return;
  client.send_samples(job.take_unsent());
  // A job handed back leaves its last state for the next attempt.
  if (auto checkpoint = job.take_unstored(); checkpoint && result &&
                                             result->status == dem::RunStatus::cancelled &&
                                             !job.lease_flags.cancel_requested) {
    client.store_checkpoint(*checkpoint);
    if (job.lease_flags.lost) return;
  }

  if (!solver_error.empty()) {
    spdlog::error("job {}: solver failed: {}", job_id, solver_error);
    client.fail("solver failed: " + solver_error, true, options_.report_give_up_s);
    return;
  }
  if (result->status == dem::RunStatus::cancelled && !job.lease_flags.cancel_requested) {
    client.release(5);
    spdlog::info("job {}: handed back", job_id);
    return;
  }
  v1::CompleteJobRequest request;
  *request.mutable_discharge_events() = wire::discharge_events(*result);
  *request.mutable_summary() = wire::run_summary(scene, *result, request.discharge_events());
  if (request.discharge_events().ByteSizeLong() > kMaxDischargeEventBytes) {
    request.clear_discharge_events();  // the run is not re-readable; its result is whole
  }
  request.set_worker_host(options_.host);
  request.set_started_at(started_at);
  v1::JobStateResponse response;
  grpc::Status status = client.complete(request, response, options_.report_give_up_s);
  // Larger than the server takes: no retry would pass. Without the events the result is whole.
  if (too_large(status) && request.has_discharge_events()) {
    spdlog::warn(
        "job {}: the result with its discharge events is too large for the server ({} "
        "bytes); sending it without them",
        job_id, request.ByteSizeLong());
    request.clear_discharge_events();
    status = client.complete(request, response, options_.report_give_up_s);
  }
  if (status.ok()) {
    spdlog::info(
        "job {}: reported {} ({}), job now {}", job_id, wire::enum_text(request.summary().status()),
        wire::enum_text(request.summary().end_reason()), v1::JobState_Name(response.state()));
  } else if (status.error_code() == grpc::StatusCode::INVALID_ARGUMENT || too_large(status)) {
    // The same scene would give the same result: another attempt would be refused as well.
    client.fail("the server refused the result: " + status.error_message(), false,
                options_.report_give_up_s);
  }
}

}  // namespace worker

#include "lease_loop.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <optional>
#include <thread>
#include <vector>

#include "dem/memory.hpp"
#include "dem/simulation.hpp"
#include "run_summary.hpp"
#include "wire/clock.hpp"
#include "wire/scene_codec.hpp"
#include "wire/steady_rate.hpp"

namespace worker {
namespace {

namespace v1 = hopper::v1;
using Clock = std::chrono::steady_clock;

constexpr auto kCallDeadline = std::chrono::seconds(10);
// A checkpoint of 10^6 particles is about 470 MB (bench/README.md): a minute on a slow link.
constexpr auto kCheckpointDeadline = std::chrono::seconds(120);
// The discharge events ride with the result up to this size (16 bytes a discharged particle:
// 262 144 of them), so that a CompleteJob stays well inside the server's default
// --max-message-bytes (16 MiB). A larger run's result is whole; only a re-reading of it over
// another window needs them.
constexpr std::size_t kMaxDischargeEventBytes = 4u << 20;

// Calls that hold a lease wait for the channel to be ready (up to their deadline) rather than
// fail at once while it reconnects after a refused connection: a server that restarts within
// the deadline loses no heartbeat. LeaseJob, which holds nothing, fails fast and backs off.
void prepare_lease_call(grpc::ClientContext& context, const std::string& token,
                        std::chrono::milliseconds deadline) {
  wire::prepare_call(context, token, deadline);
  context.set_wait_for_ready(true);
}

bool lease_lost(const grpc::Status& status) {
  return status.error_code() == grpc::StatusCode::FAILED_PRECONDITION ||
         status.error_code() == grpc::StatusCode::NOT_FOUND;
}

// A request above the server's --max-message-bytes: gRPC's own refusal, recognisable only by its
// text, which gRPC core has kept since its first releases. No retry of the same bytes passes.
bool too_large(const grpc::Status& status) {
  return status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED &&
         status.error_message().find("larger than max") != std::string::npos;
}

// Worth retrying: the server is away, restarting or overloaded.
bool transient(const grpc::Status& status) {
  if (too_large(status)) return false;
  switch (status.error_code()) {
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
    case grpc::StatusCode::INTERNAL:
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
    case grpc::StatusCode::ABORTED:
    // A server shutting down cancels the calls it has not answered; the worker never cancels
    // its own, so this is a restart, not a refusal.
    case grpc::StatusCode::CANCELLED:
      return true;
    default:
      return false;
  }
}

v1::MetricSample to_sample(const dem::Progress& p) {
  v1::MetricSample s;
  s.set_phase(dem::to_string(p.phase));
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
  std::atomic<bool> cancel_requested{false};  // by a client, through a heartbeat
  std::atomic<bool> handing_back{false};      // the worker is shutting down
  std::atomic<bool> abandoned{false};         // the lease is lost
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
    return cancel_requested || abandoned || (handing_back && final_checkpoint_taken);
  }
  bool checkpoint_requested() override {
    if (cancel_requested || abandoned) return false;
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
  const v1::Lease& lease = granted.lease();
  const std::int64_t job_id = lease.job_id();
  const double started_at = wire::now_s();
  spdlog::info("job {}: leased, attempt {}", job_id, granted.attempt());

  Job job(options_.sample_interval_s, options_.checkpoint_interval_s);
  const double heartbeat_s = std::clamp(granted.lease_duration_s() / 3, 0.2, 10.0);
  const auto heartbeat_deadline = std::chrono::milliseconds(
      static_cast<std::int64_t>(1000 * std::clamp(heartbeat_s, 1.0, 10.0)));
  auto next_heartbeat = Clock::now() + std::chrono::duration<double>(heartbeat_s);
  // Whichever call learns it first (a heartbeat, or a report after a heartbeat that timed out
  // while this process was stopped), the loss is logged once with the server's reason.
  auto abandon = [&](const grpc::Status& status) {
    if (job.abandoned.exchange(true)) return;
    spdlog::warn("job {}: lease lost ({}); abandoning the run", job_id, status.error_message());
  };
  // A heartbeat when one is due: on time, or within a second of a failed one while the server is
  // away (the lease may still be valid there).
  auto heartbeat_if_due = [&] {
    const auto now = Clock::now();
    if (now < next_heartbeat) return;
    v1::HeartbeatRequest request;
    *request.mutable_lease() = lease;
    *request.mutable_progress() = job.progress();
    v1::HeartbeatResponse response;
    grpc::ClientContext context;
    prepare_lease_call(context, options_.token, heartbeat_deadline);
    const grpc::Status status = stub_->Heartbeat(&context, request, &response);
    if (status.ok()) {
      if (response.cancel_requested() && !job.cancel_requested) {
        spdlog::info("job {}: cancellation requested; stopping", job_id);
        job.cancel_requested = true;
      }
      next_heartbeat = Clock::now() + std::chrono::duration<double>(heartbeat_s);
    } else if (lease_lost(status)) {
      abandon(status);
    } else {
      next_heartbeat = Clock::now() + std::chrono::duration<double>(std::min(heartbeat_s, 1.0));
    }
  };

  // Calls that report on the job; a transient failure is retried with backoff until give_up_s,
  // heartbeating meanwhile so that the lease outlives a server that comes and goes, and no longer
  // once the worker must stop (its grace is over) or the lease is lost.
  auto report = [&](const char* what, auto&& call, double give_up_s) -> grpc::Status {
    double backoff_s = 0.2;
    const auto give_up = Clock::now() + std::chrono::duration<double>(give_up_s);
    while (true) {
      grpc::ClientContext context;
      prepare_lease_call(context, options_.token, kCallDeadline);
      const grpc::Status status = call(context);
      const bool stop = status.ok() || !transient(status) || Clock::now() > give_up || hand_back_ ||
                        job.abandoned;
      if (stop) {
        if (!status.ok()) {
          spdlog::warn("job {}: {} failed: {}", job_id, what, status.error_message());
        }
        return status;
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(backoff_s));
      backoff_s = std::min(2 * backoff_s, 5.0);
      heartbeat_if_due();
    }
  };
  auto fail = [&](const std::string& error, bool retryable) {
    v1::FailJobRequest request;
    *request.mutable_lease() = lease;
    request.set_error(error);
    request.set_retryable(retryable);
    v1::JobStateResponse response;
    report(
        "FailJob", [&](grpc::ClientContext& c) { return stub_->FailJob(&c, request, &response); },
        options_.report_give_up_s);
  };

  const dem::SceneParseResult parsed = wire::parse_wire_scene(granted.scene());
  if (!parsed.scene) {
    std::string error = "the scene is invalid for solver " + options_.solver_version + ":";
    for (const dem::FieldError& e : parsed.errors) error += " " + e.key + ": " + e.message + ";";
    spdlog::error("job {}: {}", job_id, error);
    fail(error, false);
    return;
  }
  const dem::Scene scene = *parsed.scene;
  // Another worker may have the memory this one lacks, so the attempt is retryable.
  if (const auto available = dem::available_memory_bytes()) {
    if (const auto refusal = dem::memory_refusal(scene, *available)) {
      spdlog::error("job {}: {}", job_id, *refusal);
      fail("refused on worker " + options_.worker_id + ": " + *refusal, true);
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
    std::optional<std::string> refusal = fetch_checkpoint(lease, state);
    if (!refusal) refusal = simulation->restore(state);
    v1::ReportResumeRequest request;
    *request.mutable_lease() = lease;
    request.set_resumed(!refusal);
    if (refusal) {
      spdlog::warn(
          "job {}: not resuming from the checkpoint at {} t = {:.4g} s: {}; starting at "
          "t = 0",
          job_id, info.phase(), info.time_s(), *refusal);
      request.set_refusal(*refusal);
    } else {
      spdlog::info("job {}: resuming from the checkpoint at {} t = {:.4g} s (step {})", job_id,
                   info.phase(), info.time_s(), info.step());
    }
    v1::JobStateResponse response;
    report(
        "ReportResume",
        [&](grpc::ClientContext& c) { return stub_->ReportResume(&c, request, &response); },
        options_.report_give_up_s);
    if (job.abandoned) return;
  }
  std::thread solver([&] {
    try {
      result = simulation->run(&job);
    } catch (const std::exception& e) {
      solver_error = e.what();
    }
    solver_done = true;
  });

  // The state in chunks; a refusal (too large for the server, a lost lease) leaves the job
  // running without it. Heartbeats go on between chunks: a large state on a slow link (about
  // 470 MB for 10^6 particles) takes longer than a lease.
  auto store_checkpoint = [&](const dem::Checkpoint& checkpoint) {
    v1::CheckpointInfo info;
    info.set_size_bytes(static_cast<std::int64_t>(checkpoint.bytes.size()));
    info.set_phase(dem::to_string(checkpoint.phase));
    info.set_time_s(checkpoint.time_s);
    info.set_step(checkpoint.step);
    grpc::ClientContext context;
    prepare_lease_call(context, options_.token, kCheckpointDeadline);
    v1::PutCheckpointResponse response;
    std::unique_ptr<grpc::ClientWriter<v1::CheckpointChunk>> writer =
        stub_->PutCheckpoint(&context, &response);
    const std::string_view bytes = checkpoint.bytes;
    for (std::size_t offset = 0; offset < bytes.size(); offset += wire::kCheckpointChunkBytes) {
      v1::CheckpointChunk chunk;
      if (offset == 0) {
        *chunk.mutable_lease() = lease;
        *chunk.mutable_checkpoint() = info;
      }
      chunk.set_data(std::string(bytes.substr(offset, wire::kCheckpointChunkBytes)));
      if (!writer->Write(chunk)) break;
      heartbeat_if_due();
    }
    writer->WritesDone();
    const grpc::Status status = writer->Finish();
    if (status.ok()) {
      spdlog::info("job {}: checkpoint stored at {} t = {:.4g} s ({} bytes)", job_id, info.phase(),
                   info.time_s(), info.size_bytes());
    } else if (lease_lost(status)) {
      abandon(status);
    } else {
      spdlog::warn("job {}: checkpoint at {} t = {:.4g} s not stored: {}", job_id, info.phase(),
                   info.time_s(), status.error_message());
    }
  };

  auto next_report = Clock::now() + std::chrono::duration<double>(options_.sample_interval_s);
  auto send_samples = [&] {
    std::vector<v1::MetricSample> samples = job.take_unsent();
    if (samples.empty()) return;
    v1::ReportMetricsRequest request;
    *request.mutable_lease() = lease;
    for (auto& s : samples) *request.add_samples() = std::move(s);
    v1::ReportMetricsResponse response;
    grpc::ClientContext context;
    prepare_lease_call(context, options_.token, heartbeat_deadline);
    const grpc::Status status = stub_->ReportMetrics(&context, request, &response);
    if (lease_lost(status)) abandon(status);
  };
  while (!solver_done) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (hand_back_) job.handing_back = true;
    heartbeat_if_due();
    const auto now = Clock::now();
    if (now >= next_report && !job.abandoned) {
      send_samples();
      next_report = now + std::chrono::duration<double>(options_.sample_interval_s);
    }
    if (auto checkpoint = job.take_unstored(); checkpoint && !job.abandoned) {
      store_checkpoint(*checkpoint);
    }
  }
  solver.join();
  if (job.abandoned) return;
  send_samples();
  // A job handed back leaves its last state for the next attempt.
  if (auto checkpoint = job.take_unstored(); checkpoint && result &&
                                             result->status == dem::RunStatus::cancelled &&
                                             !job.cancel_requested) {
    store_checkpoint(*checkpoint);
    if (job.abandoned) return;
  }

  if (!solver_error.empty()) {
    spdlog::error("job {}: solver failed: {}", job_id, solver_error);
    fail("solver failed: " + solver_error, true);
    return;
  }
  if (result->status == dem::RunStatus::cancelled && !job.cancel_requested) {
    v1::ReleaseJobRequest request;
    *request.mutable_lease() = lease;
    v1::JobStateResponse response;
    report(
        "ReleaseJob",
        [&](grpc::ClientContext& c) { return stub_->ReleaseJob(&c, request, &response); }, 5);
    spdlog::info("job {}: handed back", job_id);
    return;
  }
  v1::CompleteJobRequest request;
  *request.mutable_lease() = lease;
  *request.mutable_discharge_events() = wire::discharge_events(*result);
  *request.mutable_summary() = run_summary(scene, *result, request.discharge_events());
  if (request.discharge_events().ByteSizeLong() > kMaxDischargeEventBytes) {
    request.clear_discharge_events();  // the run is not re-readable; its result is whole
  }
  request.set_worker_host(options_.host);
  request.set_started_at(started_at);
  v1::JobStateResponse response;
  auto complete = [&] {
    return report(
        "CompleteJob",
        [&](grpc::ClientContext& c) { return stub_->CompleteJob(&c, request, &response); },
        options_.report_give_up_s);
  };
  grpc::Status status = complete();
  // Larger than the server takes: no retry would pass. Without the events the result is whole.
  if (too_large(status) && request.has_discharge_events()) {
    spdlog::warn(
        "job {}: the result with its discharge events is too large for the server ({} "
        "bytes); sending it without them",
        job_id, request.ByteSizeLong());
    request.clear_discharge_events();
    status = complete();
  }
  if (status.ok()) {
    spdlog::info("job {}: reported {} ({}), job now {}", job_id, request.summary().status(),
                 request.summary().end_reason(), v1::JobState_Name(response.state()));
  } else if (status.error_code() == grpc::StatusCode::INVALID_ARGUMENT || too_large(status)) {
    // The same scene would give the same result: another attempt would be refused as well.
    fail("the server refused the result: " + status.error_message(), false);
  }
}

// The job's checkpoint, assembled from its chunks; the reason when it cannot be had.
std::optional<std::string> Worker::fetch_checkpoint(const v1::Lease& lease, std::string& state) {
  v1::GetCheckpointRequest request;
  *request.mutable_lease() = lease;
  grpc::ClientContext context;
  prepare_lease_call(context, options_.token, kCheckpointDeadline);
  std::unique_ptr<grpc::ClientReader<v1::CheckpointChunk>> reader =
      stub_->GetCheckpoint(&context, request);
  v1::CheckpointChunk chunk;
  std::int64_t expected = -1;
  while (reader->Read(&chunk)) {
    if (expected < 0) {
      expected = chunk.checkpoint().size_bytes();
      state.reserve(static_cast<std::size_t>(std::max<std::int64_t>(expected, 0)));
    }
    state += chunk.data();
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) return "the checkpoint could not be fetched: " + status.error_message();
  if (static_cast<std::int64_t>(state.size()) != expected) {
    return "the checkpoint arrived with " + std::to_string(state.size()) + " of its " +
           std::to_string(expected) + " bytes";
  }
  return std::nullopt;
}

}  // namespace worker

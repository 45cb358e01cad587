#include "lease_client.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <thread>

#include "wire/rpc.hpp"
#include "wire/run_enums.hpp"

namespace worker {
namespace {

namespace v1 = hopper::v1;
using Clock = std::chrono::steady_clock;

// A checkpoint of 10^6 particles is about 470 MB (bench/README.md): a minute on a slow link.
constexpr auto kCheckpointDeadline = std::chrono::seconds(120);

bool lease_lost(const grpc::Status& status) {
  return status.error_code() == grpc::StatusCode::FAILED_PRECONDITION ||
         status.error_code() == grpc::StatusCode::NOT_FOUND;
}

}  // namespace

bool too_large(const grpc::Status& status) {
  return status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED &&
         status.error_message().find("larger than max") != std::string::npos;
}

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

LeaseClient::LeaseClient(v1::WorkerService::Stub& stub, std::string token,
                         const v1::LeaseJobResponse& granted, LeaseFlags& flags,
                         const std::atomic<bool>& grace_over,
                         std::function<v1::MetricSample()> progress)
    : stub_(stub),
      token_(std::move(token)),
      lease_(granted.lease()),
      flags_(flags),
      grace_over_(grace_over),
      progress_(std::move(progress)),
      heartbeat_s_(std::clamp(granted.lease_duration_s() / 3, 0.2, 10.0)),
      heartbeat_deadline_(std::chrono::milliseconds(
          static_cast<std::int64_t>(1000 * std::clamp(heartbeat_s_, 1.0, 10.0)))),
      next_heartbeat_(Clock::now() + std::chrono::duration<double>(heartbeat_s_)) {}

void LeaseClient::prepare(grpc::ClientContext& context, std::chrono::milliseconds deadline) const {
  wire::prepare_call(context, token_, deadline);
  context.set_wait_for_ready(true);
}

void LeaseClient::lose(const grpc::Status& status) {
  if (flags_.lost.exchange(true)) return;
  spdlog::warn("job {}: lease lost ({}); abandoning the run", lease_.job_id(),
               status.error_message());
}

void LeaseClient::heartbeat_if_due() {
  if (Clock::now() < next_heartbeat_) return;
  v1::HeartbeatRequest request;
  *request.mutable_lease() = lease_;
  *request.mutable_progress() = progress_();
  v1::HeartbeatResponse response;
  grpc::ClientContext context;
  prepare(context, heartbeat_deadline_);
  const grpc::Status status = stub_.Heartbeat(&context, request, &response);
  if (status.ok()) {
    if (response.cancel_requested() && !flags_.cancel_requested) {
      spdlog::info("job {}: cancellation requested; stopping", lease_.job_id());
      flags_.cancel_requested = true;
    }
    next_heartbeat_ = Clock::now() + std::chrono::duration<double>(heartbeat_s_);
  } else if (lease_lost(status)) {
    lose(status);
  } else {
    next_heartbeat_ = Clock::now() + std::chrono::duration<double>(std::min(heartbeat_s_, 1.0));
  }
}

template <class Call>
grpc::Status LeaseClient::report(const char* what, Call call, double give_up_s) {
  double backoff_s = 0.2;
  const auto give_up = Clock::now() + std::chrono::duration<double>(give_up_s);
  while (true) {
    grpc::ClientContext context;
    prepare(context, kCallDeadline);
    const grpc::Status status = call(context);
    const bool stop =
        status.ok() || !transient(status) || Clock::now() > give_up || grace_over_ || flags_.lost;
    if (stop) {
      if (!status.ok()) {
        spdlog::warn("job {}: {} failed: {}", lease_.job_id(), what, status.error_message());
      }
      return status;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(backoff_s));
    backoff_s = std::min(2 * backoff_s, 5.0);
    heartbeat_if_due();
  }
}

grpc::Status LeaseClient::fail(const std::string& error, bool retryable, double give_up_s) {
  v1::FailJobRequest request;
  *request.mutable_lease() = lease_;
  request.set_error(error);
  request.set_retryable(retryable);
  v1::JobStateResponse response;
  return report(
      "FailJob", [&](grpc::ClientContext& c) { return stub_.FailJob(&c, request, &response); },
      give_up_s);
}

grpc::Status LeaseClient::report_resume(const std::optional<std::string>& refusal,
                                        double give_up_s) {
  v1::ReportResumeRequest request;
  *request.mutable_lease() = lease_;
  request.set_resumed(!refusal);
  if (refusal) request.set_refusal(*refusal);
  v1::JobStateResponse response;
  return report(
      "ReportResume",
      [&](grpc::ClientContext& c) { return stub_.ReportResume(&c, request, &response); },
      give_up_s);
}

grpc::Status LeaseClient::release(double give_up_s) {
  v1::ReleaseJobRequest request;
  *request.mutable_lease() = lease_;
  v1::JobStateResponse response;
  return report(
      "ReleaseJob",
      [&](grpc::ClientContext& c) { return stub_.ReleaseJob(&c, request, &response); }, give_up_s);
}

grpc::Status LeaseClient::complete(v1::CompleteJobRequest& request, v1::JobStateResponse& response,
                                   double give_up_s) {
  *request.mutable_lease() = lease_;
  return report(
      "CompleteJob",
      [&](grpc::ClientContext& c) { return stub_.CompleteJob(&c, request, &response); }, give_up_s);
}

void LeaseClient::send_samples(std::vector<v1::MetricSample> samples) {
  if (samples.empty()) return;
  v1::ReportMetricsRequest request;
  *request.mutable_lease() = lease_;
  for (auto& s : samples) *request.add_samples() = std::move(s);
  v1::ReportMetricsResponse response;
  grpc::ClientContext context;
  prepare(context, heartbeat_deadline_);
  const grpc::Status status = stub_.ReportMetrics(&context, request, &response);
  if (lease_lost(status)) lose(status);
}

void LeaseClient::store_checkpoint(const dem::Checkpoint& checkpoint) {
  v1::CheckpointInfo info;
  info.set_size_bytes(static_cast<std::int64_t>(checkpoint.bytes.size()));
  info.set_phase(wire::to_proto(checkpoint.phase));
  info.set_time_s(checkpoint.time_s);
  info.set_step(checkpoint.step);
  grpc::ClientContext context;
  prepare(context, kCheckpointDeadline);
  v1::PutCheckpointResponse response;
  std::unique_ptr<grpc::ClientWriter<v1::CheckpointChunk>> writer =
      stub_.PutCheckpoint(&context, &response);
  const std::string_view bytes = checkpoint.bytes;
  for (std::size_t offset = 0; offset < bytes.size(); offset += wire::kCheckpointChunkBytes) {
    v1::CheckpointChunk chunk;
    if (offset == 0) {
      *chunk.mutable_lease() = lease_;
      *chunk.mutable_checkpoint() = info;
    }
    chunk.set_data(std::string(bytes.substr(offset, wire::kCheckpointChunkBytes)));
    if (!writer->Write(chunk)) break;
    heartbeat_if_due();
  }
  writer->WritesDone();
  const grpc::Status status = writer->Finish();
  if (status.ok()) {
    spdlog::info("job {}: checkpoint stored at {} t = {:.4g} s ({} bytes)", lease_.job_id(),
                 wire::enum_text(info.phase()), info.time_s(), info.size_bytes());
  } else if (lease_lost(status)) {
    lose(status);
  } else {
    spdlog::warn("job {}: checkpoint at {} t = {:.4g} s not stored: {}", lease_.job_id(),
                 wire::enum_text(info.phase()), info.time_s(), status.error_message());
  }
}

std::optional<std::string> LeaseClient::fetch_checkpoint(std::string& state) {
  v1::GetCheckpointRequest request;
  *request.mutable_lease() = lease_;
  grpc::ClientContext context;
  prepare(context, kCheckpointDeadline);
  std::unique_ptr<grpc::ClientReader<v1::CheckpointChunk>> reader =
      stub_.GetCheckpoint(&context, request);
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

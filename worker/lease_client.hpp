// The calls a worker makes for one leased job, typed, with one policy for all of them:
// - every call carries the lease and the token, and waits for a reconnecting channel up to its
//   deadline rather than failing at once (a server that restarts within it loses no heartbeat);
// - the final reports (fail, resume, release, complete) retry transient failures with backoff,
//   heartbeating meanwhile so that the lease outlives a server that comes and goes, until their
//   give-up time, the worker's grace is over, or the lease is lost;
// - the loss of the lease is learnt by a heartbeat, a sample report or a checkpoint, whichever
//   sees it first, and logged once with the server's reason (a final report refused for a lost
//   lease is logged as a failed report).
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "dem/simulation.hpp"
#include "hopper/v1/service.grpc.pb.h"

namespace worker {

// The deadline of a call that moves no checkpoint and is no heartbeat.
inline constexpr std::chrono::seconds kCallDeadline{10};

// A request above the server's --max-message-bytes: gRPC's own refusal, recognisable only by its
// text. No retry of the same bytes passes.
bool too_large(const grpc::Status& status);
// Worth retrying: the server is away, restarting or overloaded.
bool transient(const grpc::Status& status);

// What the lease's calls learn that the solver's thread reads.
struct LeaseFlags {
  std::atomic<bool> cancel_requested{false};  // by a client, through a heartbeat
  std::atomic<bool> lost{false};              // the lease is no longer this worker's
};

class LeaseClient {
 public:
  // `progress` gives the heartbeats' latest sample; `grace_over` is the worker's flag that its
  // jobs must stop now, after which no report is retried.
  LeaseClient(hopper::v1::WorkerService::Stub& stub, std::string token,
              const hopper::v1::LeaseJobResponse& granted, LeaseFlags& flags,
              const std::atomic<bool>& grace_over,
              std::function<hopper::v1::MetricSample()> progress);

  // A heartbeat when one is due: on time, or within a second of a failed one while the server is
  // away (the lease may still be valid there).
  void heartbeat_if_due();
  // Progress samples; a loss of the lease is noted, any other failure drops them.
  void send_samples(std::vector<hopper::v1::MetricSample> samples);
  // The state in 1 MiB chunks, heartbeating between them (470 MB for 10^6 particles outlasts a
  // lease on a slow link); a refusal leaves the job running without it.
  void store_checkpoint(const dem::Checkpoint& checkpoint);
  // The job's latest checkpoint, assembled from its chunks, into `state`; the reason when it
  // cannot be had.
  std::optional<std::string> fetch_checkpoint(std::string& state);

  grpc::Status fail(const std::string& error, bool retryable, double give_up_s);
  grpc::Status report_resume(const std::optional<std::string>& refusal, double give_up_s);
  grpc::Status release(double give_up_s);
  // The result, under this lease (the request's lease is set here).
  grpc::Status complete(hopper::v1::CompleteJobRequest& request,
                        hopper::v1::JobStateResponse& response, double give_up_s);

 private:
  void prepare(grpc::ClientContext& context, std::chrono::milliseconds deadline) const;
  void lose(const grpc::Status& status);
  template <class Call>
  grpc::Status report(const char* what, Call call, double give_up_s);

  hopper::v1::WorkerService::Stub& stub_;
  std::string token_;
  hopper::v1::Lease lease_;
  LeaseFlags& flags_;
  const std::atomic<bool>& grace_over_;
  std::function<hopper::v1::MetricSample()> progress_;
  double heartbeat_s_;  // a third of the lease, within [0.2, 10] s
  std::chrono::milliseconds heartbeat_deadline_;
  // In double nanoseconds, as the steady clock's time plus a fractional number of seconds is.
  std::chrono::time_point<std::chrono::steady_clock, std::chrono::duration<double, std::nano>>
      next_heartbeat_;
};

}  // namespace worker

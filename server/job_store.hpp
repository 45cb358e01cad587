// The job store: sweeps, jobs, leases, results and the event log in one SQLite file.
//
// Every method is one transaction (BEGIN IMMEDIATE for anything that reads and then writes), so a
// crash at any instant leaves the file at a transaction boundary: an accepted sweep is stored with
// all its jobs or not at all, and a job's result and its move to SUCCEEDED land together. The job
// state machine is the table kJobTransitions below; the database holds the same table and a
// trigger refuses any other transition, so not even a bug in this file can write one.
//
// Times are Unix seconds passed in by the caller (`now`), which keeps the store deterministic
// under test. Methods are safe to call from several threads (one connection behind a mutex).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hopper/v1/service.pb.h"
#include "result_rules.hpp"
#include "wire/job_state.hpp"
#include "wire/new_job.hpp"

namespace server {

using hopper::v1::JobState;

struct Transition {
  JobState from;
  JobState to;
};
// Every allowed change of a job's state. QUEUED -> RUNNING at a lease; QUEUED -> SUCCEEDED when a
// queued job's scene got a result while it waited (an equal scene of another sweep ran first);
// RUNNING -> QUEUED when a lease expires or a worker hands its job back; a replicate seed waits
// HELD until its point needs it (QUEUED) or not (SKIPPED); the rest end the job.
inline constexpr Transition kJobTransitions[] = {
    {hopper::v1::QUEUED, hopper::v1::RUNNING},    {hopper::v1::QUEUED, hopper::v1::CANCELLED},
    {hopper::v1::QUEUED, hopper::v1::SUCCEEDED},  {hopper::v1::RUNNING, hopper::v1::QUEUED},
    {hopper::v1::RUNNING, hopper::v1::SUCCEEDED}, {hopper::v1::RUNNING, hopper::v1::FAILED},
    {hopper::v1::RUNNING, hopper::v1::CANCELLED}, {hopper::v1::RUNNING, hopper::v1::DEAD},
    {hopper::v1::HELD, hopper::v1::QUEUED},       {hopper::v1::HELD, hopper::v1::SKIPPED},
    {hopper::v1::HELD, hopper::v1::CANCELLED},
};
using wire::is_terminal;
using wire::job_state_name;

// A refusal the service turns into a gRPC status of the same name.
class StoreError : public std::runtime_error {
 public:
  enum class Code { not_found, failed_precondition, already_exists, internal };
  StoreError(Code code, const std::string& message) : std::runtime_error(message), code_(code) {}
  Code code() const { return code_; }

 private:
  Code code_;
};

enum class Durability {
  full,    // synchronous=FULL: a commit survives power loss
  normal,  // synchronous=NORMAL: a commit survives a crash of the process, not of the machine
};

// One change of a job's state, as the operations log reports it.
struct TransitionRecord {
  std::int64_t job_id = 0;
  std::int64_t sweep_id = 0;
  JobState from = hopper::v1::JOB_STATE_UNSPECIFIED;
  JobState to = hopper::v1::JOB_STATE_UNSPECIFIED;
  int attempt = 0;
  std::string worker;
  std::string error;
};

struct StoreOptions {
  std::string path;
  Durability durability = Durability::full;
  int max_attempts = 3;              // leases of one job before it is dead
  double lease_duration_s = 30;      // a lease not renewed for this long expires
  double min_sample_interval_s = 1;  // of the worker's wall clock between stored samples of a job
  int max_samples_per_job = 2000;    // stored progress samples; the M(t) curve is kept whole
  int busy_timeout_ms = 5000;
  std::string solver_version;                // results of other versions are not reused
  std::shared_ptr<const ResultRules> rules;  // required: SolverResultRules in the server
  // Called after each committed transaction, once per transition it made (never for one that
  // rolled back).
  std::function<void(const TransitionRecord&)> on_transition;
};

struct SubmitOutcome {
  std::int64_t sweep_id = 0;
  int jobs = 0;
  int from_cache = 0;
  bool already_submitted = false;
};

struct GrantedLease {
  hopper::v1::Lease lease;
  int attempt = 0;
  hopper::v1::Scene scene;
  hopper::v1::CheckpointInfo checkpoint;  // the job's latest checkpoint; size_bytes 0: none
};

struct StoredCheckpoint {
  hopper::v1::CheckpointInfo info;
  std::string state;  // the solver's bytes, as the worker sent them
};

struct HeartbeatOutcome {
  bool cancel_requested = false;
};

// The schema version this build writes (PRAGMA user_version).
int job_store_schema_version();

class JobStore {
 public:
  // Opens (creating if absent) and migrates the database. Throws std::runtime_error if the file
  // was written by a newer hopper-server or is not a hopper database.
  explicit JobStore(const StoreOptions& options);
  ~JobStore();
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  const StoreOptions& options() const;

  // Stores a validated, expanded sweep. The same request id with the same spec returns the sweep
  // stored before; with another spec it is already_exists.
  SubmitOutcome submit_sweep(const std::string& request_id, const hopper::v1::SweepSpec& spec,
                             const std::vector<wire::NewJob>& jobs, bool force, double now);

  hopper::v1::Sweep get_sweep(std::int64_t sweep_id);  // not_found
  std::vector<hopper::v1::Sweep> list_sweeps(int limit);
  std::vector<hopper::v1::Job> list_jobs(std::int64_t sweep_id);  // not_found
  hopper::v1::Job get_job(std::int64_t job_id);                   // not_found
  // The sweep's jobs with their results in job order, from the `offset`-th, at most `limit` of
  // them (0: all).
  std::vector<hopper::v1::JobResult> results(std::int64_t sweep_id, int offset = 0,
                                             int limit = 0);  // not_found
  hopper::v1::JobResult job_result(std::int64_t job_id);      // not_found
  // A sweep with replicates by precision: where each point stands (empty for any other sweep).
  std::vector<hopper::v1::ReplicatePoint> replicate_points(std::int64_t sweep_id);  // not_found
  // Events of the sweep with a cursor above after_cursor, oldest first, at most limit.
  std::vector<hopper::v1::Event> events_after(std::int64_t sweep_id, std::int64_t after_cursor,
                                              int limit);
  // The same for one job's events.
  std::vector<hopper::v1::Event> job_events_after(std::int64_t job_id, std::int64_t after_cursor,
                                                  int limit);  // not_found
  // The highest cursor written so far (0 when there are no events).
  std::int64_t last_cursor();

  hopper::v1::Sweep cancel_sweep(std::int64_t sweep_id, double now);
  hopper::v1::Job cancel_job(std::int64_t job_id, double now);

  // Grants the next queued job, fairly among sweeps: from the sweep with the fewest running
  // jobs, oldest sweep first on a tie. Expired leases are returned to the queue first. No scene
  // is computed twice at once: a queued job whose scene is running for another job waits, and a
  // queued job whose scene has a result by now reuses it (unless its sweep was forced).
  std::optional<GrantedLease> lease_job(const std::string& worker_id, const std::string& host,
                                        const std::string& solver_version, double now);
  // Each of these presents a lease: not_found for an unknown job, failed_precondition unless it
  // is the job's current lease.
  HeartbeatOutcome heartbeat(const hopper::v1::Lease& lease,
                             const hopper::v1::MetricSample& progress, double now);
  int store_samples(const hopper::v1::Lease& lease,
                    const std::vector<hopper::v1::MetricSample>& samples, double now);
  // Stores the result of a completed or jammed run with its discharge events, if they are
  // whole (one per discharged particle), for the scenes of the same run under another window.
  JobState complete(const hopper::v1::Lease& lease, const hopper::v1::RunSummary& summary,
                    const std::string& worker_host, double started_at, double now,
                    const hopper::v1::DischargeEvents& events = {});
  JobState fail(const hopper::v1::Lease& lease, const std::string& error, bool retryable,
                double now);
  // The worker hands the job back: it is queued again and this attempt does not count.
  JobState release(const hopper::v1::Lease& lease, double now);

  // Checkpoints: the latest per job, dropped when the job ends. put_checkpoint replaces the
  // job's earlier one (its attempt and size set by the store); checkpoint returns it to the
  // current lease holder (nullopt: none); report_resume records whether the attempt continues
  // from it, and drops a refused one.
  void put_checkpoint(const hopper::v1::Lease& lease, hopper::v1::CheckpointInfo info,
                      const std::string& state, double now);
  std::optional<StoredCheckpoint> checkpoint(const hopper::v1::Lease& lease);
  void report_resume(const hopper::v1::Lease& lease, bool resumed, const std::string& refusal,
                     double now);

  // Returns every job whose lease expired to the queue (or ends it dead or cancelled); the
  // number of jobs it changed.
  int expire_leases(double now);

  // Rewrites one row in a transaction of its own: throws (sqlite::Error) when the database cannot
  // take a write (a full disk, a read-only file, a lock held too long).
  void probe_write(double now);

  // "ok", or SQLite's list of problems.
  std::string integrity_check();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace server

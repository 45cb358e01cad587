// The SQLite job store (server/job_store.hpp): submission and its idempotency, leases and their
// expiry, the job state machine (enforced by the database itself), cancellation, fair leasing,
// result reuse, sample downsampling, and reopening a file. Every test works on a fresh file in a
// temporary directory; time is passed explicitly, so lease expiry needs no sleeping.
#include "job_store.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "hopper/v1/service.pb.h"
#include "minimal_scene.hpp"
#include "solver_result_rules.hpp"
#include "wire/enum_text.hpp"
#include "wire/scene_codec.hpp"
#include "wire/steady_rate.hpp"
#include "wire/sweep_expansion.hpp"

// gtest's own protobuf printer trips GCC 12's -Wrestrict false positive; this one prints the same.
namespace hopper::v1 {
template <typename Message>
requires std::is_base_of_v<google::protobuf::Message, Message>
void PrintTo(const Message& message, std::ostream* os) {
  *os << message.ShortDebugString();
}
}  // namespace hopper::v1

namespace {

namespace fs = std::filesystem;
namespace v1 = hopper::v1;
using server::JobStore;
using server::StoreError;
using server::StoreOptions;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::SizeIs;

constexpr double kT0 = 1'700'000'000;  // a Unix time to start the tests' clocks at

dem::RawScene minimal_keys() {
  return hopper_test::minimal_scene_keys();
}

// A sweep of `jobs` outlet widths (0.006, 0.007, ... m) on the minimal scene; no axis for one job.
v1::SweepSpec sweep_spec(int jobs, const std::string& name = "sweep") {
  v1::SweepSpec spec;
  spec.set_name(name);
  EXPECT_TRUE(wire::scene_from_keys(minimal_keys(), *spec.mutable_base()).empty());
  if (jobs > 1) {
    v1::Axis* axis = spec.add_axes();
    axis->set_key("hopper.outlet_width_m");
    for (int i = 0; i < jobs; ++i) axis->add_values(0.006 + 0.001 * i);
  }
  return spec;
}

// The sweep's jobs as the service hands them to the store.
std::vector<wire::NewJob> expand(const v1::SweepSpec& spec) {
  wire::SweepExpansion out = wire::expand_sweep(spec, {});
  for (const dem::FieldError& error : out.errors)
    ADD_FAILURE() << error.key << ": " << error.message;
  return {out.jobs.begin(), out.jobs.end()};
}

v1::RunSummary summary(const std::string& status = "completed") {
  v1::RunSummary s;
  s.set_status(wire::enum_from_text<v1::RunStatus>(status).value());
  s.set_end_reason(
      wire::enum_from_text<v1::EndReason>(status == "completed" ? "mass_fraction" : status)
          .value());
  s.set_message(status == "diverged" ? "step 12: particle 3 velocity" : "");
  s.set_particles(100);
  s.set_steps(123456);
  s.set_discharge_rate_kg_s(0.0123);
  v1::CurvePoint* point = s.add_curve();
  point->set_time_s(0.5);
  point->set_discharged_mass_kg(0.001);
  return s;
}

v1::MetricSample progress(const std::string& phase, double wall_s) {
  v1::MetricSample sample;
  sample.set_phase(wire::enum_from_text<v1::Phase>(phase).value());
  sample.set_wall_s(wall_s);
  sample.set_discharged_mass_kg(0.5);
  sample.set_filled_mass_kg(2);
  return sample;
}

// The code of the StoreError that f throws, or nothing if it throws none.
std::optional<StoreError::Code> store_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const StoreError& error) {
    return error.code();
  }
  return std::nullopt;
}

// The message of the std::runtime_error that f throws ("" if none).
std::string runtime_error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "";
}

std::vector<v1::JobState> states_of(const std::vector<v1::Job>& jobs) {
  std::vector<v1::JobState> states;
  for (const v1::Job& job : jobs) states.push_back(job.state());
  return states;
}

// Opens a file with SQLite directly, past the store, to look at it or to tamper with it.
class RawDb {
 public:
  explicit RawDb(const fs::path& path) {
    if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK) {
      ADD_FAILURE() << "sqlite3_open " << path << ": " << sqlite3_errmsg(db_);
    }
  }
  ~RawDb() { sqlite3_close(db_); }
  RawDb(const RawDb&) = delete;
  RawDb& operator=(const RawDb&) = delete;

  // The error message of the statements, or "" when they succeed.
  std::string exec(const std::string& sql) {
    char* message = nullptr;
    const int code = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message);
    std::string text = code == SQLITE_OK ? "" : (message ? message : sqlite3_errstr(code));
    sqlite3_free(message);
    return text;
  }
  // The first column of the first row, as text.
  std::string scalar(const std::string& sql) {
    std::string value;
    sqlite3_exec(
        db_, sql.c_str(),
        [](void* out, int, char** columns, char**) {
          *static_cast<std::string*>(out) = columns[0] ? columns[0] : "";
          return 1;  // one row is enough
        },
        &value, nullptr);
    return value;
  }

 private:
  sqlite3* db_ = nullptr;
};

// Bytes as an SQL blob literal's digits (X'...').
std::string hex(const std::string& bytes) {
  static constexpr char kDigits[] = "0123456789ABCDEF";
  std::string digits;
  for (unsigned char c : bytes) {
    digits += kDigits[c >> 4];
    digits += kDigits[c & 15];
  }
  return digits;
}

class JobStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    std::random_device random;
    std::string name = "hopper_job_store_test_";
    for (const auto part :
         {static_cast<unsigned>(::getpid()), static_cast<unsigned>(counter++), random()}) {
      name += std::to_string(part);
      name += '_';
    }
    dir_ = fs::temp_directory_path() / name;
    ASSERT_TRUE(fs::create_directories(dir_));
    path_ = dir_ / "jobs.sqlite";
    options_.path = path_.string();
    options_.durability = server::Durability::normal;  // no fsync needed to test logic
    options_.max_attempts = 3;
    options_.lease_duration_s = 30;
    options_.min_sample_interval_s = 1;
    options_.max_samples_per_job = 2000;
    options_.solver_version = "v1";
    options_.rules = std::make_shared<server::SolverResultRules>();
  }
  void TearDown() override {
    store_.reset();
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  JobStore& open() {
    store_.reset();
    store_ = std::make_unique<JobStore>(options_);
    return *store_;
  }
  JobStore& store() {
    if (!store_) open();
    return *store_;
  }

  server::SubmitOutcome submit(const std::string& request_id, const v1::SweepSpec& spec,
                               double now = kT0, bool force = false) {
    return store().submit_sweep(request_id, spec, expand(spec), force, now);
  }

  // Leases the next job as worker w on host h with the store's solver version.
  std::optional<server::GrantedLease> lease(const std::string& worker, double now) {
    return store().lease_job(worker, "host-" + worker, options_.solver_version, now);
  }

  v1::Job only_job(std::int64_t sweep_id) {
    const std::vector<v1::Job> jobs = store().list_jobs(sweep_id);
    EXPECT_THAT(jobs, SizeIs(1));
    return jobs.empty() ? v1::Job() : jobs[0];
  }

  fs::path dir_;
  fs::path path_;
  StoreOptions options_;
  std::unique_ptr<JobStore> store_;
};

// ---------------------------------------------------------------------------------------------
// The state machine's table

// Terminal states have no way out.
TEST(JobStoreStateMachine, TerminalStatesHaveNoOutgoingTransition) {
  for (v1::JobState state : {v1::QUEUED, v1::RUNNING, v1::HELD}) {
    EXPECT_FALSE(server::is_terminal(state));
  }
  for (v1::JobState state : {v1::SUCCEEDED, v1::FAILED, v1::CANCELLED, v1::DEAD, v1::SKIPPED}) {
    EXPECT_TRUE(server::is_terminal(state));
  }
  for (const server::Transition& t : server::kJobTransitions) {
    EXPECT_FALSE(server::is_terminal(t.from)) << server::job_state_name(t.from);
    EXPECT_NE(t.from, t.to);
  }
  EXPECT_STREQ(server::job_state_name(v1::QUEUED), "queued");
  EXPECT_STREQ(server::job_state_name(v1::DEAD), "dead");
}

// ---------------------------------------------------------------------------------------------
// Submission

TEST_F(JobStoreTest, SubmitStoresTheSweepAndItsJobsQueued) {
  const v1::SweepSpec spec = sweep_spec(3, "three outlets");
  const std::vector<wire::NewJob> expanded = expand(spec);
  const server::SubmitOutcome outcome = store().submit_sweep("req-1", spec, expanded, false, kT0);
  EXPECT_GT(outcome.sweep_id, 0);
  EXPECT_EQ(outcome.jobs, 3);
  EXPECT_EQ(outcome.from_cache, 0);
  EXPECT_FALSE(outcome.already_submitted);

  const v1::Sweep sweep = store().get_sweep(outcome.sweep_id);
  EXPECT_EQ(sweep.sweep_id(), outcome.sweep_id);
  EXPECT_EQ(sweep.name(), "three outlets");
  EXPECT_EQ(sweep.request_id(), "req-1");
  EXPECT_EQ(sweep.created_at(), kT0);
  EXPECT_EQ(sweep.jobs(), 3);
  ASSERT_THAT(sweep.counts(), SizeIs(1));
  EXPECT_EQ(sweep.counts(0).state(), v1::QUEUED);
  EXPECT_EQ(sweep.counts(0).jobs(), 3);
  EXPECT_FALSE(sweep.finished());
  EXPECT_FALSE(sweep.cancel_requested());
  EXPECT_EQ(sweep.spec().SerializeAsString(), spec.SerializeAsString());

  const std::vector<v1::Job> jobs = store().list_jobs(outcome.sweep_id);
  ASSERT_THAT(jobs, SizeIs(3));
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE("job " + std::to_string(i));
    const v1::Job& job = jobs[i];
    EXPECT_EQ(job.index(), i);
    EXPECT_EQ(job.sweep_id(), outcome.sweep_id);
    EXPECT_EQ(job.state(), v1::QUEUED);
    EXPECT_EQ(job.attempts(), 0);
    EXPECT_EQ(job.scene_hash(), expanded[i].scene_hash);
    ASSERT_THAT(job.parameters(), SizeIs(1));
    EXPECT_EQ(job.parameters(0).key(), "hopper.outlet_width_m");
    EXPECT_EQ(job.parameters(0).value(), expanded[i].parameters[0].second);
    EXPECT_EQ(job.worker(), "");
    EXPECT_EQ(job.created_at(), kT0);
    EXPECT_FALSE(job.from_cache());
    EXPECT_FALSE(job.cancel_requested());
    EXPECT_EQ(store().get_job(job.job_id()).SerializeAsString(), job.SerializeAsString());
  }
  EXPECT_LT(jobs[0].job_id(), jobs[1].job_id());
  EXPECT_LT(jobs[1].job_id(), jobs[2].job_id());
}

TEST_F(JobStoreTest, SubmitRecordsOneCreationEventPerJob) {
  const server::SubmitOutcome outcome = submit("req-1", sweep_spec(3));
  const std::vector<v1::Job> jobs = store().list_jobs(outcome.sweep_id);
  const std::vector<v1::Event> events = store().events_after(outcome.sweep_id, 0, 1000);
  ASSERT_THAT(events, SizeIs(3));
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE("event " + std::to_string(i));
    const v1::Event& event = events[i];
    EXPECT_EQ(event.sweep_id(), outcome.sweep_id);
    EXPECT_EQ(event.job_id(), jobs[i].job_id());
    EXPECT_EQ(event.at(), kT0);
    ASSERT_TRUE(event.has_transition());
    EXPECT_EQ(event.transition().from(), v1::JOB_STATE_UNSPECIFIED);
    EXPECT_EQ(event.transition().to(), v1::QUEUED);
    if (i > 0) {
      EXPECT_GT(event.cursor(), events[i - 1].cursor());
    }
  }
  EXPECT_GT(events[0].cursor(), 0);
  EXPECT_EQ(store().last_cursor(), events.back().cursor());
  // Resuming after a cursor gives only the later events; a limit cuts the list.
  EXPECT_THAT(store().events_after(outcome.sweep_id, events[0].cursor(), 1000), SizeIs(2));
  EXPECT_THAT(store().events_after(outcome.sweep_id, events.back().cursor(), 1000), IsEmpty());
  EXPECT_THAT(store().events_after(outcome.sweep_id, 0, 2), SizeIs(2));
}

// Events belong to their sweep: a watch of one sweep sees none of another's.
TEST_F(JobStoreTest, EventsAreKeptPerSweep) {
  const auto a = submit("a", sweep_spec(2));
  const auto b = submit("b", sweep_spec(3));
  EXPECT_THAT(store().events_after(a.sweep_id, 0, 1000), SizeIs(2));
  const std::vector<v1::Event> events_b = store().events_after(b.sweep_id, 0, 1000);
  ASSERT_THAT(events_b, SizeIs(3));
  for (const v1::Event& event : events_b) EXPECT_EQ(event.sweep_id(), b.sweep_id);
}

TEST_F(JobStoreTest, ListSweepsIsNewestFirst) {
  const auto a = submit("a", sweep_spec(1, "first"));
  const auto b = submit("b", sweep_spec(2, "second"), kT0 + 1);
  const std::vector<v1::Sweep> sweeps = store().list_sweeps(100);
  ASSERT_THAT(sweeps, SizeIs(2));
  EXPECT_EQ(sweeps[0].sweep_id(), b.sweep_id);
  EXPECT_EQ(sweeps[1].sweep_id(), a.sweep_id);
  EXPECT_THAT(store().list_sweeps(1), SizeIs(1));
}

// A sweep is stored with all its jobs or not at all: a failure on the second job's insert (here
// two jobs with the same index) rolls back the sweep and the first job.
TEST_F(JobStoreTest, FailedSubmissionStoresNothing) {
  const v1::SweepSpec spec = sweep_spec(2);
  std::vector<wire::NewJob> jobs = expand(spec);
  ASSERT_THAT(jobs, SizeIs(2));
  jobs[1].index = jobs[0].index;
  EXPECT_THROW(store().submit_sweep("req-1", spec, jobs, false, kT0), std::runtime_error);
  EXPECT_THAT(store().list_sweeps(100), IsEmpty());
  EXPECT_EQ(store().last_cursor(), 0);
  EXPECT_FALSE(lease("w1", kT0));
  // The request id was not taken by the failed attempt.
  const auto retry = submit("req-1", spec);
  EXPECT_FALSE(retry.already_submitted);
  EXPECT_THAT(store().list_jobs(retry.sweep_id), SizeIs(2));
}

// The same request id with the same sweep is a retry of the client: the sweep stored before.
TEST_F(JobStoreTest, ResubmittingTheSameRequestReturnsTheStoredSweep) {
  const auto first = submit("req-1", sweep_spec(3));
  const std::int64_t cursor = store().last_cursor();
  const auto again = submit("req-1", sweep_spec(3), kT0 + 60);
  EXPECT_EQ(again.sweep_id, first.sweep_id);
  EXPECT_EQ(again.jobs, 3);
  EXPECT_EQ(again.from_cache, 0);
  EXPECT_TRUE(again.already_submitted);
  EXPECT_THAT(store().list_sweeps(100), SizeIs(1));
  EXPECT_THAT(store().list_jobs(first.sweep_id), SizeIs(3));
  EXPECT_EQ(store().last_cursor(), cursor);
  EXPECT_EQ(store().get_sweep(first.sweep_id).created_at(), kT0);
}

// The same request id with another sweep is a client bug: refused, and nothing stored.
TEST_F(JobStoreTest, ReusingARequestIdForAnotherSweepIsAlreadyExists) {
  const auto first = submit("req-1", sweep_spec(3));
  const std::int64_t cursor = store().last_cursor();
  EXPECT_EQ(store_error([&] { submit("req-1", sweep_spec(2)); }), StoreError::Code::already_exists);
  EXPECT_EQ(store_error([&] { submit("req-1", sweep_spec(3, "renamed")); }),
            StoreError::Code::already_exists);
  EXPECT_THAT(store().list_sweeps(100), SizeIs(1));
  EXPECT_THAT(store().list_jobs(first.sweep_id), SizeIs(3));
  EXPECT_EQ(store().last_cursor(), cursor);
}

// ---------------------------------------------------------------------------------------------
// Leases

TEST_F(JobStoreTest, LeaseHeartbeatCompleteStoresOneResult) {
  const v1::SweepSpec spec = sweep_spec(1);
  const auto outcome = submit("req-1", spec);
  const v1::Job queued = only_job(outcome.sweep_id);

  const auto granted = lease("w1", kT0 + 10);
  ASSERT_TRUE(granted);
  EXPECT_EQ(granted->attempt, 1);
  EXPECT_EQ(granted->lease.job_id(), queued.job_id());
  EXPECT_FALSE(granted->lease.lease_id().empty());
  EXPECT_EQ(granted->scene.SerializeAsString(), expand(spec)[0].scene.SerializeAsString());
  EXPECT_FALSE(lease("w2", kT0 + 10)) << "the only job is already leased";

  v1::Job running = store().get_job(queued.job_id());
  EXPECT_EQ(running.state(), v1::RUNNING);
  EXPECT_EQ(running.attempts(), 1);
  EXPECT_EQ(running.worker(), "w1");

  const server::HeartbeatOutcome beat =
      store().heartbeat(granted->lease, progress("discharge", 5), kT0 + 20);
  EXPECT_FALSE(beat.cancel_requested);
  running = store().get_job(queued.job_id());
  EXPECT_EQ(running.phase(), v1::PHASE_DISCHARGE);
  EXPECT_EQ(running.discharged_fraction(), 0.25);  // 0.5 kg of 2 kg
  EXPECT_EQ(running.updated_at(), kT0 + 20);

  const v1::RunSummary result_summary = summary();
  EXPECT_EQ(store().complete(granted->lease, result_summary, "host-w1", kT0 + 10, kT0 + 100),
            v1::SUCCEEDED);
  EXPECT_EQ(store().get_job(queued.job_id()).state(), v1::SUCCEEDED);

  const std::vector<v1::JobResult> results = store().results(outcome.sweep_id);
  ASSERT_THAT(results, SizeIs(1));
  EXPECT_EQ(results[0].job().state(), v1::SUCCEEDED);
  ASSERT_TRUE(results[0].has_result());
  const v1::Result& result = results[0].result();
  EXPECT_EQ(result.job_id(), queued.job_id());
  EXPECT_EQ(result.source_job_id(), queued.job_id());
  EXPECT_EQ(result.scene_hash(), queued.scene_hash());
  EXPECT_EQ(result.solver_version(), "v1");
  EXPECT_EQ(result.worker_host(), "host-w1");
  EXPECT_EQ(result.attempt(), 1);
  EXPECT_EQ(result.started_at(), kT0 + 10);
  EXPECT_EQ(result.finished_at(), kT0 + 100);
  EXPECT_EQ(result.summary().SerializeAsString(), result_summary.SerializeAsString());

  // The lease ended with the job: a second report is refused and changes nothing.
  EXPECT_EQ(store_error([&] {
              store().complete(granted->lease, summary("jammed"), "other", kT0, kT0 + 200);
            }),
            StoreError::Code::failed_precondition);
  EXPECT_EQ(store_error([&] { store().heartbeat(granted->lease, progress("fill", 1), kT0 + 200); }),
            StoreError::Code::failed_precondition);
  const std::vector<v1::JobResult> after = store().results(outcome.sweep_id);
  ASSERT_THAT(after, SizeIs(1));
  EXPECT_EQ(after[0].result().SerializeAsString(), result.SerializeAsString());

  const v1::Sweep sweep = store().get_sweep(outcome.sweep_id);
  EXPECT_TRUE(sweep.finished());
  ASSERT_THAT(sweep.counts(), SizeIs(1));
  EXPECT_EQ(sweep.counts(0).state(), v1::SUCCEEDED);
}

// The job's history: created, leased by w1 (attempt 1), succeeded.
// One job's entry is the one results() gives for it.
TEST_F(JobStoreTest, JobResultIsTheResultsEntryOfOneJob) {
  const auto outcome = submit("req-1", sweep_spec(2));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  store().complete(granted->lease, summary(), "host-w1", kT0, kT0 + 1);
  const std::vector<v1::JobResult> all = store().results(outcome.sweep_id);
  for (const v1::JobResult& entry : all) {
    EXPECT_EQ(store().job_result(entry.job().job_id()).SerializeAsString(),
              entry.SerializeAsString());
  }
  EXPECT_TRUE(all[0].has_result());
  EXPECT_FALSE(all[1].has_result());
  EXPECT_EQ(store_error([&] { store().job_result(999); }), StoreError::Code::not_found);
}

TEST_F(JobStoreTest, TransitionsAreRecordedAsEvents) {
  const auto outcome = submit("req-1", sweep_spec(1));
  const auto granted = lease("w1", kT0 + 1);
  ASSERT_TRUE(granted);
  store().complete(granted->lease, summary(), "host-w1", kT0 + 1, kT0 + 2);
  const std::vector<v1::Event> events = store().events_after(outcome.sweep_id, 0, 1000);
  ASSERT_THAT(events, SizeIs(3));
  EXPECT_EQ(events[1].transition().from(), v1::QUEUED);
  EXPECT_EQ(events[1].transition().to(), v1::RUNNING);
  EXPECT_EQ(events[1].transition().attempt(), 1);
  EXPECT_EQ(events[1].transition().worker(), "w1");
  EXPECT_EQ(events[1].at(), kT0 + 1);
  EXPECT_EQ(events[2].transition().from(), v1::RUNNING);
  EXPECT_EQ(events[2].transition().to(), v1::SUCCEEDED);
  EXPECT_EQ(events[2].at(), kT0 + 2);
}

TEST_F(JobStoreTest, LeaseWithNothingQueuedIsNotGranted) {
  EXPECT_FALSE(lease("w1", kT0));
  submit("req-1", sweep_spec(1));
  EXPECT_TRUE(lease("w1", kT0));
  EXPECT_FALSE(lease("w1", kT0));
}

// A lease not renewed for lease_duration_s expires: the job is queued again and the next lease is
// a second attempt. The first worker, if it was only slow, must not overwrite the second's work.
TEST_F(JobStoreTest, ExpiredLeaseIsRequeuedAndTheStaleLeaseIsRefused) {
  const auto outcome = submit("req-1", sweep_spec(1));
  const auto first = lease("w1", kT0);
  ASSERT_TRUE(first);
  const std::int64_t job_id = first->lease.job_id();

  EXPECT_EQ(store().expire_leases(kT0 + options_.lease_duration_s), 0);  // exactly at the limit
  EXPECT_EQ(store().get_job(job_id).state(), v1::RUNNING);
  EXPECT_EQ(store().expire_leases(kT0 + options_.lease_duration_s + 1), 1);
  v1::Job job = store().get_job(job_id);
  EXPECT_EQ(job.state(), v1::QUEUED);
  EXPECT_EQ(job.attempts(), 1);
  EXPECT_THAT(job.last_error(), HasSubstr("lease"));

  const auto second = lease("w2", kT0 + options_.lease_duration_s + 2);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->attempt, 2);
  EXPECT_EQ(second->lease.job_id(), job_id);
  EXPECT_NE(second->lease.lease_id(), first->lease.lease_id());

  EXPECT_EQ(store_error([&] { store().heartbeat(first->lease, progress("fill", 1), kT0 + 40); }),
            StoreError::Code::failed_precondition);
  EXPECT_EQ(store_error([&] {
              store().complete(first->lease, summary("jammed"), "host-w1", kT0, kT0 + 41);
            }),
            StoreError::Code::failed_precondition);
  EXPECT_EQ(store_error([&] { store().fail(first->lease, "late", false, kT0 + 41); }),
            StoreError::Code::failed_precondition);
  EXPECT_EQ(store_error([&] { store().release(first->lease, kT0 + 41); }),
            StoreError::Code::failed_precondition);
  EXPECT_EQ(
      store_error([&] { store().store_samples(first->lease, {progress("fill", 1)}, kT0 + 41); }),
      StoreError::Code::failed_precondition);
  job = store().get_job(job_id);
  EXPECT_EQ(job.state(), v1::RUNNING);
  EXPECT_EQ(job.worker(), "w2");

  EXPECT_EQ(store().complete(second->lease, summary(), "host-w2", kT0 + 32, kT0 + 50),
            v1::SUCCEEDED);
  EXPECT_EQ(store_error([&] {
              store().complete(first->lease, summary("jammed"), "host-w1", kT0, kT0 + 51);
            }),
            StoreError::Code::failed_precondition);
  const std::vector<v1::JobResult> results = store().results(outcome.sweep_id);
  ASSERT_THAT(results, SizeIs(1));
  EXPECT_EQ(results[0].result().worker_host(), "host-w2");
  EXPECT_EQ(results[0].result().attempt(), 2);
  EXPECT_EQ(results[0].result().summary().status(), v1::RUN_STATUS_COMPLETED);
}

// A heartbeat renews the lease for lease_duration_s from the heartbeat.
TEST_F(JobStoreTest, HeartbeatRenewsTheLease) {
  submit("req-1", sweep_spec(1));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  store().heartbeat(granted->lease, progress("fill", 1), kT0 + 25);
  EXPECT_EQ(store().expire_leases(kT0 + 31), 0);
  EXPECT_EQ(store().expire_leases(kT0 + 25 + options_.lease_duration_s + 1), 1);
}

// Leasing returns expired leases to the queue first, so a dead worker's job is picked up
// without a separate expiry pass.
TEST_F(JobStoreTest, LeaseJobExpiresStaleLeasesFirst) {
  submit("req-1", sweep_spec(1));
  const auto first = lease("w1", kT0);
  ASSERT_TRUE(first);
  EXPECT_FALSE(lease("w2", kT0 + 10));
  const auto second = lease("w2", kT0 + options_.lease_duration_s + 1);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->attempt, 2);
  EXPECT_EQ(second->lease.job_id(), first->lease.job_id());
}

TEST_F(JobStoreTest, JobIsDeadAfterMaxAttemptsLeaseExpiries) {
  const auto outcome = submit("req-1", sweep_spec(1));
  double now = kT0;
  for (int attempt = 1; attempt <= options_.max_attempts; ++attempt) {
    SCOPED_TRACE("attempt " + std::to_string(attempt));
    std::string worker = "w";
    worker += std::to_string(attempt);
    const auto granted = lease(worker, now);
    ASSERT_TRUE(granted);
    EXPECT_EQ(granted->attempt, attempt);
    now += options_.lease_duration_s + 1;
    EXPECT_EQ(store().expire_leases(now), 1);
  }
  const v1::Job job = only_job(outcome.sweep_id);
  EXPECT_EQ(job.state(), v1::DEAD);
  EXPECT_EQ(job.attempts(), options_.max_attempts);
  EXPECT_THAT(job.last_error(), HasSubstr("lease"));
  EXPECT_THAT(job.last_error(), HasSubstr("w3"));
  EXPECT_FALSE(lease("w4", now));
  EXPECT_TRUE(store().get_sweep(outcome.sweep_id).finished());
}

// Job.last_error is the latest failure; a new lease (which moves with an empty error) is meant to
// keep it (job_store.cpp, move(): "CASE WHEN ? = '' THEN last_error ELSE ? END"), so a client
// watching a job on its second attempt still sees why the first one failed.
TEST_F(JobStoreTest, LastErrorSurvivesTheNextLease) {
  const auto outcome = submit("req-1", sweep_spec(1));
  ASSERT_TRUE(lease("w1", kT0));
  ASSERT_EQ(store().expire_leases(kT0 + options_.lease_duration_s + 1), 1);
  const std::string error = only_job(outcome.sweep_id).last_error();
  ASSERT_THAT(error, HasSubstr("lease"));
  ASSERT_TRUE(lease("w2", kT0 + options_.lease_duration_s + 2));
  const v1::Job job = only_job(outcome.sweep_id);
  EXPECT_EQ(job.state(), v1::RUNNING);
  EXPECT_EQ(job.last_error(), error);
}

// ---------------------------------------------------------------------------------------------
// Failures

TEST_F(JobStoreTest, RetryableFailureRequeuesUntilMaxAttemptsThenDead) {
  const auto outcome = submit("req-1", sweep_spec(1));
  for (int attempt = 1; attempt <= options_.max_attempts; ++attempt) {
    SCOPED_TRACE("attempt " + std::to_string(attempt));
    const auto granted = lease("w1", kT0 + attempt);
    ASSERT_TRUE(granted);
    EXPECT_EQ(granted->attempt, attempt);
    const v1::JobState expected = attempt < options_.max_attempts ? v1::QUEUED : v1::DEAD;
    EXPECT_EQ(store().fail(granted->lease, "worker out of memory " + std::to_string(attempt), true,
                           kT0 + attempt + 0.5),
              expected);
    EXPECT_EQ(only_job(outcome.sweep_id).state(), expected);
  }
  const v1::Job job = only_job(outcome.sweep_id);
  EXPECT_EQ(job.last_error(), "worker out of memory 3");
  EXPECT_EQ(job.attempts(), 3);
  EXPECT_FALSE(lease("w1", kT0 + 10));
  EXPECT_FALSE(store().results(outcome.sweep_id)[0].has_result());
}

TEST_F(JobStoreTest, NonRetryableFailureFailsAtOnce) {
  const auto outcome = submit("req-1", sweep_spec(1));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  EXPECT_EQ(store().fail(granted->lease, "scene is unstable", false, kT0 + 1), v1::FAILED);
  const v1::Job job = only_job(outcome.sweep_id);
  EXPECT_EQ(job.state(), v1::FAILED);
  EXPECT_EQ(job.attempts(), 1);
  EXPECT_EQ(job.last_error(), "scene is unstable");
  EXPECT_FALSE(lease("w1", kT0 + 2));
}

// A diverged run is an answer, not a result: the job fails and no result is stored (so it is
// never reused).
TEST_F(JobStoreTest, DivergedSummaryFailsTheJobWithoutAResult) {
  const auto outcome = submit("req-1", sweep_spec(1));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  EXPECT_EQ(store().complete(granted->lease, summary("diverged"), "host-w1", kT0, kT0 + 1),
            v1::FAILED);
  const std::vector<v1::JobResult> results = store().results(outcome.sweep_id);
  ASSERT_THAT(results, SizeIs(1));
  EXPECT_EQ(results[0].job().state(), v1::FAILED);
  EXPECT_FALSE(results[0].has_result());
  EXPECT_THAT(results[0].job().last_error(), HasSubstr("diverged"));
  EXPECT_THAT(results[0].job().last_error(), HasSubstr("step 12: particle 3 velocity"));

  // And an equal scene submitted later runs again rather than reusing nothing.
  const auto again = submit("req-2", sweep_spec(1));
  EXPECT_EQ(again.from_cache, 0);
  EXPECT_EQ(only_job(again.sweep_id).state(), v1::QUEUED);
}

TEST_F(JobStoreTest, JammedSummarySucceeds) {
  const auto outcome = submit("req-1", sweep_spec(1));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  EXPECT_EQ(store().complete(granted->lease, summary("jammed"), "host-w1", kT0, kT0 + 1),
            v1::SUCCEEDED);
  EXPECT_TRUE(store().results(outcome.sweep_id)[0].has_result());
}

// A worker shutting down hands its job back; that attempt does not count.
TEST_F(JobStoreTest, ReleaseRequeuesWithoutCountingTheAttempt) {
  const auto outcome = submit("req-1", sweep_spec(1));
  const auto first = lease("w1", kT0);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->attempt, 1);
  EXPECT_EQ(store().release(first->lease, kT0 + 1), v1::QUEUED);
  v1::Job job = only_job(outcome.sweep_id);
  EXPECT_EQ(job.state(), v1::QUEUED);
  EXPECT_EQ(job.attempts(), 0);

  const auto second = lease("w2", kT0 + 2);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->attempt, 1);
  // Released jobs never die of releases: max_attempts + 1 releases still leave it queued.
  ASSERT_EQ(store().release(second->lease, kT0 + 3), v1::QUEUED);
  for (int i = 0; i < options_.max_attempts; ++i) {
    const auto again = lease("w3", kT0 + 4 + i);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->attempt, 1);
    EXPECT_EQ(store().release(again->lease, kT0 + 4.5 + i), v1::QUEUED);
  }
  // The old lease is no longer valid.
  EXPECT_EQ(store_error([&] { store().release(first->lease, kT0 + 10); }),
            StoreError::Code::failed_precondition);
}

// A release after a counted failure keeps that failure's count.
TEST_F(JobStoreTest, ReleaseOfASecondAttemptLeasesTheSecondAttemptAgain) {
  submit("req-1", sweep_spec(1));
  const auto first = lease("w1", kT0);
  ASSERT_TRUE(first);
  ASSERT_EQ(store().fail(first->lease, "transient", true, kT0 + 1), v1::QUEUED);
  const auto second = lease("w1", kT0 + 2);
  ASSERT_TRUE(second);
  ASSERT_EQ(second->attempt, 2);
  ASSERT_EQ(store().release(second->lease, kT0 + 3), v1::QUEUED);
  const auto third = lease("w2", kT0 + 4);
  ASSERT_TRUE(third);
  EXPECT_EQ(third->attempt, 2);
}

// ---------------------------------------------------------------------------------------------
// Cancellation

TEST_F(JobStoreTest, CancelSweepCancelsQueuedJobsAtOnce) {
  const auto outcome = submit("req-1", sweep_spec(3));
  const v1::Sweep sweep = store().cancel_sweep(outcome.sweep_id, kT0 + 1);
  EXPECT_TRUE(sweep.cancel_requested());
  EXPECT_TRUE(sweep.finished());
  ASSERT_THAT(sweep.counts(), SizeIs(1));
  EXPECT_EQ(sweep.counts(0).state(), v1::CANCELLED);
  EXPECT_EQ(sweep.counts(0).jobs(), 3);
  EXPECT_THAT(states_of(store().list_jobs(outcome.sweep_id)),
              ElementsAre(v1::CANCELLED, v1::CANCELLED, v1::CANCELLED));
  EXPECT_FALSE(lease("w1", kT0 + 2));
  // Cancelling again changes nothing.
  EXPECT_TRUE(store().cancel_sweep(outcome.sweep_id, kT0 + 3).finished());
}

// A running job is cancelled when its worker next heartbeats: the heartbeat tells it, and the
// worker reports the run cancelled.
TEST_F(JobStoreTest, CancelSweepFlagsARunningJobUntilItsWorkerReports) {
  const auto outcome = submit("req-1", sweep_spec(2));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);

  const v1::Sweep sweep = store().cancel_sweep(outcome.sweep_id, kT0 + 1);
  EXPECT_FALSE(sweep.finished());
  std::vector<v1::Job> jobs = store().list_jobs(outcome.sweep_id);
  EXPECT_THAT(states_of(jobs), ElementsAre(v1::RUNNING, v1::CANCELLED));
  EXPECT_TRUE(jobs[0].cancel_requested());

  EXPECT_TRUE(
      store().heartbeat(granted->lease, progress("discharge", 3), kT0 + 2).cancel_requested);
  EXPECT_EQ(store().complete(granted->lease, summary("cancelled"), "host-w1", kT0, kT0 + 3),
            v1::CANCELLED);
  jobs = store().list_jobs(outcome.sweep_id);
  EXPECT_THAT(states_of(jobs), ElementsAre(v1::CANCELLED, v1::CANCELLED));
  EXPECT_FALSE(store().results(outcome.sweep_id)[0].has_result());
  EXPECT_TRUE(store().get_sweep(outcome.sweep_id).finished());
}

// A worker may instead report the cancelled run as a failure (even a retryable one): it is
// cancelled, not retried.
TEST_F(JobStoreTest, FailureOfACancelRequestedJobCancelsIt) {
  const auto outcome = submit("req-1", sweep_spec(1));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  store().cancel_sweep(outcome.sweep_id, kT0 + 1);
  EXPECT_EQ(store().fail(granted->lease, "stopped", true, kT0 + 2), v1::CANCELLED);
  EXPECT_EQ(only_job(outcome.sweep_id).state(), v1::CANCELLED);
  EXPECT_FALSE(lease("w1", kT0 + 3));
}

// A cancel-requested job whose worker vanished is cancelled when its lease expires, not retried.
TEST_F(JobStoreTest, LeaseExpiryOfACancelRequestedJobCancelsIt) {
  const auto outcome = submit("req-1", sweep_spec(1));
  ASSERT_TRUE(lease("w1", kT0));
  store().cancel_sweep(outcome.sweep_id, kT0 + 1);
  EXPECT_EQ(store().expire_leases(kT0 + options_.lease_duration_s + 1), 1);
  EXPECT_EQ(only_job(outcome.sweep_id).state(), v1::CANCELLED);
  EXPECT_FALSE(lease("w2", kT0 + options_.lease_duration_s + 2));
  EXPECT_TRUE(store().get_sweep(outcome.sweep_id).finished());
}

TEST_F(JobStoreTest, ReleaseOfACancelRequestedJobCancelsIt) {
  const auto outcome = submit("req-1", sweep_spec(1));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  store().cancel_job(granted->lease.job_id(), kT0 + 1);
  EXPECT_EQ(store().release(granted->lease, kT0 + 2), v1::CANCELLED);
  EXPECT_EQ(only_job(outcome.sweep_id).state(), v1::CANCELLED);
}

TEST_F(JobStoreTest, CancelJobCancelsOneQueuedJobAndFlagsARunningOne) {
  const auto outcome = submit("req-1", sweep_spec(3));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  const std::vector<v1::Job> jobs = store().list_jobs(outcome.sweep_id);

  const v1::Job cancelled = store().cancel_job(jobs[1].job_id(), kT0 + 1);
  EXPECT_EQ(cancelled.state(), v1::CANCELLED);
  const v1::Job flagged = store().cancel_job(jobs[0].job_id(), kT0 + 1);
  EXPECT_EQ(flagged.state(), v1::RUNNING);
  EXPECT_TRUE(flagged.cancel_requested());
  EXPECT_THAT(states_of(store().list_jobs(outcome.sweep_id)),
              ElementsAre(v1::RUNNING, v1::CANCELLED, v1::QUEUED));
  const v1::Sweep sweep = store().get_sweep(outcome.sweep_id);
  EXPECT_FALSE(sweep.cancel_requested());
  // One count per state present, in the enum's order.
  ASSERT_THAT(sweep.counts(), SizeIs(3));
  EXPECT_EQ(sweep.counts(0).state(), v1::QUEUED);
  EXPECT_EQ(sweep.counts(1).state(), v1::RUNNING);
  EXPECT_EQ(sweep.counts(2).state(), v1::CANCELLED);
  for (const v1::StateCount& count : sweep.counts()) EXPECT_EQ(count.jobs(), 1);
  EXPECT_TRUE(store().heartbeat(granted->lease, progress("fill", 1), kT0 + 2).cancel_requested);

  // A terminal job stays as it is.
  EXPECT_EQ(store().cancel_job(jobs[1].job_id(), kT0 + 3).state(), v1::CANCELLED);
}

// ---------------------------------------------------------------------------------------------
// Fairness

// A large sweep submitted first must not starve a small one behind it: the next lease goes to the
// sweep with the fewest running jobs.
TEST_F(JobStoreTest, LeasesGoToTheSweepWithTheFewestRunningJobs) {
  const auto a = submit("a", sweep_spec(5, "big"));
  const auto b = submit("b", sweep_spec(1, "small"), kT0 + 1);
  const auto first = lease("w1", kT0 + 2);
  const auto second = lease("w2", kT0 + 2);
  ASSERT_TRUE(first && second);
  EXPECT_EQ(store().get_job(first->lease.job_id()).sweep_id(), a.sweep_id);  // oldest on a tie
  EXPECT_EQ(store().get_job(first->lease.job_id()).index(), 0);
  EXPECT_EQ(store().get_job(second->lease.job_id()).sweep_id(), b.sweep_id);
  // B has nothing left queued: the rest come from A, in index order.
  const auto third = lease("w3", kT0 + 2);
  ASSERT_TRUE(third);
  EXPECT_EQ(store().get_job(third->lease.job_id()).sweep_id(), a.sweep_id);
  EXPECT_EQ(store().get_job(third->lease.job_id()).index(), 1);
}

// ---------------------------------------------------------------------------------------------
// Result reuse

TEST_F(JobStoreTest, EqualSceneAfterASuccessReusesTheResult) {
  const auto first = submit("req-1", sweep_spec(1, "first"));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  const v1::RunSummary result_summary = summary();
  ASSERT_EQ(store().complete(granted->lease, result_summary, "host-w1", kT0, kT0 + 100),
            v1::SUCCEEDED);
  const std::int64_t original = granted->lease.job_id();

  // A different name: the same physics, so the same scene hash.
  const auto second = submit("req-2", sweep_spec(1, "second"), kT0 + 200);
  EXPECT_NE(second.sweep_id, first.sweep_id);
  EXPECT_EQ(second.jobs, 1);
  EXPECT_EQ(second.from_cache, 1);
  EXPECT_FALSE(second.already_submitted);
  const v1::Job job = only_job(second.sweep_id);
  EXPECT_EQ(job.state(), v1::SUCCEEDED);
  EXPECT_TRUE(job.from_cache());
  EXPECT_EQ(job.attempts(), 0);
  EXPECT_TRUE(store().get_sweep(second.sweep_id).finished());

  const std::vector<v1::JobResult> results = store().results(second.sweep_id);
  ASSERT_THAT(results, SizeIs(1));
  ASSERT_TRUE(results[0].has_result());
  const v1::Result& result = results[0].result();
  EXPECT_EQ(result.job_id(), job.job_id());
  EXPECT_EQ(result.source_job_id(), original);
  EXPECT_EQ(result.worker_host(), "host-w1");
  EXPECT_EQ(result.attempt(), 1);
  EXPECT_EQ(result.finished_at(), kT0 + 100);
  EXPECT_EQ(result.summary().SerializeAsString(), result_summary.SerializeAsString());

  const std::vector<v1::Event> events = store().events_after(second.sweep_id, 0, 1000);
  ASSERT_THAT(events, SizeIs(1));
  EXPECT_EQ(events[0].transition().from(), v1::JOB_STATE_UNSPECIFIED);
  EXPECT_EQ(events[0].transition().to(), v1::SUCCEEDED);
  EXPECT_THAT(events[0].transition().error(), HasSubstr(std::to_string(original)));
  EXPECT_FALSE(lease("w2", kT0 + 201));

  // Resubmitting the cached sweep's request reports its cached jobs again.
  const auto again = submit("req-2", sweep_spec(1, "second"), kT0 + 300);
  EXPECT_TRUE(again.already_submitted);
  EXPECT_EQ(again.from_cache, 1);
}

TEST_F(JobStoreTest, ForceRunsAnEqualSceneAgain) {
  submit("req-1", sweep_spec(1));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  store().complete(granted->lease, summary(), "host-w1", kT0, kT0 + 1);

  const auto forced = submit("req-2", sweep_spec(1), kT0 + 2, /*force=*/true);
  EXPECT_EQ(forced.from_cache, 0);
  const v1::Job job = only_job(forced.sweep_id);
  EXPECT_EQ(job.state(), v1::QUEUED);
  EXPECT_FALSE(job.from_cache());
}

// Only some jobs of a sweep may be cached: those are succeeded, the others queued.
TEST_F(JobStoreTest, SweepReusesOnlyTheScenesThatSucceeded) {
  const auto first = submit("req-1", sweep_spec(1));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  store().complete(granted->lease, summary(), "host-w1", kT0, kT0 + 1);

  // The single-job sweep ran the base's 0.01 m outlet; this one adds a 0.008 m outlet before it.
  v1::SweepSpec spec = sweep_spec(1);
  v1::Axis* axis = spec.add_axes();
  axis->set_key("hopper.outlet_width_m");
  axis->add_values(0.008);
  axis->add_values(0.01);
  const auto second = submit("req-2", spec, kT0 + 2);
  EXPECT_EQ(second.from_cache, 1);
  EXPECT_THAT(states_of(store().list_jobs(second.sweep_id)),
              ElementsAre(v1::QUEUED, v1::SUCCEEDED));
  EXPECT_EQ(store().results(second.sweep_id)[1].result().source_job_id(),
            only_job(first.sweep_id).job_id());
}

// A result of another solver version is not reused: the solver may have changed its answer.
TEST_F(JobStoreTest, ResultOfAnotherSolverVersionIsNotReused) {
  submit("req-1", sweep_spec(1));
  const auto granted = store().lease_job("w1", "host-w1", "v0", kT0);
  ASSERT_TRUE(granted);
  store().complete(granted->lease, summary(), "host-w1", kT0, kT0 + 1);
  const auto second = submit("req-2", sweep_spec(1), kT0 + 2);
  EXPECT_EQ(second.from_cache, 0);
  EXPECT_EQ(only_job(second.sweep_id).state(), v1::QUEUED);
}

// Two sweeps submitted before either ran share a scene: it is computed once. The second sweep's
// job waits while the first's runs, and takes its result when it lands.
TEST_F(JobStoreTest, QueuedTwinOfARunningSceneWaitsAndThenReusesItsResult) {
  const auto first = submit("req-1", sweep_spec(1, "first"));
  const auto second = submit("req-2", sweep_spec(1, "second"), kT0 + 1);
  EXPECT_EQ(second.from_cache, 0);
  const auto granted = lease("w1", kT0 + 2);
  ASSERT_TRUE(granted);
  EXPECT_EQ(store().get_job(granted->lease.job_id()).sweep_id(), first.sweep_id);
  EXPECT_FALSE(lease("w2", kT0 + 3));  // the twin waits
  EXPECT_EQ(only_job(second.sweep_id).state(), v1::QUEUED);

  ASSERT_EQ(store().complete(granted->lease, summary(), "host-w1", kT0 + 2, kT0 + 100),
            v1::SUCCEEDED);
  // The twin took the result as it landed, without waiting for another lease call.
  const v1::Job twin = only_job(second.sweep_id);
  EXPECT_EQ(twin.state(), v1::SUCCEEDED);
  EXPECT_TRUE(twin.from_cache());
  EXPECT_EQ(twin.attempts(), 0);
  EXPECT_EQ(twin.last_error(), "");  // the reuse is the event's note, not an error
  EXPECT_TRUE(store().get_sweep(second.sweep_id).finished());
  EXPECT_FALSE(lease("w2", kT0 + 101));  // nothing left to run
  const std::vector<v1::JobResult> results = store().results(second.sweep_id);
  ASSERT_THAT(results, SizeIs(1));
  ASSERT_TRUE(results[0].has_result());
  EXPECT_EQ(results[0].result().source_job_id(), granted->lease.job_id());
  EXPECT_EQ(results[0].result().summary().SerializeAsString(), summary().SerializeAsString());

  const std::vector<v1::Event> events = store().events_after(second.sweep_id, 0, 1000);
  ASSERT_THAT(events, SizeIs(2));
  EXPECT_EQ(events[1].transition().from(), v1::QUEUED);
  EXPECT_EQ(events[1].transition().to(), v1::SUCCEEDED);
  EXPECT_THAT(events[1].transition().error(),
              HasSubstr("job " + std::to_string(granted->lease.job_id())));
}

// The wait is for a result, not for a run: a twin whose run fails gets leased and runs itself.
TEST_F(JobStoreTest, TwinOfAFailedRunIsLeasedAfterIt) {
  submit("req-1", sweep_spec(1, "first"));
  const auto second = submit("req-2", sweep_spec(1, "second"), kT0 + 1);
  const auto granted = lease("w1", kT0 + 2);
  ASSERT_TRUE(granted);
  EXPECT_FALSE(lease("w2", kT0 + 3));
  EXPECT_EQ(store().fail(granted->lease, "worker ran out of memory", false, kT0 + 4), v1::FAILED);
  const auto twin = lease("w2", kT0 + 5);
  ASSERT_TRUE(twin);
  EXPECT_EQ(twin->lease.job_id(), only_job(second.sweep_id).job_id());
  EXPECT_EQ(twin->attempt, 1);
}

// A forced job queued behind its running twin is not handed the twin's result: it runs itself.
TEST_F(JobStoreTest, ForcedJobDoesNotTakeAResultThatLandsWhileItIsQueued) {
  submit("req-1", sweep_spec(1, "first"));
  const auto forced = submit("req-2", sweep_spec(1, "forced"), kT0 + 1, /*force=*/true);
  const auto granted = lease("w1", kT0 + 2);
  ASSERT_TRUE(granted);
  ASSERT_EQ(store().complete(granted->lease, summary(), "host-w1", kT0 + 2, kT0 + 10),
            v1::SUCCEEDED);
  EXPECT_EQ(only_job(forced.sweep_id).state(), v1::QUEUED);
  const auto own = lease("w2", kT0 + 11);
  ASSERT_TRUE(own);
  EXPECT_EQ(own->lease.job_id(), only_job(forced.sweep_id).job_id());
}

// --force asks for a run of its own: a forced job neither waits for a running twin nor takes a
// result that appeared while it was queued.
TEST_F(JobStoreTest, ForcedJobRunsBesideItsRunningTwin) {
  submit("req-1", sweep_spec(1, "first"));
  const auto forced = submit("req-2", sweep_spec(1, "forced"), kT0 + 1, /*force=*/true);
  const auto granted = lease("w1", kT0 + 2);
  ASSERT_TRUE(granted);
  const auto beside = lease("w2", kT0 + 3);
  ASSERT_TRUE(beside);
  EXPECT_EQ(beside->lease.job_id(), only_job(forced.sweep_id).job_id());
  ASSERT_EQ(store().complete(granted->lease, summary(), "host-w1", kT0 + 2, kT0 + 10),
            v1::SUCCEEDED);
  EXPECT_EQ(only_job(forced.sweep_id).state(), v1::RUNNING);
}

// A run whose first half of particles (1 g each) left at 0.02 kg/s and the second half at
// 0.01 kg/s: a window in the second half reads 0.01 kg/s, the default 0.2-0.8 a rate between.
v1::DischargeEvents two_rate_events(int particles = 200) {
  constexpr double kMass = 0.001;
  v1::DischargeEvents events;
  double time = 0;
  for (int i = 0; i < particles; ++i) {
    time += kMass / (i < particles / 2 ? 0.02 : 0.01);
    events.add_exit_times_s(time);
    events.add_exit_masses_kg(kMass);
  }
  return events;
}

// The summary a worker sends with those events, read over the minimal scene's window.
v1::RunSummary summary_of(const v1::DischargeEvents& events) {
  v1::RunSummary s = summary();
  s.set_discharged_particles(events.exit_times_s_size());
  wire::read_steady_rate(events, 0.2, 0.8, s);
  return s;
}

// The minimal scene with each of these steady-window starts: one job each, or the base's own
// window for no starts.
v1::SweepSpec window_spec(const std::string& name, const std::vector<double>& starts) {
  v1::SweepSpec spec = sweep_spec(1, name);
  v1::Axis* axis = spec.add_axes();
  axis->set_key("discharge.steady_window_start");
  for (double start : starts) axis->add_values(start);
  return spec;
}

// What is left of a summary without its reading over the steady window (wire/steady_rate.hpp).
v1::RunSummary without_window_reading(v1::RunSummary summary) {
  summary.clear_discharge_rate_kg_s();
  summary.clear_discharge_rate_standard_error_kg_s();
  summary.clear_rate_window_start_s();
  summary.clear_rate_window_end_s();
  summary.clear_rate_points();
  return summary;
}

// A scene that differs from a run's only in its steady window is that run read another way: it
// succeeds at submission with the run's summary, the rate read over its own window.
TEST_F(JobStoreTest, ASceneDifferingOnlyInItsWindowIsReadFromTheStoredRun) {
  const auto first = submit("req-1", sweep_spec(1, "first"));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  const v1::DischargeEvents events = two_rate_events();
  const v1::RunSummary run = summary_of(events);
  ASSERT_EQ(store().complete(granted->lease, run, "host-w1", kT0, kT0 + 100, events),
            v1::SUCCEEDED);
  const std::int64_t original = granted->lease.job_id();

  const auto second = submit("req-2", window_spec("late window", {0.6}), kT0 + 200);
  EXPECT_EQ(second.from_cache, 1);
  const v1::Job job = only_job(second.sweep_id);
  EXPECT_EQ(job.state(), v1::SUCCEEDED);
  EXPECT_TRUE(job.from_cache());
  EXPECT_NE(job.scene_hash(), only_job(first.sweep_id).scene_hash());
  const std::vector<v1::JobResult> results = store().results(second.sweep_id);
  ASSERT_THAT(results, SizeIs(1));
  const v1::Result& result = results[0].result();
  EXPECT_EQ(result.source_job_id(), original);
  EXPECT_EQ(result.scene_hash(), job.scene_hash());
  EXPECT_EQ(result.finished_at(), kT0 + 100);
  // 0.6-0.8 of the mass left in the second half, at 0.01 kg/s; the run's own window reads more.
  EXPECT_NEAR(result.summary().discharge_rate_kg_s(), 0.01, 1e-12);
  EXPECT_GT(run.discharge_rate_kg_s(), 0.0105);
  EXPECT_EQ(without_window_reading(result.summary()).SerializeAsString(),
            without_window_reading(run).SerializeAsString());
  const std::vector<v1::Event> log = store().events_after(second.sweep_id, 0, 1000);
  ASSERT_THAT(log, SizeIs(1));
  EXPECT_THAT(log[0].transition().error(),
              HasSubstr("read the run of job " + std::to_string(original) +
                        " over this scene's steady window"));

  // The run's own scene is still copied whole, not read again.
  const auto third = submit("req-3", sweep_spec(1, "third"), kT0 + 300);
  EXPECT_EQ(store().results(third.sweep_id)[0].result().summary().SerializeAsString(),
            run.SerializeAsString());
}

// Window settings submitted with their run (a speed-accuracy study of the window) wait while it
// runs and are read from it when it lands: the run is computed once for all of them.
TEST_F(JobStoreTest, WindowTwinsWaitForTheirRunAndAreReadWhenItLands) {
  const auto study = submit("req-1", window_spec("windows", {0.2, 0.6}));
  const auto granted = lease("w1", kT0 + 1);
  ASSERT_TRUE(granted);
  EXPECT_EQ(store().get_job(granted->lease.job_id()).index(), 0);
  EXPECT_FALSE(lease("w2", kT0 + 2));  // the 0.6 window waits for the same run
  const v1::DischargeEvents events = two_rate_events();
  ASSERT_EQ(
      store().complete(granted->lease, summary_of(events), "host-w1", kT0 + 1, kT0 + 50, events),
      v1::SUCCEEDED);
  EXPECT_THAT(states_of(store().list_jobs(study.sweep_id)),
              ElementsAre(v1::SUCCEEDED, v1::SUCCEEDED));
  EXPECT_TRUE(store().get_sweep(study.sweep_id).finished());
  const std::vector<v1::JobResult> results = store().results(study.sweep_id);
  ASSERT_THAT(results, SizeIs(2));
  EXPECT_EQ(results[1].result().source_job_id(), granted->lease.job_id());
  EXPECT_NEAR(results[1].result().summary().discharge_rate_kg_s(), 0.01, 1e-12);
  EXPECT_FALSE(lease("w2", kT0 + 51));
}

// Without its discharge events (a worker that left them out, or a run too large to send them) a
// run answers only its own scene: a window twin waits for it and then runs itself.
TEST_F(JobStoreTest, ARunWithoutItsEventsIsNotReadAgain) {
  const auto study = submit("req-1", window_spec("windows", {0.2, 0.6}));
  const auto granted = lease("w1", kT0 + 1);
  ASSERT_TRUE(granted);
  ASSERT_EQ(
      store().complete(granted->lease, summary_of(two_rate_events()), "host-w1", kT0 + 1, kT0 + 50),
      v1::SUCCEEDED);
  EXPECT_THAT(states_of(store().list_jobs(study.sweep_id)), ElementsAre(v1::SUCCEEDED, v1::QUEUED));
  const auto twin = lease("w2", kT0 + 51);
  ASSERT_TRUE(twin);
  EXPECT_EQ(store().get_job(twin->lease.job_id()).index(), 1);
  EXPECT_EQ(submit("req-2", window_spec("another", {0.5}), kT0 + 52).from_cache, 0);
}

// A scene differing only in its window can be forced to run, like an equal one.
TEST_F(JobStoreTest, ForcedWindowTwinRunsItself) {
  submit("req-1", sweep_spec(1, "first"));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  const v1::DischargeEvents events = two_rate_events();
  store().complete(granted->lease, summary_of(events), "host-w1", kT0, kT0 + 1, events);
  const auto forced = submit("req-2", window_spec("forced", {0.6}), kT0 + 2, /*force=*/true);
  EXPECT_EQ(forced.from_cache, 0);
  EXPECT_EQ(only_job(forced.sweep_id).state(), v1::QUEUED);
}

// A queued job whose scene has a result that was not handed to it (a file of schema version 1
// could hold one: two equal scenes queued, one of them run, under the old server) is settled
// from the result by the next lease, which hands out the next scene in the same call.
TEST_F(JobStoreTest, LeaseSettlesAQueuedJobWhoseSceneHasAResult) {
  v1::SweepSpec two = sweep_spec(1, "two outlets");
  v1::Axis* axis = two.add_axes();
  axis->set_key("hopper.outlet_width_m");
  axis->add_values(0.01);
  axis->add_values(0.008);
  const auto first = submit("req-1", sweep_spec(1, "one"));
  const auto second = submit("req-2", two, kT0 + 1);
  const auto granted = lease("w1", kT0 + 2);  // the 0.01 m scene, of the first sweep
  ASSERT_TRUE(granted);
  ASSERT_EQ(store().get_job(granted->lease.job_id()).sweep_id(), first.sweep_id);
  const std::string twin_id = std::to_string(store().list_jobs(second.sweep_id)[0].job_id());
  store_.reset();
  {  // The old server's state: the twin is kept out of completion's hand-off.
    RawDb raw(path_);
    ASSERT_EQ(raw.exec("UPDATE jobs SET forced = 1 WHERE id = " + twin_id), "");
  }
  open();
  ASSERT_EQ(store().complete(granted->lease, summary(), "host-w1", kT0 + 2, kT0 + 10),
            v1::SUCCEEDED);
  store_.reset();
  {
    RawDb raw(path_);
    ASSERT_EQ(raw.exec("UPDATE jobs SET forced = 0 WHERE id = " + twin_id), "");
  }
  open();
  ASSERT_EQ(store().list_jobs(second.sweep_id)[0].state(), v1::QUEUED);
  const auto next = lease("w1", kT0 + 11);
  ASSERT_TRUE(next);
  EXPECT_EQ(store().get_job(next->lease.job_id()).index(), 1);  // the 0.008 m scene
  EXPECT_THAT(states_of(store().list_jobs(second.sweep_id)),
              ElementsAre(v1::SUCCEEDED, v1::RUNNING));
}

// ---------------------------------------------------------------------------------------------
// Progress samples

// The rule of store_samples: a sample is kept when it is the job's first, or when its wall time is
// at least min_sample_interval_s after the last kept one; at most max_samples_per_job are kept.
std::vector<double> expected_kept(const std::vector<double>& wall, double interval, int cap) {
  std::vector<double> kept;
  std::optional<double> last;
  for (double w : wall) {
    if (static_cast<int>(kept.size()) >= cap) break;
    if (last && w < *last + interval) continue;
    kept.push_back(w);
    last = w;
  }
  return kept;
}

std::vector<v1::MetricSample> samples_every_tenth_second(double until_s) {
  std::vector<v1::MetricSample> samples;
  for (int i = 0; i <= static_cast<int>(until_s * 10 + 0.5); ++i) {
    v1::MetricSample sample = progress("discharge", i / 10.0);  // exact tenths: 1.0, 2.0, ...
    sample.set_step(100 * i);
    samples.push_back(sample);
  }
  return samples;
}

std::vector<double> sample_walls(const std::vector<v1::Event>& events) {
  std::vector<double> walls;
  for (const v1::Event& event : events) {
    if (event.has_sample()) walls.push_back(event.sample().wall_s());
  }
  return walls;
}

TEST_F(JobStoreTest, SamplesAreDownsampledToTheMinimumInterval) {
  const auto outcome = submit("req-1", sweep_spec(1));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  const std::int64_t before = store().last_cursor();
  const std::vector<v1::MetricSample> samples = samples_every_tenth_second(5.0);
  ASSERT_THAT(samples, SizeIs(51));
  std::vector<double> walls;
  for (const auto& s : samples) walls.push_back(s.wall_s());
  const std::vector<double> expected = expected_kept(walls, 1.0, 2000);
  ASSERT_EQ(expected, (std::vector<double>{0, 1, 2, 3, 4, 5}));

  EXPECT_EQ(store().store_samples(granted->lease, samples, kT0 + 1), 6);
  const std::vector<v1::Event> events = store().events_after(outcome.sweep_id, before, 1000);
  EXPECT_EQ(sample_walls(events), expected);
  ASSERT_THAT(events, SizeIs(6));
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].job_id(), granted->lease.job_id());
    EXPECT_EQ(events[i].sample().step(), static_cast<std::int64_t>(1000 * i));
    if (i) {
      EXPECT_GT(events[i].cursor(), events[i - 1].cursor());
    }
  }

  // The interval counts from the last kept sample across calls: 5.5 is too soon, 6.0 is not.
  EXPECT_EQ(store().store_samples(granted->lease, {progress("discharge", 5.5)}, kT0 + 2), 0);
  EXPECT_EQ(store().store_samples(granted->lease, {progress("discharge", 6.0)}, kT0 + 3), 1);
}

// The dashboard's live M(t): one job's events, in order, a page at a time, none of another job's.
TEST_F(JobStoreTest, JobEventsAreThatJobsOnlyInOrderAPageAtATime) {
  submit("req-1", sweep_spec(2));
  const auto first = lease("w1", kT0);
  const auto second = lease("w2", kT0);
  ASSERT_TRUE(first && second);
  const std::vector<v1::MetricSample> samples = samples_every_tenth_second(5.0);
  ASSERT_EQ(store().store_samples(second->lease, samples, kT0 + 1), 6);
  ASSERT_EQ(store().store_samples(first->lease, samples, kT0 + 1), 6);

  const std::vector<v1::Event> all = store().job_events_after(first->lease.job_id(), 0, 1000);
  std::vector<v1::Event> samples_of_first;
  for (const v1::Event& event : all) {
    EXPECT_EQ(event.job_id(), first->lease.job_id());
    if (event.has_sample()) samples_of_first.push_back(event);
  }
  EXPECT_EQ(sample_walls(samples_of_first), (std::vector<double>{0, 1, 2, 3, 4, 5}));
  for (std::size_t i = 1; i < all.size(); ++i) EXPECT_GT(all[i].cursor(), all[i - 1].cursor());

  const std::vector<v1::Event> page = store().job_events_after(first->lease.job_id(), 0, 2);
  ASSERT_THAT(page, SizeIs(2));
  const std::vector<v1::Event> rest =
      store().job_events_after(first->lease.job_id(), page.back().cursor(), 1000);
  ASSERT_EQ(rest.size(), all.size() - 2);
  EXPECT_EQ(rest.front().cursor(), all[2].cursor());
  EXPECT_EQ(store_error([&] { store().job_events_after(999, 0, 10); }),
            StoreError::Code::not_found);
}

// A table's page of results: in job order from the offset, at most the limit, the end empty.
TEST_F(JobStoreTest, ResultsComeInPagesInJobOrder) {
  const auto outcome = submit("req-1", sweep_spec(5));
  const auto indices = [&](int offset, int limit) {
    std::vector<int> out;
    for (const auto& r : store().results(outcome.sweep_id, offset, limit)) {
      out.push_back(r.job().index());
    }
    return out;
  };
  EXPECT_THAT(indices(0, 0), ElementsAre(0, 1, 2, 3, 4));
  EXPECT_THAT(indices(1, 2), ElementsAre(1, 2));
  EXPECT_THAT(indices(4, 10), ElementsAre(4));
  EXPECT_THAT(indices(5, 10), ElementsAre());
}

TEST_F(JobStoreTest, SamplesAreCappedPerJob) {
  options_.max_samples_per_job = 4;
  const auto outcome = submit("req-1", sweep_spec(1));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  const std::int64_t before = store().last_cursor();
  EXPECT_EQ(store().store_samples(granted->lease, samples_every_tenth_second(5.0), kT0 + 1), 4);
  EXPECT_EQ(store().store_samples(granted->lease, {progress("discharge", 100)}, kT0 + 2), 0);
  EXPECT_EQ(sample_walls(store().events_after(outcome.sweep_id, before, 1000)),
            (std::vector<double>{0, 1, 2, 3}));
}

// An interval of 0 keeps every sample (still within the cap).
TEST_F(JobStoreTest, ZeroIntervalKeepsEverySample) {
  options_.min_sample_interval_s = 0;
  const auto outcome = submit("req-1", sweep_spec(1));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  const std::int64_t before = store().last_cursor();
  EXPECT_EQ(store().store_samples(granted->lease, samples_every_tenth_second(0.5), kT0 + 1), 6);
  EXPECT_THAT(sample_walls(store().events_after(outcome.sweep_id, before, 1000)), SizeIs(6));
}

// ---------------------------------------------------------------------------------------------
// The database itself

// The state machine is enforced by a trigger, so even SQL written past the store cannot move a
// job along a transition that kJobTransitions does not list.
TEST_F(JobStoreTest, DatabaseRefusesAnIllegalStateTransition) {
  const auto outcome = submit("req-1", sweep_spec(2));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  store().complete(granted->lease, summary(), "host-w1", kT0, kT0 + 1);
  store_.reset();

  RawDb raw(path_);
  ASSERT_EQ(raw.scalar("SELECT COUNT(*) FROM jobs WHERE state = 'succeeded'"), "1");
  EXPECT_THAT(raw.exec("UPDATE jobs SET state = 'queued' WHERE state = 'succeeded'"),
              HasSubstr("illegal job state transition"));
  EXPECT_THAT(raw.exec("UPDATE jobs SET state = 'dead' WHERE state = 'queued'"),
              HasSubstr("illegal job state transition"));
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM jobs WHERE state = 'succeeded'"), "1");
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM jobs WHERE state = 'queued'"), "1");
  // A listed transition is allowed.
  EXPECT_EQ(raw.exec("UPDATE jobs SET state = 'cancelled' WHERE state = 'queued'"), "");
  (void)outcome;
}

// A job is born queued, held (a replicate seed) or succeeded from the cache; never running.
TEST_F(JobStoreTest, DatabaseRefusesInsertingARunningJob) {
  const auto outcome = submit("req-1", sweep_spec(1));
  store_.reset();
  RawDb raw(path_);
  const std::string error = raw.exec(
      "INSERT INTO jobs(sweep_id, job_index, parameters, scene, scene_hash, state, lease_id, "
      "lease_expires_at, created_at, updated_at) VALUES (" +
      std::to_string(outcome.sweep_id) + ", 7, x'', x'', 'h', 'running', 'lease', 1, 0, 0)");
  EXPECT_THAT(error, HasSubstr("a new job is queued, held or reuses a result"));
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM jobs"), "1");
}

// The trigger's table and kJobTransitions are one state machine, however the file was migrated.
TEST_F(JobStoreTest, DatabaseTransitionsAreTheStateMachinesTable) {
  EXPECT_EQ(store().integrity_check(), "ok");
  store_.reset();
  RawDb raw(path_);
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM job_transitions"),
            std::to_string(std::size(server::kJobTransitions)));
  for (const server::Transition& t : server::kJobTransitions) {
    EXPECT_EQ(raw.scalar(std::string("SELECT COUNT(*) FROM job_transitions WHERE from_state = '") +
                         server::job_state_name(t.from) + "' AND to_state = '" +
                         server::job_state_name(t.to) + "'"),
              "1")
        << server::job_state_name(t.from) << " -> " << server::job_state_name(t.to);
  }
}

// What schema versions 8 (the no_rate outcome, in replicate_points), 7 (checkpoints), 6
// (replicates by precision), 5 (the write probe) and 4 (the run hashes and the discharge events)
// added.
constexpr const char* kUndoSinceVersionThree =
    "DROP TABLE checkpoints; DROP TABLE replicate_points; DROP INDEX jobs_by_point; ALTER TABLE "
    "jobs DROP COLUMN "
    "replicate_point; DROP TRIGGER jobs_inserted_queued_held_or_cached; CREATE TRIGGER "
    "jobs_inserted_queued_or_cached BEFORE INSERT ON jobs WHEN NEW.state NOT IN ('queued', "
    "'succeeded') BEGIN SELECT RAISE(ABORT, 'a new job is queued or reuses a result'); END; "
    "DELETE FROM job_transitions WHERE from_state = 'held'; DELETE FROM job_states WHERE name IN "
    "('held', 'skipped'); "
    "DROP TABLE write_probe; DROP INDEX jobs_by_run; ALTER TABLE jobs DROP COLUMN run_hash; DROP "
    "INDEX results_by_run; "
    "ALTER TABLE results DROP COLUMN run_hash; ALTER TABLE results DROP COLUMN discharge_events; "
    "DROP INDEX events_by_job; ";

// A file of schema version 3 is migrated in place. Its jobs and results have no run hash, so an
// old result is copied to an equal scene but never read over another window; a run after the
// migration is.
TEST_F(JobStoreTest, VersionThreeFileIsMigrated) {
  submit("req-1", sweep_spec(1, "old"));
  const auto granted = lease("w1", kT0 + 1);
  ASSERT_TRUE(granted);
  const v1::DischargeEvents events = two_rate_events();
  ASSERT_EQ(
      store().complete(granted->lease, summary_of(events), "host-w1", kT0 + 1, kT0 + 2, events),
      v1::SUCCEEDED);
  store_.reset();
  {
    RawDb raw(path_);
    ASSERT_EQ(raw.exec(std::string(kUndoSinceVersionThree) + "PRAGMA user_version = 3"), "");
  }
  open();
  EXPECT_EQ(store().integrity_check(), "ok");
  EXPECT_EQ(submit("req-2", sweep_spec(1, "equal"), kT0 + 3).from_cache, 1);
  const auto window = submit("req-3", window_spec("window", {0.6}), kT0 + 4);
  EXPECT_EQ(window.from_cache, 0);
  const auto rerun = lease("w1", kT0 + 5);
  ASSERT_TRUE(rerun);
  EXPECT_EQ(rerun->lease.job_id(), only_job(window.sweep_id).job_id());
  ASSERT_EQ(store().complete(rerun->lease, summary_of(events), "host-w1", kT0 + 5, kT0 + 6, events),
            v1::SUCCEEDED);
  const auto later = submit("req-4", window_spec("later", {0.5}), kT0 + 7);
  EXPECT_EQ(later.from_cache, 1);
  EXPECT_EQ(store().results(later.sweep_id)[0].result().source_job_id(), rerun->lease.job_id());
}

// A file of schema version 1 (before a queued job could take a result) is migrated in place: its
// jobs keep their states, and the new transition, column and index exist.
TEST_F(JobStoreTest, VersionOneFileIsMigrated) {
  const auto outcome = submit("req-1", sweep_spec(2));
  store_.reset();
  {
    RawDb raw(path_);
    ASSERT_EQ(raw.exec("DELETE FROM job_transitions WHERE from_state = 'queued' AND "
                       "to_state = 'succeeded'; ALTER TABLE jobs DROP COLUMN forced; "
                       "DROP INDEX jobs_by_scene; " +
                       std::string(kUndoSinceVersionThree) + "PRAGMA user_version = 1"),
              "");
  }
  open();
  EXPECT_EQ(store().integrity_check(), "ok");
  EXPECT_THAT(states_of(store().list_jobs(outcome.sweep_id)), ElementsAre(v1::QUEUED, v1::QUEUED));
  const auto twin = submit("req-2", sweep_spec(2, "twin"), kT0 + 1);
  const auto granted = lease("w1", kT0 + 2);
  ASSERT_TRUE(granted);
  ASSERT_EQ(store().complete(granted->lease, summary(), "host-w1", kT0 + 2, kT0 + 3),
            v1::SUCCEEDED);
  ASSERT_TRUE(lease("w1", kT0 + 4));   // the first sweep's second scene
  EXPECT_FALSE(lease("w2", kT0 + 5));  // the twin's first scene reused, its second waits
  EXPECT_THAT(states_of(store().list_jobs(twin.sweep_id)), ElementsAre(v1::SUCCEEDED, v1::QUEUED));
  store_.reset();
  RawDb raw(path_);
  EXPECT_EQ(raw.scalar("PRAGMA user_version"), std::to_string(server::job_store_schema_version()));
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM sqlite_schema WHERE name = 'jobs_by_scene'"), "1");
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM sqlite_schema WHERE name = 'events_by_job'"), "1");
}

// Each job keeps the values its scene resolved to (SceneValues), set at submission; a file of
// schema version 9, whose jobs kept only their parameters, gets them from the stored scenes.
TEST_F(JobStoreTest, JobsKeepTheirSceneValuesAndAVersionNineFileGetsThem) {
  const auto outcome = submit("req-1", sweep_spec(2));
  const std::vector<v1::Job> submitted = store().list_jobs(outcome.sweep_id);
  ASSERT_THAT(submitted, SizeIs(2));
  for (const v1::Job& job : submitted) {
    ASSERT_TRUE(job.has_values());
    EXPECT_EQ(job.values().outlet_width_m(), job.parameters(0).value());
    EXPECT_EQ(job.values().particle_diameter_m(), 0.002);  // minimal_scene's
  }
  store_.reset();
  {
    RawDb raw(path_);
    std::string strip;
    for (const v1::Job& job : submitted) {
      v1::Job parameters_only;
      *parameters_only.mutable_parameters() = job.parameters();
      strip += "UPDATE jobs SET parameters = X'" + hex(parameters_only.SerializeAsString()) +
               "' WHERE id = " + std::to_string(job.job_id()) + ";";
    }
    ASSERT_EQ(raw.exec(strip + "PRAGMA user_version = 9"), "");
  }
  open();
  const std::vector<v1::Job> migrated = store().list_jobs(outcome.sweep_id);
  ASSERT_THAT(migrated, SizeIs(2));
  for (std::size_t i = 0; i < migrated.size(); ++i) {
    EXPECT_EQ(migrated[i].values().SerializeAsString(), submitted[i].values().SerializeAsString());
    EXPECT_EQ(migrated[i].parameters(0).value(), submitted[i].parameters(0).value());
  }
  store_.reset();
  RawDb raw(path_);
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM sqlite_schema WHERE name = 'scene_values_missing'"),
            "0");
}

// Schema 10 kept a run's status and end reason, and a sample's or checkpoint's phase, as text at
// the fields the enums replaced. A version-10 file's summaries and events become the enums.
TEST_F(JobStoreTest, AVersionTenFilesTextStatusesAndPhasesBecomeTheEnums) {
  const auto outcome = submit("req-1", sweep_spec(1));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  const std::int64_t job_id = granted->lease.job_id();
  ASSERT_EQ(store().complete(granted->lease, summary("jammed"), "host-w1", kT0, kT0 + 3),
            v1::SUCCEEDED);
  store_.reset();
  {
    const auto with_text = [](google::protobuf::Message& message, int field,
                              const std::string& text) {
      message.GetReflection()->MutableUnknownFields(&message)->AddLengthDelimited(field, text);
    };
    v1::RunSummary old_summary = summary("jammed");
    old_summary.clear_status();
    old_summary.clear_end_reason();
    with_text(old_summary, 1, "jammed");
    with_text(old_summary, 2, "flow_stopped");
    v1::Event sample_event;
    sample_event.mutable_sample()->set_time_s(42);
    with_text(*sample_event.mutable_sample(), 1, "discharge");
    v1::Event checkpoint_event;
    checkpoint_event.mutable_checkpoint()->set_kind(v1::CheckpointEvent::STORED);
    checkpoint_event.mutable_checkpoint()->mutable_checkpoint()->set_time_s(43);
    with_text(*checkpoint_event.mutable_checkpoint()->mutable_checkpoint(), 2, "fill");
    const std::string row =
        "(" + std::to_string(outcome.sweep_id) + ", " + std::to_string(job_id) + ", X'";
    RawDb raw(path_);
    ASSERT_EQ(raw.exec("UPDATE results SET summary = X'" + hex(old_summary.SerializeAsString()) +
                       "'; INSERT INTO events(sweep_id, job_id, payload) VALUES " + row +
                       hex(sample_event.SerializeAsString()) + "'), " + row +
                       hex(checkpoint_event.SerializeAsString()) + "'); PRAGMA user_version = 10"),
              "");
  }
  open();
  const v1::RunSummary migrated = store().results(outcome.sweep_id)[0].result().summary();
  EXPECT_EQ(migrated.status(), v1::RUN_STATUS_JAMMED);
  EXPECT_EQ(migrated.end_reason(), v1::END_REASON_FLOW_STOPPED);
  EXPECT_TRUE(migrated.GetReflection()->GetUnknownFields(migrated).empty());
  EXPECT_EQ(migrated.steps(), summary().steps());  // the rest as it was
  int converted = 0;
  for (const v1::Event& e : store().events_after(outcome.sweep_id, 0, 1000)) {
    if (e.has_sample() && e.sample().time_s() == 42) {
      EXPECT_EQ(e.sample().phase(), v1::PHASE_DISCHARGE);
      ++converted;
    }
    if (e.has_checkpoint() && e.checkpoint().checkpoint().time_s() == 43) {
      EXPECT_EQ(e.checkpoint().checkpoint().phase(), v1::PHASE_FILL);
      ++converted;
    }
  }
  EXPECT_EQ(converted, 2);
}

// The rules of the solver and the fits are required: a store without them would fail only when a
// sweep first needed them, inside a transaction. It is refused before its file is created.
TEST_F(JobStoreTest, AStoreWithoutItsResultRulesIsRefused) {
  options_.rules = nullptr;
  EXPECT_THROW(open(), std::invalid_argument);
  EXPECT_FALSE(fs::exists(path_));
}

TEST_F(JobStoreTest, ReopenedStoreHasEverything) {
  const auto outcome = submit("req-1", sweep_spec(3));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  store().complete(granted->lease, summary(), "host-w1", kT0, kT0 + 1);
  const auto running = lease("w2", kT0 + 2);
  ASSERT_TRUE(running);
  const std::int64_t cursor = store().last_cursor();
  const std::string jobs_before = [&] {
    std::string text;
    for (const v1::Job& job : store().list_jobs(outcome.sweep_id)) text += job.SerializeAsString();
    return text;
  }();
  store_.reset();

  open();
  EXPECT_EQ(store().integrity_check(), "ok");
  EXPECT_EQ(store().last_cursor(), cursor);
  std::string jobs_after;
  for (const v1::Job& job : store().list_jobs(outcome.sweep_id))
    jobs_after += job.SerializeAsString();
  EXPECT_EQ(jobs_after, jobs_before);
  EXPECT_TRUE(store().results(outcome.sweep_id)[0].has_result());
  EXPECT_EQ(store().get_sweep(outcome.sweep_id).request_id(), "req-1");
  // The lease granted before the restart is still the job's lease.
  EXPECT_FALSE(store().heartbeat(running->lease, progress("fill", 1), kT0 + 3).cancel_requested);
  // And the idempotency key too.
  EXPECT_TRUE(submit("req-1", sweep_spec(3)).already_submitted);
  store_.reset();

  RawDb raw(path_);
  EXPECT_EQ(raw.scalar("PRAGMA user_version"), std::to_string(server::job_store_schema_version()));
}

TEST_F(JobStoreTest, NewStoreIsIntactAndAtTheCurrentSchemaVersion) {
  EXPECT_GE(server::job_store_schema_version(), 1);
  EXPECT_EQ(store().integrity_check(), "ok");
  store_.reset();
  RawDb raw(path_);
  EXPECT_EQ(raw.scalar("PRAGMA user_version"), std::to_string(server::job_store_schema_version()));
}

// A file written by a newer hopper-server is refused rather than misread.
TEST_F(JobStoreTest, NewerSchemaVersionIsRefused) {
  open();
  store_.reset();
  {
    RawDb raw(path_);
    ASSERT_EQ(
        raw.exec("PRAGMA user_version = " + std::to_string(server::job_store_schema_version() + 1)),
        "");
  }
  EXPECT_THAT(runtime_error_message([&] { open(); }), HasSubstr("newer"));
}

// Another program's SQLite file is not taken for an empty job store.
TEST_F(JobStoreTest, AFolderThatCannotBeWrittenIsNamed) {
  options_.path = (dir_ / "missing" / "jobs.sqlite").string();
  EXPECT_THAT(runtime_error_message([&] { open(); }),
              HasSubstr("jobs.sqlite: cannot write in " + (dir_ / "missing").string() +
                        " (No such file or directory)"));
}

TEST_F(JobStoreTest, ForeignSqliteFileIsRefused) {
  {
    RawDb raw(path_);
    ASSERT_EQ(raw.exec("CREATE TABLE notes(text TEXT); INSERT INTO notes VALUES ('mine');"), "");
  }
  EXPECT_THAT(runtime_error_message([&] { open(); }), HasSubstr("not a hopper job store"));
  RawDb raw(path_);
  EXPECT_EQ(raw.scalar("SELECT text FROM notes"), "mine");
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM sqlite_schema"), "1");
}

// Refusing a foreign file must leave it as it was: the store switches a file to WAL journal mode
// when it opens it, and doing that to another program's database before refusing it changes that
// program's file (and leaves -wal and -shm files beside it).
TEST_F(JobStoreTest, RefusedForeignFileKeepsItsJournalMode) {
  {
    RawDb raw(path_);
    ASSERT_EQ(raw.exec("CREATE TABLE notes(text TEXT)"), "");
    ASSERT_EQ(raw.scalar("PRAGMA journal_mode"), "delete");
  }
  EXPECT_THAT(runtime_error_message([&] { open(); }), HasSubstr("not a hopper job store"));
  RawDb raw(path_);
  EXPECT_EQ(raw.scalar("PRAGMA journal_mode"), "delete");
}

// ---------------------------------------------------------------------------------------------
// Unknown ids

TEST_F(JobStoreTest, UnknownIdsAreNotFound) {
  const auto outcome = submit("req-1", sweep_spec(1));
  const std::int64_t no_sweep = outcome.sweep_id + 100;
  const std::int64_t no_job = only_job(outcome.sweep_id).job_id() + 100;
  EXPECT_EQ(store_error([&] { store().get_sweep(no_sweep); }), StoreError::Code::not_found);
  EXPECT_EQ(store_error([&] { store().list_jobs(no_sweep); }), StoreError::Code::not_found);
  EXPECT_EQ(store_error([&] { store().results(no_sweep); }), StoreError::Code::not_found);
  EXPECT_EQ(store_error([&] { store().events_after(no_sweep, 0, 10); }),
            StoreError::Code::not_found);
  EXPECT_EQ(store_error([&] { store().cancel_sweep(no_sweep, kT0); }), StoreError::Code::not_found);
  EXPECT_EQ(store_error([&] { store().get_job(no_job); }), StoreError::Code::not_found);
  EXPECT_EQ(store_error([&] { store().cancel_job(no_job, kT0); }), StoreError::Code::not_found);
  v1::Lease unknown;
  unknown.set_job_id(no_job);
  unknown.set_lease_id("0123456789abcdef0123456789abcdef");
  EXPECT_EQ(store_error([&] { store().heartbeat(unknown, progress("fill", 1), kT0); }),
            StoreError::Code::not_found);
  EXPECT_EQ(store_error([&] { store().complete(unknown, summary(), "h", kT0, kT0); }),
            StoreError::Code::not_found);
  EXPECT_EQ(store_error([&] { store().fail(unknown, "e", true, kT0); }),
            StoreError::Code::not_found);
  EXPECT_EQ(store_error([&] { store().release(unknown, kT0); }), StoreError::Code::not_found);
  EXPECT_EQ(store_error([&] { store().store_samples(unknown, {}, kT0); }),
            StoreError::Code::not_found);
  // The store still works after the refusals (each rolled its transaction back).
  EXPECT_TRUE(lease("w1", kT0));
}

// A lease id that is not the job's (a forged or mistyped one) is refused for a known job.
TEST_F(JobStoreTest, WrongLeaseIdOfAKnownJobIsFailedPrecondition) {
  submit("req-1", sweep_spec(1));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  v1::Lease wrong = granted->lease;
  wrong.set_lease_id("not-the-lease");
  EXPECT_EQ(store_error([&] { store().heartbeat(wrong, progress("fill", 1), kT0 + 1); }),
            StoreError::Code::failed_precondition);
  EXPECT_EQ(store_error([&] { store().complete(wrong, summary(), "h", kT0, kT0 + 1); }),
            StoreError::Code::failed_precondition);
  EXPECT_EQ(store().get_job(granted->lease.job_id()).state(), v1::RUNNING);
}

}  // namespace

namespace {

// Group commit (server/job_store.cpp): calls from many threads share transactions, each in a
// savepoint. Every call's work must land exactly once, a call that fails must undo only its own
// work, and each transition must be announced once, after its commit.
TEST_F(JobStoreTest, ConcurrentCallsLoseNothingAndAFailedCallUndoesOnlyItself) {
  constexpr int kThreads = 8;
  constexpr int kJobs = 240;
  std::mutex announced_mutex;
  std::map<std::int64_t, int> succeeded_announcements;
  options_.on_transition = [&](const server::TransitionRecord& record) {
    std::lock_guard lock(announced_mutex);
    if (record.to == v1::SUCCEEDED) ++succeeded_announcements[record.job_id];
  };
  v1::SweepSpec spec = sweep_spec(1);
  v1::Axis* seeds = spec.add_axes();
  seeds->set_key("seed");
  for (int seed = 1; seed <= kJobs; ++seed) seeds->add_values(seed);
  const std::int64_t sweep_id = submit("many", spec).sweep_id;

  std::atomic<int> completed{0}, refused{0}, wrongly_accepted{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      const std::string worker = "w" + std::to_string(t);
      for (int n = 0;; ++n) {
        const auto granted = lease(worker, kT0 + 1);
        if (!granted) return;
        // A call that fails inside a group: its own work is undone, the others' is not.
        v1::Lease stale = granted->lease;
        stale.set_lease_id("not-" + stale.lease_id());
        if (store_error([&] { store().heartbeat(stale, progress("discharge", n), kT0 + 2); })) {
          ++refused;
        } else {
          ++wrongly_accepted;
        }
        store().heartbeat(granted->lease, progress("discharge", n), kT0 + 2);
        store().complete(granted->lease, summary(), "host-" + worker, kT0 + 1, kT0 + 3);
        ++completed;
      }
    });
  }
  for (std::thread& thread : threads) thread.join();

  EXPECT_EQ(completed, kJobs);
  EXPECT_EQ(refused, kJobs);
  EXPECT_EQ(wrongly_accepted, 0);
  EXPECT_EQ(succeeded_announcements.size(), static_cast<std::size_t>(kJobs));
  for (const auto& [job, times] : succeeded_announcements) EXPECT_EQ(times, 1) << "job " << job;
  open();  // what a restarted server would find
  const std::vector<v1::Job> jobs = store().list_jobs(sweep_id);
  ASSERT_THAT(jobs, SizeIs(kJobs));
  for (const v1::Job& job : jobs) {
    EXPECT_EQ(job.state(), v1::SUCCEEDED) << "job " << job.job_id();
    EXPECT_EQ(job.attempts(), 1) << "job " << job.job_id();
  }
  EXPECT_THAT(store().results(sweep_id), SizeIs(kJobs));
  EXPECT_EQ(store().integrity_check(), "ok");
}

// ---------------------------------------------------------------------------------------------
// Replicates by precision

v1::SweepSpec replicates_spec(int outlets, double target, int min_seeds, int max_seeds) {
  v1::SweepSpec spec = sweep_spec(outlets, "replicates");
  v1::Replicates* replicates = spec.mutable_replicates();
  replicates->set_until_relative_ci95(target);
  replicates->set_min_seeds(min_seeds);
  replicates->set_max_seeds(max_seeds);
  return spec;
}

class ReplicatesTest : public JobStoreTest {
 protected:
  // Leases the next job and completes it with this rate; returns its id.
  std::int64_t run_next(double rate_kg_s, double now, const std::string& status = "completed") {
    const auto granted = lease("w1", now);
    EXPECT_TRUE(granted);
    if (!granted) return 0;
    v1::RunSummary s = summary(status);
    s.set_discharge_rate_kg_s(rate_kg_s);
    EXPECT_EQ(store().complete(granted->lease, s, "host-w1", now, now + 1), v1::SUCCEEDED);
    return granted->lease.job_id();
  }
  int decisions(std::int64_t sweep_id) {
    int n = 0;
    for (const v1::Event& e : store().events_after(sweep_id, 0, 10000)) n += e.has_replicates();
    return n;
  }
};

// Two outlet widths, seeds by precision (5% target, 2 to 4 seeds): the first point's two rates
// 1% apart leave a 6.3% interval, so two held seeds are released; the second point's equal rates
// reach the target at once and skip theirs. Seeds vary slowest in the job order.
TEST_F(ReplicatesTest, HeldSeedsAreReleasedUntilTheIntervalIsNarrowEnough) {
  const auto outcome = submit("req-1", replicates_spec(2, 0.05, 2, 4));
  EXPECT_EQ(outcome.jobs, 8);
  const std::vector<v1::Job> submitted = store().list_jobs(outcome.sweep_id);
  EXPECT_THAT(states_of(submitted), ElementsAre(v1::QUEUED, v1::QUEUED, v1::QUEUED, v1::QUEUED,
                                                v1::HELD, v1::HELD, v1::HELD, v1::HELD));
  EXPECT_EQ(submitted[0].parameters(0).key(), "seed");
  EXPECT_EQ(submitted[6].parameters(0).value(), 4);
  EXPECT_EQ(submitted[6].parameters(1).value(), 0.006);

  run_next(1.00, kT0 + 1);  // outlet 0.006, seed 1
  run_next(2.00, kT0 + 2);  // outlet 0.007, seed 1
  run_next(1.01, kT0 + 3);  // outlet 0.006, seed 2: its point is judged
  run_next(2.00, kT0 + 4);  // outlet 0.007, seed 2: reached
  EXPECT_THAT(states_of(store().list_jobs(outcome.sweep_id)),
              ElementsAre(v1::SUCCEEDED, v1::SUCCEEDED, v1::SUCCEEDED, v1::SUCCEEDED, v1::QUEUED,
                          v1::SKIPPED, v1::QUEUED, v1::SKIPPED));
  EXPECT_FALSE(store().get_sweep(outcome.sweep_id).finished());
  run_next(1.00, kT0 + 5);
  run_next(1.01, kT0 + 6);

  open();  // what a restarted server finds
  const v1::Sweep sweep = store().get_sweep(outcome.sweep_id);
  EXPECT_TRUE(sweep.finished());
  ASSERT_THAT(sweep.replicate_points(), SizeIs(2));
  const v1::ReplicatePoint& first = sweep.replicate_points(0);
  EXPECT_EQ(first.outcome(), v1::REACHED);
  EXPECT_EQ(first.seeds_ended(), 4);
  EXPECT_EQ(first.rates(), 4);
  EXPECT_DOUBLE_EQ(first.mean_rate_kg_s(), 1.005);
  // t(0.975, 3) = 3.18245, s = 0.0057735.
  EXPECT_NEAR(first.relative_ci95(), 3.18245 * 0.0057735 / 2 / 1.005, 1e-6);
  ASSERT_THAT(first.parameters(), SizeIs(1));
  EXPECT_EQ(first.parameters(0).key(), "hopper.outlet_width_m");
  const v1::ReplicatePoint& second = sweep.replicate_points(1);
  EXPECT_EQ(second.outcome(), v1::REACHED);
  EXPECT_EQ(second.seeds_ended(), 2);
  EXPECT_EQ(second.relative_ci95(), 0);
  EXPECT_EQ(decisions(outcome.sweep_id), 3);
  EXPECT_THAT(store().replicate_points(outcome.sweep_id), SizeIs(2));
  EXPECT_EQ(store().integrity_check(), "ok");
}

// A jammed run spends a seed but gives no rate; a point that cannot reach its target stops at
// the maximum, and says so.
TEST_F(ReplicatesTest, JammedRunsSpendSeedsAndTheMaximumEndsThePoint) {
  const auto outcome = submit("req-1", replicates_spec(1, 0.001, 2, 3));
  run_next(1.0, kT0 + 1);
  run_next(1.0, kT0 + 2, "jammed");
  EXPECT_THAT(states_of(store().list_jobs(outcome.sweep_id)),
              ElementsAre(v1::SUCCEEDED, v1::SUCCEEDED, v1::QUEUED));
  v1::ReplicatePoint point = store().replicate_points(outcome.sweep_id).at(0);
  EXPECT_EQ(point.outcome(), v1::PENDING);
  EXPECT_EQ(point.seeds_ended(), 2);
  EXPECT_EQ(point.rates(), 1);
  EXPECT_FALSE(point.has_relative_ci95());
  run_next(1.2, kT0 + 3);
  point = store().replicate_points(outcome.sweep_id).at(0);
  EXPECT_EQ(point.outcome(), v1::MAX_REACHED);
  EXPECT_EQ(point.rates(), 2);
  EXPECT_GT(point.relative_ci95(), 0.001);
  EXPECT_TRUE(store().get_sweep(outcome.sweep_id).finished());
}

// A point whose minimum of seeds all jammed is done at its minimum, not at its maximum: it does
// not flow, and its held seeds are skipped.
TEST_F(ReplicatesTest, APointWhoseMinimumAllJammedEndsWithoutARate) {
  const auto outcome = submit("req-1", replicates_spec(1, 0.02, 2, 8));
  run_next(1.0, kT0 + 1, "jammed");
  run_next(1.0, kT0 + 2, "jammed");
  const v1::ReplicatePoint point = store().replicate_points(outcome.sweep_id).at(0);
  EXPECT_EQ(point.outcome(), v1::NO_RATE);
  EXPECT_EQ(point.seeds_ended(), 2);
  EXPECT_EQ(point.rates(), 0);
  const auto jobs = store().list_jobs(outcome.sweep_id);
  ASSERT_THAT(jobs, SizeIs(8));
  EXPECT_THAT(states_of(jobs), ::testing::Each(::testing::AnyOf(v1::SUCCEEDED, v1::SKIPPED)));
  EXPECT_TRUE(store().get_sweep(outcome.sweep_id).finished());
  open();  // as a restarted server reads it
  EXPECT_EQ(store().replicate_points(outcome.sweep_id).at(0).outcome(), v1::NO_RATE);
  EXPECT_EQ(store().integrity_check(), "ok");
}

// A version-7 file keeps its judged replicate points through the table's copy to version 8.
TEST_F(ReplicatesTest, VersionSevenPointsAreKeptThroughTheMigration) {
  const auto outcome = submit("req-1", replicates_spec(1, 0.02, 3, 8));
  run_next(1.0, kT0 + 1);
  run_next(1.5, kT0 + 2);
  run_next(0.7, kT0 + 3);  // judged: the interval is wide, more seeds are released
  const v1::ReplicatePoint before = store().replicate_points(outcome.sweep_id).at(0);
  ASSERT_EQ(before.seeds_ended(), 3);
  store_.reset();
  {
    RawDb raw(path_);
    ASSERT_EQ(raw.exec("CREATE TABLE old_points(sweep_id INTEGER NOT NULL REFERENCES sweeps(id), "
                       "point INTEGER NOT NULL CHECK (point >= 0), parameters BLOB NOT NULL, "
                       "outcome TEXT NOT NULL CHECK (outcome IN ('pending', 'reached', "
                       "'max_reached', 'stopped')), seeds_ended INTEGER NOT NULL DEFAULT 0, "
                       "rates INTEGER NOT NULL DEFAULT 0, mean_rate_kg_s REAL, relative_ci95 "
                       "REAL, PRIMARY KEY (sweep_id, point)) WITHOUT ROWID; INSERT INTO old_points "
                       "SELECT * FROM replicate_points; DROP TABLE replicate_points; ALTER TABLE "
                       "old_points RENAME TO replicate_points; DROP INDEX events_by_job; "
                       "PRAGMA user_version = 7"),
              "");
    // The version-7 rule refuses the new outcome: the file is what version 7 wrote.
    EXPECT_THAT(raw.exec("UPDATE replicate_points SET outcome = 'no_rate'"),
                HasSubstr("CHECK constraint failed"));
  }
  open();
  EXPECT_EQ(store().integrity_check(), "ok");
  const v1::ReplicatePoint after = store().replicate_points(outcome.sweep_id).at(0);
  EXPECT_EQ(after.SerializeAsString(), before.SerializeAsString());
}

// A seed running at the cancel ends afterwards: its stopped point counts it.
TEST_F(ReplicatesTest, CancellingTheSweepCancelsHeldSeedsAndStopsItsPoints) {
  const auto outcome = submit("req-1", replicates_spec(2, 0.05, 2, 3));
  run_next(1.0, kT0 + 1);
  const auto running = lease("w1", kT0 + 2);  // the second point's first seed
  ASSERT_TRUE(running);
  const v1::Sweep sweep = store().cancel_sweep(outcome.sweep_id, kT0 + 3);
  EXPECT_FALSE(sweep.finished());
  for (const v1::ReplicatePoint& point : sweep.replicate_points()) {
    EXPECT_EQ(point.outcome(), v1::STOPPED);
  }
  v1::RunSummary late = summary();
  late.set_discharge_rate_kg_s(2.0);
  ASSERT_EQ(store().complete(running->lease, late, "host-w1", kT0 + 2, kT0 + 4), v1::SUCCEEDED);
  EXPECT_TRUE(store().get_sweep(outcome.sweep_id).finished());
  EXPECT_THAT(states_of(store().list_jobs(outcome.sweep_id)),
              ElementsAre(v1::SUCCEEDED, v1::SUCCEEDED, v1::CANCELLED, v1::CANCELLED, v1::CANCELLED,
                          v1::CANCELLED));
  const auto points = store().replicate_points(outcome.sweep_id);
  ASSERT_THAT(points, SizeIs(2));
  for (const v1::ReplicatePoint& point : points) {
    EXPECT_EQ(point.outcome(), v1::STOPPED);
    EXPECT_EQ(point.rates(), 1) << point.point();
  }
  EXPECT_EQ(points[1].seeds_ended(), 3);  // its run, and the two seeds the cancel ended
}

// A second sweep of the same scenes finds every result it needs at submission: its points are
// judged there and then, released seeds take their earlier results, and no job is leased.
TEST_F(ReplicatesTest, AnEqualSweepIsJudgedFromEarlierResultsAtSubmission) {
  const v1::SweepSpec spec = replicates_spec(2, 0.05, 2, 4);
  const auto first = submit("req-1", spec);
  for (const double rate : {1.00, 2.00, 1.01, 2.00, 1.00, 1.01}) run_next(rate, kT0 + 1);
  ASSERT_TRUE(store().get_sweep(first.sweep_id).finished());

  const auto again = submit("req-2", spec, kT0 + 10);
  EXPECT_EQ(again.from_cache, 4);  // the first seeds; the released ones take theirs as released
  EXPECT_FALSE(lease("w2", kT0 + 11));
  const v1::Sweep sweep = store().get_sweep(again.sweep_id);
  EXPECT_TRUE(sweep.finished());
  EXPECT_THAT(states_of(store().list_jobs(again.sweep_id)),
              ElementsAre(v1::SUCCEEDED, v1::SUCCEEDED, v1::SUCCEEDED, v1::SUCCEEDED, v1::SUCCEEDED,
                          v1::SKIPPED, v1::SUCCEEDED, v1::SKIPPED));
  const auto before = store().replicate_points(first.sweep_id);
  ASSERT_THAT(sweep.replicate_points(), SizeIs(2));
  for (int p = 0; p < 2; ++p) {
    EXPECT_EQ(sweep.replicate_points(p).outcome(), before[p].outcome());
    EXPECT_EQ(sweep.replicate_points(p).seeds_ended(), before[p].seeds_ended());
    EXPECT_EQ(sweep.replicate_points(p).relative_ci95(), before[p].relative_ci95());
  }
}

}  // namespace

namespace checkpoints {

v1::CheckpointInfo discharge_at(double time_s, std::int64_t step) {
  v1::CheckpointInfo info;
  info.set_phase(v1::PHASE_DISCHARGE);
  info.set_time_s(time_s);
  info.set_step(step);
  return info;
}

std::vector<v1::CheckpointEvent> checkpoint_events(server::JobStore& store, std::int64_t sweep) {
  std::vector<v1::CheckpointEvent> out;
  for (const v1::Event& e : store.events_after(sweep, 0, 1000)) {
    if (e.has_checkpoint()) out.push_back(e.checkpoint());
  }
  return out;
}

}  // namespace checkpoints

// The latest checkpoint replaces the earlier one; the next attempt is leased with it and gets its
// bytes back; every step is an event.
TEST_F(JobStoreTest, ALeaseAfterAHandBackCarriesTheLatestCheckpoint) {
  using checkpoints::discharge_at;
  const auto outcome = submit("req-1", sweep_spec(1));
  const auto first = lease("w1", kT0);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->checkpoint.size_bytes(), 0);
  store().put_checkpoint(first->lease, discharge_at(0.2, 400), "early state", kT0 + 1);
  store().put_checkpoint(first->lease, discharge_at(0.5, 1000), "later state", kT0 + 2);
  ASSERT_EQ(store().release(first->lease, kT0 + 3), v1::QUEUED);

  const auto second = lease("w2", kT0 + 4);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->checkpoint.size_bytes(), 11);
  EXPECT_EQ(second->checkpoint.step(), 1000);
  EXPECT_EQ(second->checkpoint.attempt(), 1);
  const auto stored = store().checkpoint(second->lease);
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->state, "later state");
  EXPECT_EQ(stored->info.time_s(), 0.5);
  store().report_resume(second->lease, true, "", kT0 + 5);

  const auto events = checkpoints::checkpoint_events(store(), outcome.sweep_id);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].kind(), v1::CheckpointEvent::STORED);
  EXPECT_EQ(events[1].kind(), v1::CheckpointEvent::STORED);
  EXPECT_EQ(events[1].checkpoint().size_bytes(), 11);
  EXPECT_EQ(events[2].kind(), v1::CheckpointEvent::RESUMED);
  EXPECT_EQ(events[2].attempt(), 1);  // a handed-back attempt does not count
}

TEST_F(JobStoreTest, ARefusedCheckpointIsDroppedAndSaidWhy) {
  const auto outcome = submit("req-1", sweep_spec(1));
  const auto first = lease("w1", kT0);
  ASSERT_TRUE(first);
  store().put_checkpoint(first->lease, checkpoints::discharge_at(0.5, 1000), "state", kT0 + 1);
  ASSERT_EQ(store().fail(first->lease, "worker lost", true, kT0 + 2), v1::QUEUED);
  const auto second = lease("w2", kT0 + 3);
  ASSERT_TRUE(second);
  ASSERT_GT(second->checkpoint.size_bytes(), 0);
  store().report_resume(second->lease, false, "written by solver 0.2.0", kT0 + 4);
  EXPECT_FALSE(store().checkpoint(second->lease));
  const auto events = checkpoints::checkpoint_events(store(), outcome.sweep_id);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[1].kind(), v1::CheckpointEvent::REFUSED);
  EXPECT_EQ(events[1].refusal(), "written by solver 0.2.0");
  EXPECT_EQ(events[1].attempt(), 2);
}

TEST_F(JobStoreTest, AJobThatEndsDropsItsCheckpoint) {
  submit("req-1", sweep_spec(1));
  const auto granted = lease("w1", kT0);
  ASSERT_TRUE(granted);
  store().put_checkpoint(granted->lease, checkpoints::discharge_at(0.5, 1000), "state", kT0 + 1);
  const v1::DischargeEvents events = two_rate_events();
  ASSERT_EQ(store().complete(granted->lease, summary_of(events), "host-w1", kT0, kT0 + 2, events),
            v1::SUCCEEDED);
  store_.reset();
  RawDb raw(path_);
  EXPECT_EQ(raw.scalar("SELECT count(*) FROM checkpoints"), "0");
}

// Only the current lease holder stores or reads a job's checkpoint.
TEST_F(JobStoreTest, AnExpiredLeaseNeitherStoresNorReadsACheckpoint) {
  submit("req-1", sweep_spec(1));
  const auto first = lease("w1", kT0);
  ASSERT_TRUE(first);
  store().expire_leases(kT0 + options_.lease_duration_s + 1);
  const auto second = lease("w2", kT0 + options_.lease_duration_s + 2);
  ASSERT_TRUE(second);
  EXPECT_THROW(
      store().put_checkpoint(first->lease, checkpoints::discharge_at(0.5, 10), "x", kT0 + 40),
      server::StoreError);
  EXPECT_THROW(store().checkpoint(first->lease), server::StoreError);
  EXPECT_FALSE(store().checkpoint(second->lease));
}

// Checkpoints with real processes: a worker killed with SIGKILL mid-discharge loses only what it
// ran since its last checkpoint; the next worker resumes from it and the job's result is the
// uninterrupted run's to the bit (each particle's exit time, compared with the same scene run in
// this process). A checkpoint of another solver version is refused, the job starts again at t = 0
// and its events say why.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dem/simulation.hpp"
#include "service_support.hpp"
#include "sqlite.hpp"
#include "wire/scene_codec.hpp"

namespace service_test {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

class Checkpoints : public ServiceFixture {
 protected:
  // About 3 s of solver time in the Release build, 8 s sanitized (fewer particles there).
  static v1::Scene scene() { return slow_scene(kSanitizedBuild ? 400 : 1000); }

  // The checkpoint events of the sweep so far (a watch cut short by its deadline).
  std::vector<v1::CheckpointEvent> checkpoint_events(std::int64_t sweep_id) {
    std::vector<v1::CheckpointEvent> out;
    grpc::Status status;
    for (const v1::Event& e : watch(*client_, sweep_id, 0, &status, 500ms)) {
      if (e.has_checkpoint()) out.push_back(e.checkpoint());
    }
    return out;
  }

  // Waits for a checkpoint stored in the discharge, past a tenth of it.
  bool discharge_checkpoint_stored(std::int64_t sweep_id) {
    return eventually(
        [&] {
          for (const v1::CheckpointEvent& e : checkpoint_events(sweep_id)) {
            if (e.kind() == v1::CheckpointEvent::STORED &&
                e.checkpoint().phase() == v1::PHASE_DISCHARGE && e.checkpoint().time_s() > 0.1) {
              return true;
            }
          }
          return false;
        },
        kSanitizedBuild ? 120s : 60s);
  }

  // The exit times the server stored with the job's result (its discharge events), read from the
  // database once the server has stopped.
  std::vector<double> stored_exit_times(std::int64_t job_id) {
    server_->signal(SIGTERM);
    EXPECT_EQ(server_->wait_exit(10s), 0);
    server::sqlite::Database db((dir_ / "jobs.db").string());
    server::sqlite::Statement& row =
        db.prepare("SELECT discharge_events FROM results WHERE job_id = ?");
    row.bind(job_id);
    EXPECT_TRUE(row.step());
    v1::DischargeEvents events;
    events.ParseFromString(row.text(0));
    row.reset();
    return {events.exit_times_s().begin(), events.exit_times_s().end()};
  }

  // The scene's uninterrupted run on one thread, in this process.
  static std::vector<double> uninterrupted_exit_times(const v1::Scene& wire_scene) {
    const dem::SceneParseResult parsed = wire::parse_wire_scene(wire_scene);
    EXPECT_TRUE(parsed.scene.has_value());
    return dem::Simulation(*parsed.scene, {.threads = 1}).run().exit_times_s;
  }
};

TEST_F(Checkpoints, AWorkerKilledMidDischargeIsResumedToTheBitByTheNext) {
  start_server({"--lease-s", "2"});
  const std::vector<std::string> worker_flags = {"--checkpoint-interval-s", "0.3"};
  Process& first = start_worker(worker_flags);
  const auto submitted = submit(seed_sweep(1, scene()), "checkpoint-kill");
  ASSERT_TRUE(discharge_checkpoint_stored(submitted.sweep_id())) << first.log();
  first.signal(SIGKILL);
  ASSERT_EQ(first.wait_exit(5s), 128 + SIGKILL);
  EXPECT_THAT(first.log(), HasSubstr("checkpoint stored at discharge"));
  EXPECT_THAT(first.log(), Not(HasSubstr("not stored")));
  Process& second = start_worker(worker_flags);
  ASSERT_TRUE(finished_within(submitted.sweep_id(), kSanitizedBuild ? 180s : 60s)) << second.log();

  const auto all = results(submitted.sweep_id());
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].job().state(), v1::SUCCEEDED) << all[0].job().last_error();
  EXPECT_EQ(all[0].job().attempts(), 2);
  EXPECT_THAT(second.log(), HasSubstr("resuming from the checkpoint at discharge"));

  const auto events = checkpoint_events(submitted.sweep_id());
  const auto resumed = std::find_if(events.begin(), events.end(), [](const v1::CheckpointEvent& e) {
    return e.kind() == v1::CheckpointEvent::RESUMED;
  });
  ASSERT_NE(resumed, events.end());
  EXPECT_EQ(resumed->attempt(), 2);
  EXPECT_EQ(resumed->checkpoint().attempt(), 1);
  EXPECT_EQ(resumed->checkpoint().phase(), v1::PHASE_DISCHARGE);

  const std::vector<double> exits = stored_exit_times(all[0].job().job_id());
  ASSERT_GT(exits.size(), 100u);
  EXPECT_EQ(exits, uninterrupted_exit_times(scene()));
}

// SIGTERM with no grace (a cluster's preemption): the worker checkpoints the running job, stores
// it and hands the job back before it exits; the next worker resumes from that checkpoint, and a
// handed-back attempt does not count.
TEST_F(Checkpoints, AWorkerStoppedBySigtermHandsItsJobBackWithACheckpoint) {
  start_server({"--lease-s", "2"});
  Process& first = start_worker({"--checkpoint-interval-s", "0", "--grace-s", "0"});
  const auto submitted = submit(seed_sweep(1, scene()), "checkpoint-sigterm");
  ASSERT_TRUE(eventually(
      [&] {
        const auto job = job_at(*client_, submitted.sweep_id(), 0);
        return job && job->state() == v1::RUNNING && job->discharged_fraction() > 0.1;
      },
      kSanitizedBuild ? 120s : 60s));
  first.signal(SIGTERM);
  EXPECT_EQ(first.wait_exit(10s), 0) << first.log();
  EXPECT_THAT(first.log(), HasSubstr("checkpoint stored at discharge"));
  EXPECT_THAT(first.log(), HasSubstr("handed back"));
  Process& second = start_worker();
  ASSERT_TRUE(finished_within(submitted.sweep_id(), kSanitizedBuild ? 180s : 60s)) << second.log();
  const auto all = results(submitted.sweep_id());
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].job().state(), v1::SUCCEEDED) << all[0].job().last_error();
  EXPECT_EQ(all[0].job().attempts(), 1);
  const auto events = checkpoint_events(submitted.sweep_id());
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind(), v1::CheckpointEvent::STORED);
  EXPECT_EQ(events[1].kind(), v1::CheckpointEvent::RESUMED);
  EXPECT_EQ(stored_exit_times(all[0].job().job_id()), uninterrupted_exit_times(scene()));
}

// The solver version sits in the checkpoint's header (bytes 24 on: after the magic, the format,
// the byte order and the version's length). Rewritten there by hand, it is another solver's.
TEST_F(Checkpoints, ACheckpointOfAnotherSolverIsRefusedAndTheJobStartsAgain) {
  start_server({"--lease-s", "2"});
  Process& first = start_worker({"--checkpoint-interval-s", "0.3"});
  const auto submitted = submit(seed_sweep(1, scene()), "checkpoint-refused");
  ASSERT_TRUE(discharge_checkpoint_stored(submitted.sweep_id())) << first.log();
  first.signal(SIGKILL);
  ASSERT_EQ(first.wait_exit(5s), 128 + SIGKILL);
  server_->signal(SIGTERM);
  ASSERT_EQ(server_->wait_exit(10s), 0);
  {
    server::sqlite::Database db((dir_ / "jobs.db").string());
    db.execute(
        "UPDATE checkpoints SET state = CAST(substr(state, 1, 24) || X'39' || "
        "substr(state, 26) AS BLOB)");
  }
  start_server({"--lease-s", "2"});
  Process& second = start_worker({"--checkpoint-interval-s", "0"});
  ASSERT_TRUE(finished_within(submitted.sweep_id(), kSanitizedBuild ? 180s : 60s)) << second.log();
  const auto all = results(submitted.sweep_id());
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].job().state(), v1::SUCCEEDED) << all[0].job().last_error();

  const auto events = checkpoint_events(submitted.sweep_id());
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().kind(), v1::CheckpointEvent::REFUSED);
  EXPECT_THAT(events.back().refusal(), HasSubstr("written by solver"));
  EXPECT_THAT(second.log(), HasSubstr("starting at t = 0"));
  // Run from the start, the job's result is still the scene's.
  EXPECT_EQ(stored_exit_times(all[0].job().job_id()), uninterrupted_exit_times(scene()));
}

}  // namespace
}  // namespace service_test

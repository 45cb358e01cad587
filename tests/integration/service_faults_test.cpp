// Faults of the job service with real processes: the server killed mid-sweep, a worker that
// always crashes, cancellation, a watcher that reconnects, graceful shutdown of either side.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>

#include "service_support.hpp"
#include "sqlite.hpp"

namespace service_test {
namespace {

using ::testing::HasSubstr;

std::string integrity_check(const std::filesystem::path& db) {
  return server::sqlite::integrity_check_file(db.string());
}

// Each job of the sweep: succeeded, one terminal transition in the log, one result of its own.
void expect_each_job_succeeded_once(ServiceFixture& fixture, v1::HopperService::Stub& stub,
                                    std::int64_t sweep_id, std::size_t jobs) {
  const auto all = fixture.results(sweep_id);
  ASSERT_EQ(all.size(), jobs);
  const auto by_job = transitions_by_job(watch(stub, sweep_id, 0));
  for (const auto& r : all) {
    EXPECT_EQ(r.job().state(), v1::SUCCEEDED)
        << "job " << r.job().job_id() << ": " << r.job().last_error();
    EXPECT_TRUE(r.has_result());
    EXPECT_EQ(terminal_transitions(by_job.at(r.job().job_id())), 1) << "job " << r.job().job_id();
  }
}

class ServiceFaults : public ServiceFixture {};

TEST_F(ServiceFaults, ServerKilledRepeatedlyMidSweepLosesAndDuplicatesNothing) {
  start_server({"--lease-s", "3"});
  start_worker();
  start_worker();
  const auto submitted = submit(seed_sweep(8, slow_scene(300)), "kill-server");
  ASSERT_EQ(submitted.jobs(), 8);
  for (int kill = 0; kill < 3; ++kill) {
    std::this_thread::sleep_for(std::chrono::milliseconds(600 + 400 * kill));
    server_->signal(SIGKILL);
    ASSERT_EQ(server_->wait_exit(5s), 128 + SIGKILL);
    EXPECT_EQ(integrity_check(dir_ / "jobs.db"), "ok");
    start_server({"--lease-s", "3"});
  }
  ASSERT_TRUE(finished_within(submitted.sweep_id(), 120s)) << server_->log();
  expect_each_job_succeeded_once(*this, *client_, submitted.sweep_id(), 8);
  server_->signal(SIGTERM);
  EXPECT_EQ(server_->wait_exit(10s), 0);
  EXPECT_EQ(integrity_check(dir_ / "jobs.db"), "ok");
}

// A short lease and a server that is killed and back within a second, again and again: the
// worker's heartbeat must reach the restarted server before the lease runs out, so the job keeps
// its first lease. Before the worker's lease-holding calls waited for the channel to be ready,
// they failed fast while it reconnected and the lease expired (issue 20's outside probe). The job
// must outlast five restarts (about 12 s); the sanitized build's slower solver needs fewer
// particles for that, and with the Release build's 1500 it ran for two minutes.
TEST_F(ServiceFaults, ALiveWorkerKeepsItsShortLeaseWhileTheServerIsKilledAndRestarted) {
  const std::vector<std::string> short_lease = {"--lease-s", "3"};
  start_server(short_lease);
  Process& worker = start_worker();
  const int particles = kSanitizedBuild ? 500 : 1500;
  const auto submitted = submit(seed_sweep(1, slow_scene(particles)), "short-lease");
  ASSERT_TRUE(eventually(
      [&] {
        const auto job = job_at(*client_, submitted.sweep_id(), 0);
        return job && job->state() == v1::RUNNING;
      },
      30s));
  int kills = 0;
  for (; kills < 5; ++kills) {
    std::this_thread::sleep_for(1500ms);
    const auto job = job_at(*client_, submitted.sweep_id(), 0);
    if (!job || job->state() != v1::RUNNING) break;
    server_->signal(SIGKILL);
    ASSERT_EQ(server_->wait_exit(5s), 128 + SIGKILL);
    std::this_thread::sleep_for(500ms);
    start_server(short_lease);
  }
  EXPECT_GE(kills, 3) << "the job ended before the server was killed three times";
  ASSERT_TRUE(finished_within(submitted.sweep_id(), 120s)) << server_->log();
  const auto all = results(submitted.sweep_id());
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].job().state(), v1::SUCCEEDED) << all[0].job().last_error();
  EXPECT_EQ(all[0].job().attempts(), 1) << worker.log();
}

TEST_F(ServiceFaults, JobWhoseWorkerAlwaysCrashesEndsDeadWhileTheRestComplete) {
  start_server({"--lease-s", "1", "--max-attempts", "2"});
  Process* worker = &start_worker();
  const auto submitted = submit(seed_sweep(3, slow_scene()), "crashing");
  int killed_attempts = 0;
  ASSERT_TRUE(eventually(
      [&] {
        const auto job = job_at(*client_, submitted.sweep_id(), 0);
        if (!job) return false;
        if (job->state() == v1::RUNNING && job->attempts() > killed_attempts) {
          // The worker dies whenever it runs job 0; a fresh one takes its place.
          worker->signal(SIGKILL);
          worker->wait_exit(5s);
          killed_attempts = job->attempts();
          worker = &start_worker();
        }
        return job->state() == v1::DEAD;
      },
      90s));
  ASSERT_TRUE(finished_within(submitted.sweep_id(), 60s));
  const auto all = results(submitted.sweep_id());
  EXPECT_EQ(all[0].job().state(), v1::DEAD);
  EXPECT_EQ(all[0].job().attempts(), 2);
  EXPECT_THAT(all[0].job().last_error(), HasSubstr("expired"));
  EXPECT_FALSE(all[0].has_result());
  for (int i = 1; i < 3; ++i) EXPECT_EQ(all[i].job().state(), v1::SUCCEEDED);
}

TEST_F(ServiceFaults, CancelledSweepEndsQueuedJobsAtOnceAndRunningOnesWithinSeconds) {
  start_server({"--lease-s", "3"});
  Process& worker = start_worker();
  const auto submitted = submit(seed_sweep(3, slow_scene(800)), "cancel");
  ASSERT_TRUE(eventually(
      [&] {
        const auto job = job_at(*client_, submitted.sweep_id(), 0);
        return job && job->state() == v1::RUNNING;
      },
      30s));
  v1::CancelSweepRequest request;
  request.set_sweep_id(submitted.sweep_id());
  v1::Sweep after;
  ASSERT_TRUE(client_->CancelSweep(call().get(), request, &after).ok());
  EXPECT_EQ(count(after, v1::CANCELLED), 2);
  EXPECT_EQ(count(after, v1::RUNNING), 1);
  const auto cancelled_at = std::chrono::steady_clock::now();
  ASSERT_TRUE(finished_within(submitted.sweep_id(), 10s));
  EXPECT_LT(std::chrono::steady_clock::now() - cancelled_at, 5s);
  EXPECT_EQ(count(sweep(submitted.sweep_id()), v1::CANCELLED), 3);
  for (const auto& r : results(submitted.sweep_id())) EXPECT_FALSE(r.has_result());
  EXPECT_THAT(worker.log(), HasSubstr("cancellation requested"));
}

TEST_F(ServiceFaults, WatcherThatReconnectsWithItsCursorMissesNothingAndSeesNothingTwice) {
  start_server();
  start_worker();
  const auto submitted = submit(seed_sweep(4), "watch-resume");
  // First connection: a few events, then the watcher goes away.
  std::vector<v1::Event> seen;
  {
    auto context = call(kClientToken, 60s);
    v1::WatchSweepRequest request;
    request.set_sweep_id(submitted.sweep_id());
    auto reader = client_->WatchSweep(context.get(), request);
    v1::Event event;
    while (seen.size() < 6 && reader->Read(&event)) seen.push_back(event);
    context->TryCancel();
    reader->Finish();
  }
  ASSERT_EQ(seen.size(), 6u);
  const auto rest = watch(*client_, submitted.sweep_id(), seen.back().cursor());
  seen.insert(seen.end(), rest.begin(), rest.end());
  const auto whole = watch(*client_, submitted.sweep_id(), 0);
  ASSERT_EQ(seen.size(), whole.size());
  for (std::size_t i = 0; i < whole.size(); ++i) {
    EXPECT_EQ(seen[i].cursor(), whole[i].cursor());
    EXPECT_EQ(seen[i].SerializeAsString(), whole[i].SerializeAsString());
  }
}

TEST_F(ServiceFaults, ServerSigtermExitsCleanlyAndRunningJobsGoOnAfterRestart) {
  start_server();
  start_worker();
  const auto submitted = submit(seed_sweep(1, slow_scene(800)), "sigterm-server");
  ASSERT_TRUE(eventually(
      [&] {
        const auto job = job_at(*client_, submitted.sweep_id(), 0);
        return job && job->state() == v1::RUNNING;
      },
      30s));
  server_->signal(SIGTERM);
  EXPECT_EQ(server_->wait_exit(10s), 0) << server_->log();
  EXPECT_THAT(server_->log(), HasSubstr("shutting down"));
  start_server();
  ASSERT_TRUE(finished_within(submitted.sweep_id(), 60s));
  const auto all = results(submitted.sweep_id());
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].job().state(), v1::SUCCEEDED);
  EXPECT_EQ(all[0].job().attempts(), 1) << "the job should have kept its lease across the restart";
}

TEST_F(ServiceFaults, IdleWorkersKeepLeasingThroughAGracefulServerRestart) {
  start_server();
  // Idle workers polling every 0.1 s: some lease calls are in flight when the server stops.
  for (int i = 0; i < 3; ++i) start_worker();
  std::this_thread::sleep_for(1s);
  for (int restart = 0; restart < 3; ++restart) {
    server_->signal(SIGTERM);
    ASSERT_EQ(server_->wait_exit(10s), 0) << server_->log();
    start_server();
  }
  for (auto& worker : workers_) EXPECT_TRUE(worker->running()) << worker->log();
  const auto submitted = submit(seed_sweep(6), "after-restarts");
  ASSERT_TRUE(finished_within(submitted.sweep_id(), 60s)) << server_->log();
  for (const auto& r : results(submitted.sweep_id())) EXPECT_EQ(r.job().state(), v1::SUCCEEDED);
  for (auto& worker : workers_) EXPECT_TRUE(worker->running()) << worker->log();
}

TEST_F(ServiceFaults, ASecondServerOnABusyPortRefusesAndNamesTheHolder) {
  start_server();
  Process second({HOPPER_SERVER_BINARY, "--db", (dir_ / "other.db").string(), "--listen", address(),
                  "--tokens", (dir_ / "tokens").string()},
                 dir_ / "second.log");
  EXPECT_EQ(second.wait_exit(20s), 1) << second.log();
  EXPECT_THAT(second.log(),
              HasSubstr("port " + std::to_string(port_) + " is already in use by pid " +
                        std::to_string(server_->pid())));
  // The first server still holds the port and serves.
  EXPECT_EQ(sweep(submit(seed_sweep(1), "still-serving").sweep_id()).jobs(), 1);
}

TEST_F(ServiceFaults, AResultTooLargeForTheServerIsSentAtOnceWithoutItsDischargeEvents) {
  // 450 discharge events (7 kB) do not fit a 4 kB limit; the summary alone does.
  start_server({"--max-message-bytes", "4096"});
  Process& worker = start_worker();
  const auto submitted = submit(seed_sweep(1, slow_scene(500)), "too-large");
  ASSERT_TRUE(eventually([&] { return sweep(submitted.sweep_id()).finished(); }, 60s))
      << worker.log();
  const auto all = results(submitted.sweep_id());
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].job().state(), v1::SUCCEEDED) << all[0].job().last_error();
  EXPECT_EQ(all[0].job().attempts(), 1);
  EXPECT_THAT(worker.log(), HasSubstr("sending it without them"));
}

// Another process holds the database's write lock: the server's writes wait SQLite's busy
// timeout (5 s) and fail, and the health service says so until the lock is gone.
TEST_F(ServiceFaults, HealthIsNotServingWhileTheDatabaseIsBlockedAndServesAgainAfter) {
  start_server();
  ASSERT_EQ(health_status(channel_), 1);
  sqlite3* holder = nullptr;
  ASSERT_EQ(sqlite3_open((dir_ / "jobs.db").c_str(), &holder), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(holder, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  EXPECT_TRUE(eventually([&] { return health_status(channel_) == 2; }, 15s)) << server_->log();
  // `hopper health` tells a server that answers NOT_SERVING (3) from one that does not answer (1).
  const std::string probe = std::string(HOPPER_BINARY) + " health --server " + address() + " > " +
                            (dir_ / "health.out").string() + " 2>&1";
  const int status = std::system(probe.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 3) << slurp(dir_ / "health.out");
  EXPECT_EQ(slurp(dir_ / "health.out"), "NOT_SERVING\n");
  sqlite3_exec(holder, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(holder);
  EXPECT_TRUE(eventually([&] { return health_status(channel_) == 1; }, 15s)) << server_->log();
  EXPECT_THAT(server_->log(), HasSubstr("health: NOT_SERVING"));
  EXPECT_EQ(sweep(submit(seed_sweep(1), "after-the-lock").sweep_id()).jobs(), 1);
}

// A file system of its own: a 4 MiB tmpfs in user, mount and pid namespaces the test creates
// (nothing of the host's is mounted or filled). A filler file fills it while the server runs, and
// is removed when the test says so.
constexpr char kSmallDiskScript[] = R"sh(
disk="$1"; control="$2"; shift 2
mount -t tmpfs -o size=4m tmpfs "$disk" || exit 90
"$@" &
until [ -e "$control/fill" ]; do sleep 0.05; done
dd if=/dev/zero of="$disk/filler" bs=4k 2>/dev/null
touch "$control/filled"
until [ -e "$control/free" ]; do sleep 0.05; done
rm "$disk/filler"
wait
)sh";

TEST_F(ServiceFaults, AFullDiskTurnsHealthNotServingRefusesWritesAndRecoversWhenSpaceReturns) {
  const auto disk = dir_ / "disk";
  std::filesystem::create_directories(disk);
  const std::string probe =
      "/usr/bin/unshare -rmpf --kill-child /bin/sh -c 'mount -t tmpfs -o "
      "size=64k tmpfs \"$0\"' " +
      disk.string() + " >/dev/null 2>&1";
  if (std::system(probe.c_str()) != 0) {
    GTEST_SKIP() << "needs user, mount and pid namespaces (unshare -rmpf) and a tmpfs mount in "
                    "them for a small file system of its own; this machine refuses them";
  }
  start_server({"--min-free-disk-bytes", "262144"},
               {"/usr/bin/unshare", "-rmpf", "--kill-child", "/bin/sh", "-c", kSmallDiskScript,
                "sh", disk.string(), dir_.string()},
               disk / "jobs.db");
  ASSERT_EQ(health_status(channel_), 1);
  const auto before = submit(seed_sweep(3), "before-the-disk-fills");

  std::ofstream(dir_ / "fill").put('\n');
  ASSERT_TRUE(eventually([&] { return std::filesystem::exists(dir_ / "filled"); }, 20s));
  EXPECT_TRUE(eventually([&] { return health_status(channel_) == 2; }, 10s)) << server_->log();
  const v1::SweepSpec thousand = seed_sweep(1000);
  v1::SubmitSweepResponse response;
  const grpc::Status refused = try_submit(thousand, "while-the-disk-is-full", response);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << refused.error_message();
  EXPECT_THAT(refused.error_message(), HasSubstr("disk is full; nothing was stored"));
  EXPECT_THAT(server_->log(), HasSubstr("health: NOT_SERVING"));

  std::ofstream(dir_ / "free").put('\n');
  EXPECT_TRUE(eventually([&] { return health_status(channel_) == 1; }, 10s)) << server_->log();
  // The same request, once space returns: stored once, the earlier sweep untouched.
  const grpc::Status accepted = try_submit(thousand, "while-the-disk-is-full", response);
  EXPECT_TRUE(accepted.ok()) << accepted.error_message();
  EXPECT_EQ(response.jobs(), 1000);
  EXPECT_FALSE(response.already_submitted());
  EXPECT_EQ(sweep(before.sweep_id()).jobs(), 3);
  EXPECT_EQ(sweep(response.sweep_id()).jobs(), 1000);
}

// The database's folder read-only (a bind mount of it, made read-only in user and mount
// namespaces the test creates): the server refuses to start, naming the file and the reason,
// and leaves the store as it was; on a writable mount again, everything is there.
TEST_F(ServiceFaults, AReadOnlyDatabaseIsRefusedAtStartAndFoundWholeWhenWritableAgain) {
  const auto folder = dir_ / "store";
  std::filesystem::create_directories(folder);
  const auto database = folder / "jobs.db";
  const std::string read_only_mount =
      "mount --bind \"$0\" \"$0\" && mount -o remount,ro,bind \"$0\" && exec \"$@\"";
  const std::string probe = "/usr/bin/unshare -rm /bin/sh -c '" + read_only_mount + "' " +
                            folder.string() + " /bin/true >/dev/null 2>&1";
  if (std::system(probe.c_str()) != 0) {
    GTEST_SKIP() << "needs user and mount namespaces (unshare -rm) and a read-only bind mount in "
                    "them; this machine refuses them";
  }
  start_server({}, {}, database);
  const auto before = submit(seed_sweep(2), "before-read-only");
  server_->signal(SIGTERM);
  ASSERT_EQ(server_->wait_exit(10s), 0) << server_->log();
  const auto bytes_before = slurp(database);

  Process refused({"/usr/bin/unshare", "-rm", "/bin/sh", "-c", read_only_mount, folder.string(),
                   HOPPER_SERVER_BINARY, "--db", database.string(), "--listen", "127.0.0.1:0",
                   "--tokens", (dir_ / "tokens").string()},
                  dir_ / "read-only.log");
  EXPECT_EQ(refused.wait_exit(20s), 2) << refused.log();
  EXPECT_THAT(refused.log(), HasSubstr(database.string() + ": cannot write in " + folder.string() +
                                       " (Read-only file system)"));
  EXPECT_EQ(slurp(database), bytes_before);

  start_server({}, {}, database);
  EXPECT_EQ(sweep(before.sweep_id()).jobs(), 2);
  EXPECT_EQ(integrity_check(database), "ok");
}

TEST_F(ServiceFaults, WorkerSigtermHandsItsJobBackWithoutCountingTheAttempt) {
  start_server();
  Process& leaving = start_worker({"--grace-s", "0.2"});
  const auto submitted = submit(seed_sweep(1, slow_scene(800)), "sigterm-worker");
  ASSERT_TRUE(eventually(
      [&] {
        const auto job = job_at(*client_, submitted.sweep_id(), 0);
        return job && job->state() == v1::RUNNING;
      },
      30s));
  leaving.signal(SIGTERM);
  EXPECT_EQ(leaving.wait_exit(10s), 0) << leaving.log();
  const auto job = job_at(*client_, submitted.sweep_id(), 0);
  ASSERT_TRUE(job);
  EXPECT_EQ(job->state(), v1::QUEUED);
  EXPECT_EQ(job->attempts(), 0);
  start_worker();
  ASSERT_TRUE(finished_within(submitted.sweep_id(), 60s));
  EXPECT_EQ(results(submitted.sweep_id())[0].result().attempt(), 1);
}

}  // namespace
}  // namespace service_test

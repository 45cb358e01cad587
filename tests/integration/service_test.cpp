// The job service with real processes: hopper-server on a SQLite file in a temp dir, real
// hopper-worker processes, the test as the client. The promise under test: every accepted job ends
// in exactly one terminal state with exactly one result, whatever crashes.
#include <gmock/gmock.h>
#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>

#include <cmath>
#include <fstream>
#include <future>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "analysis/replicates.hpp"
#include "dem/version.hpp"
#include "service_support.hpp"
#include "wire/job_state.hpp"

namespace service_test {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

TEST_F(ServiceFixture, SweepOnTwoWorkersSucceedsWithOneResultPerJobStreamedInOrder) {
  start_server();
  start_worker();
  start_worker();
  const auto submitted = submit(seed_sweep(6), "two-workers");
  ASSERT_EQ(submitted.jobs(), 6);
  std::vector<v1::Event> events;
  grpc::Status status;
  std::thread watcher([&] { events = watch(*client_, submitted.sweep_id(), 0, &status); });
  watcher.join();  // the stream ends by itself when the sweep finishes
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_TRUE(sweep(submitted.sweep_id()).finished());

  const auto all = results(submitted.sweep_id());
  ASSERT_EQ(all.size(), 6u);
  for (const auto& r : all) {
    EXPECT_EQ(r.job().state(), v1::SUCCEEDED) << r.job().last_error();
    ASSERT_TRUE(r.has_result());
    EXPECT_EQ(r.result().summary().status(), v1::RUN_STATUS_COMPLETED);
    EXPECT_GT(r.result().summary().discharge_rate_kg_s(), 0);
    EXPECT_FALSE(r.result().summary().curve().empty());
    EXPECT_EQ(r.result().attempt(), 1);
    EXPECT_EQ(r.result().scene_hash(), r.job().scene_hash());
    // Provenance rides with every summary.
    EXPECT_EQ(r.result().summary().scene_hash(), r.job().scene_hash());
    EXPECT_EQ(r.result().summary().solver_version(), dem::solver_version());
    EXPECT_EQ(r.result().summary().source_revision(), dem::source_revision());
  }

  for (std::size_t i = 1; i < events.size(); ++i) {
    EXPECT_GT(events[i].cursor(), events[i - 1].cursor());
  }
  // Each job: created queued, leased, succeeded, in that order, its samples between the last two.
  const auto by_job = transitions_by_job(events);
  ASSERT_EQ(by_job.size(), 6u);
  for (const auto& [job, t] : by_job) {
    ASSERT_EQ(t.size(), 3u) << "job " << job;
    EXPECT_EQ(t[0].to(), v1::QUEUED);
    EXPECT_EQ(t[1].to(), v1::RUNNING);
    EXPECT_EQ(t[2].to(), v1::SUCCEEDED);
  }
  std::map<std::int64_t, int> phase;  // 0 before running, 1 running, 2 done
  int samples = 0;
  for (const v1::Event& e : events) {
    if (e.has_transition()) {
      phase[e.job_id()] =
          e.transition().to() == v1::RUNNING ? 1 : (e.transition().to() == v1::QUEUED ? 0 : 2);
    } else {
      ++samples;
      EXPECT_EQ(phase[e.job_id()], 1) << "a sample outside its job's run";
    }
  }
  EXPECT_GT(samples, 0);
}

TEST_F(ServiceFixture, EveryRefusalHasItsStatusAndNothingIsStored) {
  start_server({"--max-sweep-jobs", "10", "--max-particles", "1000"});
  v1::SubmitSweepRequest request;
  request.set_request_id("refusals");
  *request.mutable_sweep() = seed_sweep(2);
  v1::SubmitSweepResponse response;

  // Tokens: none, unknown, wrong role on either service.
  {
    grpc::ClientContext context;
    EXPECT_EQ(client_->SubmitSweep(&context, request, &response).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
  }
  EXPECT_EQ(client_->SubmitSweep(call("not-a-token-at-all").get(), request, &response).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(client_->SubmitSweep(call(kWorkerToken).get(), request, &response).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  {
    v1::LeaseJobRequest lease;
    lease.set_worker_id("w");
    lease.set_free_slots(1);
    v1::LeaseJobResponse granted;
    EXPECT_EQ(worker_stub_->LeaseJob(call(kClientToken).get(), lease, &granted).error_code(),
              grpc::StatusCode::PERMISSION_DENIED);
  }

  // A bad scene names the field.
  v1::SubmitSweepRequest bad = request;
  bad.mutable_sweep()->mutable_base()->mutable_hopper()->set_outlet_width_m(-1);
  grpc::Status status = client_->SubmitSweep(call().get(), bad, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("hopper.outlet_width_m"));

  // Limits name the limit.
  v1::SubmitSweepRequest large = request;
  *large.mutable_sweep() = seed_sweep(11);
  status = client_->SubmitSweep(call().get(), large, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("at most 10"));
  v1::SubmitSweepRequest heavy = request;
  heavy.mutable_sweep()->mutable_base()->mutable_particles()->set_count(1001);
  heavy.mutable_sweep()->mutable_base()->mutable_hopper()->set_bin_height_m(1);
  status = client_->SubmitSweep(call().get(), heavy, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("at most 1000"));

  // Unknown ids.
  v1::GetSweepRequest get;
  get.set_sweep_id(42);
  v1::Sweep found;
  EXPECT_EQ(client_->GetSweep(call().get(), get, &found).error_code(), grpc::StatusCode::NOT_FOUND);
  v1::CancelJobRequest cancel;
  cancel.set_job_id(42);
  v1::Job job;
  EXPECT_EQ(client_->CancelJob(call().get(), cancel, &job).error_code(),
            grpc::StatusCode::NOT_FOUND);
  get.set_sweep_id(0);
  EXPECT_EQ(client_->GetSweep(call().get(), get, &found).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  v1::GetFitRequest fit_request;
  fit_request.set_sweep_id(42);
  v1::SweepFit fit;
  EXPECT_EQ(client_->GetFit(call().get(), fit_request, &fit).error_code(),
            grpc::StatusCode::NOT_FOUND);
  fit_request.set_form("cubic");
  status = client_->GetFit(call().get(), fit_request, &fit);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("form: \"cubic\""));
  fit_request.set_form("best");
  fit_request.set_angle_threshold_fraction(0);
  status = client_->GetFit(call().get(), fit_request, &fit);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(),
              HasSubstr("angle_threshold_fraction: 0; allowed 0.001 to 10"));
  v1::GetJobEventsRequest events_request;
  events_request.set_job_id(42);
  v1::GetJobEventsResponse events;
  EXPECT_EQ(client_->GetJobEvents(call().get(), events_request, &events).error_code(),
            grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(client_->GetJobEvents(call(kWorkerToken).get(), events_request, &events).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  events_request.set_limit(5001);
  status = client_->GetJobEvents(call().get(), events_request, &events);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("limit: 5001; allowed 0 to 5000"));
  v1::GetResultsRequest page_request;
  page_request.set_sweep_id(42);
  page_request.set_offset(-1);
  v1::GetResultsResponse page;
  status = client_->GetResults(call().get(), page_request, &page);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("offset: -1"));

  // A worker's discharge events that do not pair with its summary name the field.
  v1::CompleteJobRequest complete;
  complete.mutable_lease()->set_job_id(1);
  complete.mutable_lease()->set_lease_id("lease");
  complete.mutable_summary()->set_status(v1::RUN_STATUS_COMPLETED);
  complete.mutable_summary()->set_end_reason(v1::END_REASON_MASS_FRACTION);
  complete.mutable_summary()->set_discharged_particles(2);
  complete.mutable_discharge_events()->add_exit_times_s(0.1);
  complete.mutable_discharge_events()->add_exit_masses_kg(0.001);
  v1::JobStateResponse completed;
  status = worker_stub_->CompleteJob(call(kWorkerToken).get(), complete, &completed);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(),
              HasSubstr("discharge_events: 1 events for 2 discharged particles"));
  complete.mutable_summary()->set_discharged_particles(1);
  complete.mutable_discharge_events()->set_exit_masses_kg(0, -1);
  status = worker_stub_->CompleteJob(call(kWorkerToken).get(), complete, &completed);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("discharge_events.exit_masses_kg[0]: -1 kg"));

  v1::ListSweepsRequest list;
  v1::ListSweepsResponse sweeps;
  ASSERT_TRUE(client_->ListSweeps(call().get(), list, &sweeps).ok());
  EXPECT_EQ(sweeps.sweeps_size(), 0) << "a refused submission stored something";
}

TEST_F(ServiceFixture, NonLoopbackListenWithoutTlsIsRefused) {
  Process server({HOPPER_SERVER_BINARY, "--db", (dir_ / "jobs.db").string(), "--listen",
                  "0.0.0.0:0", "--tokens", (dir_ / "tokens").string()},
                 dir_ / "server.log");
  EXPECT_EQ(server.wait_exit(10s), 2);
  EXPECT_THAT(server.log(), HasSubstr("without TLS"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "jobs.db"));
}

TEST_F(ServiceFixture, ResubmissionIsIdempotentAndReusesResultsUnlessForced) {
  start_server();
  start_worker();
  const auto first = submit(seed_sweep(2), "first");
  ASSERT_TRUE(finished_within(first.sweep_id(), 60s));

  const auto again = submit(seed_sweep(2), "first");
  EXPECT_TRUE(again.already_submitted());
  EXPECT_EQ(again.sweep_id(), first.sweep_id());
  v1::SubmitSweepRequest other;
  other.set_request_id("first");
  *other.mutable_sweep() = seed_sweep(3);
  v1::SubmitSweepResponse refused;
  EXPECT_EQ(client_->SubmitSweep(call().get(), other, &refused).error_code(),
            grpc::StatusCode::ALREADY_EXISTS);

  // An equal scene under another name and request id: the result is reused at once.
  v1::Scene renamed = tiny_scene();
  renamed.set_name("renamed");
  const auto cached = submit(seed_sweep(2, renamed), "second");
  EXPECT_EQ(cached.from_cache(), 2);
  EXPECT_TRUE(sweep(cached.sweep_id()).finished());
  const auto reused = results(cached.sweep_id());
  const auto original = results(first.sweep_id());
  ASSERT_EQ(reused.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_TRUE(reused[i].job().from_cache());
    EXPECT_EQ(reused[i].result().source_job_id(), original[i].job().job_id());
    EXPECT_EQ(reused[i].result().summary().discharge_rate_kg_s(),
              original[i].result().summary().discharge_rate_kg_s());
  }

  const auto forced = submit(seed_sweep(2), "third", /*force=*/true);
  EXPECT_EQ(forced.from_cache(), 0);
  ASSERT_TRUE(finished_within(forced.sweep_id(), 60s));
  for (const auto& r : results(forced.sweep_id())) {
    EXPECT_EQ(r.result().source_job_id(), r.job().job_id());
  }
}

// A window setting is a reading of its run: the real worker's run of the scene answers the
// scene with another steady window at submission, and the rate read from the stored run is the
// rate a run of that scene of its own gives, to the bit (the solver is deterministic).
TEST_F(ServiceFixture, AnotherSteadyWindowIsReadFromTheStoredRunAsARunWouldReadIt) {
  start_server();
  start_worker();
  const auto run = submit(seed_sweep(1), "run");
  ASSERT_TRUE(finished_within(run.sweep_id(), 60s));

  v1::Scene late_window = tiny_scene();
  late_window.mutable_discharge()->set_steady_window_start(0.4);
  late_window.mutable_discharge()->set_steady_window_end(0.6);
  const auto read = submit(seed_sweep(1, late_window), "read");
  EXPECT_EQ(read.from_cache(), 1);
  EXPECT_TRUE(sweep(read.sweep_id()).finished());
  const auto forced = submit(seed_sweep(1, late_window), "forced", /*force=*/true);
  EXPECT_EQ(forced.from_cache(), 0);
  ASSERT_TRUE(finished_within(forced.sweep_id(), 60s));

  const auto original = results(run.sweep_id());
  const auto reading = results(read.sweep_id());
  const auto own_run = results(forced.sweep_id());
  ASSERT_EQ(reading.size(), 1u);
  ASSERT_EQ(own_run.size(), 1u);
  EXPECT_EQ(reading[0].result().source_job_id(), original[0].job().job_id());
  EXPECT_EQ(own_run[0].result().source_job_id(), own_run[0].job().job_id());
  const v1::RunSummary& read_summary = reading[0].result().summary();
  const v1::RunSummary& run_summary = own_run[0].result().summary();
  ASSERT_TRUE(read_summary.has_discharge_rate_kg_s());
  ASSERT_TRUE(run_summary.has_discharge_rate_kg_s());
  EXPECT_EQ(read_summary.discharge_rate_kg_s(), run_summary.discharge_rate_kg_s());
  EXPECT_EQ(read_summary.discharge_rate_standard_error_kg_s(),
            run_summary.discharge_rate_standard_error_kg_s());
  EXPECT_EQ(read_summary.discharged_particles(), run_summary.discharged_particles());
  // The windows read different parts of one discharge, so they need not agree.
  EXPECT_NE(read_summary.discharge_rate_kg_s(),
            original[0].result().summary().discharge_rate_kg_s());
}

TEST_F(ServiceFixture, DivergingSceneFailsAtOnceWithoutRetry) {
  start_server();
  start_worker();
  v1::Scene diverging = tiny_scene();
  // The settling bed's ordinary overlaps (about 0.1% of d) exceed this threshold.
  diverging.mutable_numerics()->set_max_overlap_fraction(1e-4);
  const auto submitted = submit(seed_sweep(1, diverging), "diverging");
  ASSERT_TRUE(finished_within(submitted.sweep_id(), 60s));
  const auto r = results(submitted.sweep_id());
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].job().state(), v1::FAILED);
  EXPECT_EQ(r[0].job().attempts(), 1);
  EXPECT_THAT(r[0].job().last_error(), HasSubstr("overlap"));
  EXPECT_FALSE(r[0].has_result());
}

TEST_F(ServiceFixture, KilledWorkersJobIsLeasedAgainAndFinishesOnce) {
  start_server({"--lease-s", "1.5"});
  Process& doomed = start_worker();
  const auto submitted = submit(seed_sweep(1, slow_scene()), "kill-worker");
  ASSERT_TRUE(eventually(
      [&] {
        auto job = job_at(*client_, submitted.sweep_id(), 0);
        return job && job->state() == v1::RUNNING;
      },
      30s));
  doomed.signal(SIGKILL);
  EXPECT_EQ(doomed.wait_exit(5s), 128 + SIGKILL);
  start_worker();
  ASSERT_TRUE(finished_within(submitted.sweep_id(), 60s));
  const auto r = results(submitted.sweep_id());
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].job().state(), v1::SUCCEEDED);
  EXPECT_EQ(r[0].job().attempts(), 2);
  EXPECT_EQ(r[0].result().attempt(), 2);
  const auto t = transitions_by_job(watch(*client_, submitted.sweep_id(), 0))[r[0].job().job_id()];
  EXPECT_EQ(terminal_transitions(t), 1);
}

TEST_F(ServiceFixture, StoppedWorkersLateReportIsRefusedAndTheCurrentResultKept) {
  start_server({"--lease-s", "1"});
  Process& frozen = start_worker();
  const auto submitted = submit(seed_sweep(1, slow_scene()), "sigstop");
  ASSERT_TRUE(eventually(
      [&] {
        auto job = job_at(*client_, submitted.sweep_id(), 0);
        return job && job->state() == v1::RUNNING;
      },
      30s));
  frozen.signal(SIGSTOP);
  start_worker();
  ASSERT_TRUE(finished_within(submitted.sweep_id(), 60s));
  const auto before = results(submitted.sweep_id());
  ASSERT_EQ(before.size(), 1u);
  ASSERT_EQ(before[0].result().attempt(), 2);
  frozen.signal(SIGCONT);
  // The thawed worker's next heartbeat or report presents the stale lease: refused. 90 s: once,
  // under ASan with another heavy test beside it, 30 s were not enough (the worker had been
  // stopped between its lease call and its first log line; see the closing note of that stop).
  ASSERT_TRUE(eventually(
      [&] { return frozen.log().find("not the current lease") != std::string::npos; }, 90s))
      << frozen.log();
  const auto after = results(submitted.sweep_id());
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].result().attempt(), 2);
  EXPECT_EQ(after[0].result().finished_at(), before[0].result().finished_at());
  EXPECT_EQ(after[0].result().summary().SerializeAsString(),
            before[0].result().summary().SerializeAsString());
}

TEST_F(ServiceFixture, HealthServiceAnswersServingWithoutAToken) {
  start_server();
  EXPECT_EQ(health_status(channel_), 1);
  // By service name too (it was NOT_FOUND); an unknown name stays NOT_FOUND.
  EXPECT_EQ(health_status(channel_, "hopper.v1.HopperService"), 1);
  EXPECT_EQ(health_status(channel_, "hopper.v1.WorkerService"), 1);
  EXPECT_EQ(health_status(channel_, "hopper.v1.NoSuchService"), -1);
}

// `hopper health` is a probe for scripts and containers: exit 0 only while the server serves.
TEST_F(ServiceFixture, HealthCommandExitsZeroOnlyWhileTheServerServes) {
  start_server();
  const CliOutcome serving = hopper_cli(dir_, "health --server " + address());
  EXPECT_EQ(serving.exit_code, 0) << serving.err;
  EXPECT_EQ(serving.out, "SERVING\n");
  const CliOutcome by_name =
      hopper_cli(dir_, "health --service hopper.v1.HopperService --server " + address());
  EXPECT_EQ(by_name.exit_code, 0) << by_name.err;
  const CliOutcome unknown =
      hopper_cli(dir_, "health --service hopper.v1.NoSuchService --server " + address());
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_THAT(unknown.err, HasSubstr("gRPC status 5"));  // NOT_FOUND
  server_->signal(SIGTERM);
  ASSERT_EQ(server_->wait_exit(10s), 0);
  const CliOutcome gone = hopper_cli(dir_, "health --server " + address());
  EXPECT_EQ(gone.exit_code, 1);
  EXPECT_THAT(gone.err, HasSubstr("error: health"));
}

// tiny_scene() as a scene file, for the CLI.
void write_tiny_scene_file(const std::filesystem::path& path) {
  std::ofstream(path)
      << "name: tiny\nparticles: {count: 120, diameter_m: 0.002, density_kg_m3: 2500}\n"
         "material: {youngs_modulus_pa: 5e7}\n"
         "hopper: {bin_width_m: 0.02, bin_height_m: 0.06, outlet_width_m: 0.01, "
         "half_angle_deg: 90, thickness_m: 0.005}\n"
         "fill: {max_settle_time_s: 0.5}\ndischarge: {end_mass_fraction: 0.6}\n";
}

// A point's judgement, checked against the runs themselves: its ended seeds are seeds 1..n, the
// rest skipped; its interval is the one the rule computes from the rates of its completed runs.
void expect_points_judged_from_their_runs(const v1::GetResultsResponse& response,
                                          const v1::Replicates& asked) {
  ASSERT_FALSE(response.replicate_points().empty());
  for (const v1::ReplicatePoint& point : response.replicate_points()) {
    std::vector<double> rates;
    int ended = 0, skipped = 0, highest_ended_seed = 0;
    for (const v1::JobResult& r : response.results()) {
      bool same_point = true;
      int seed = 0;
      for (const auto& p : r.job().parameters()) {
        if (p.key() == "seed") {
          seed = static_cast<int>(p.value());
        } else {
          for (const auto& q : point.parameters()) {
            if (q.key() == p.key() && q.value() != p.value()) same_point = false;
          }
        }
      }
      if (!same_point) continue;
      if (r.job().state() == v1::SKIPPED) {
        ++skipped;
        EXPECT_GT(seed, highest_ended_seed) << "a skipped seed below a run one";
        continue;
      }
      EXPECT_TRUE(wire::is_terminal(r.job().state())) << r.job().ShortDebugString();
      ++ended;
      highest_ended_seed = std::max(highest_ended_seed, seed);
      const v1::RunSummary& summary = r.result().summary();
      if (summary.status() == v1::RUN_STATUS_COMPLETED && summary.has_discharge_rate_kg_s()) {
        rates.push_back(summary.discharge_rate_kg_s());
      }
    }
    EXPECT_EQ(point.seeds_ended(), ended);
    EXPECT_EQ(highest_ended_seed, ended);
    EXPECT_EQ(ended + skipped, asked.max_seeds());
    EXPECT_EQ(point.rates(), static_cast<int>(rates.size()));
    const analysis::ReplicateReview review = analysis::review_replicates(
        rates, ended, {asked.until_relative_ci95(), asked.min_seeds(), asked.max_seeds()});
    EXPECT_EQ(point.outcome(), review.outcome == analysis::ReplicateOutcome::reached
                                   ? v1::REACHED
                                   : v1::MAX_REACHED);
    ASSERT_EQ(point.has_relative_ci95(), review.relative_half_width.has_value());
    if (review.relative_half_width) {
      EXPECT_DOUBLE_EQ(point.relative_ci95(), *review.relative_half_width);
    }
    if (point.outcome() == v1::REACHED) {
      EXPECT_LE(point.relative_ci95(), asked.until_relative_ci95());
      EXPECT_GE(ended, asked.min_seeds());
    }
  }
}

// Replicates by precision with real processes. A target no run can meet makes each point run its
// maximum of seeds, through a server killed mid-sweep; a loose one stops each point as soon as
// it is met, taking the seeds the first sweep ran from its results. `watch` and `results` say
// which happened.
TEST_F(ServiceFixture, ReplicatesByPrecisionJudgeEveryPointAndSurviveAServerKill) {
  start_server();
  start_worker();
  write_tiny_scene_file(dir_ / "base.yaml");
  const std::string connection =
      " --server " + address() + " --token-file " + (dir_ / "client.token").string();
  std::ofstream(dir_ / "strict.sweep.yaml")
      << "name: strict\nscene: base.yaml\nseeds: {until_relative_ci: 0.000001, min: 2, max: 3}\n"
         "axes:\n  hopper.outlet_width_m: [0.01, 0.012]\n";
  const CliOutcome submitted =
      hopper_cli(dir_, "submit --json " + (dir_ / "strict.sweep.yaml").string() + connection);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const auto reply = nlohmann::json::parse(submitted.out);
  EXPECT_EQ(reply["jobs"], 6);
  const std::int64_t strict = reply["sweep_id"].get<std::int64_t>();
  ASSERT_TRUE(eventually([&] { return count(sweep(strict), v1::SUCCEEDED) >= 1; }, 60s));
  server_->signal(SIGKILL);
  ASSERT_EQ(server_->wait_exit(5s), 128 + SIGKILL);
  start_server();

  const CliOutcome watched = hopper_cli(dir_, "watch " + std::to_string(strict) + connection);
  EXPECT_EQ(watched.exit_code, 0) << watched.err;
  EXPECT_THAT(watched.out, HasSubstr("point [hopper.outlet_width_m=0.01]: 2 seeds ended"));
  EXPECT_THAT(watched.out,
              HasSubstr("hopper.outlet_width_m=0.01]: held -> queued: needed: 2 seeds ended"));
  EXPECT_THAT(watched.out, HasSubstr("the maximum of seeds ended short of the target"));
  EXPECT_THAT(watched.out, HasSubstr("finished: 6 succeeded; points: 2 max_reached"));
  v1::GetResultsRequest request;
  request.set_sweep_id(strict);
  v1::GetResultsResponse strict_results;
  ASSERT_TRUE(client_->GetResults(call().get(), request, &strict_results).ok());
  v1::Replicates asked;
  asked.set_until_relative_ci95(0.000001);
  asked.set_min_seeds(2);
  asked.set_max_seeds(3);
  expect_points_judged_from_their_runs(strict_results, asked);
  for (const auto& point : strict_results.replicate_points()) {
    EXPECT_EQ(point.outcome(), v1::MAX_REACHED);
  }
  const CliOutcome json =
      hopper_cli(dir_, "results --format json " + std::to_string(strict) + connection);
  ASSERT_EQ(json.exit_code, 0) << json.err;
  for (const auto& row : nlohmann::json::parse(json.out)) {
    EXPECT_EQ(row["replicates"], "max_reached");
    EXPECT_TRUE(row["replicates_relative_ci95"].is_number());
  }
  const CliOutcome table = hopper_cli(dir_, "results " + std::to_string(strict) + connection);
  EXPECT_THAT(table.out,
              HasSubstr("replicates by precision:\n  point 0 [hopper.outlet_width_m=0.01]: "
                        "max_reached, 3 seeds ended"));

  std::ofstream(dir_ / "loose.sweep.yaml")
      << "name: loose\nscene: base.yaml\nseeds: {until_relative_ci: 0.5, min: 2, max: 6}\n"
         "axes:\n  hopper.outlet_width_m: [0.01, 0.012]\n";
  const CliOutcome again =
      hopper_cli(dir_, "submit --json " + (dir_ / "loose.sweep.yaml").string() + connection);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto again_reply = nlohmann::json::parse(again.out);
  EXPECT_EQ(again_reply["jobs"], 12);
  EXPECT_EQ(again_reply["from_cache"], 4);  // seeds 1 and 2 of both points
  const std::int64_t loose = again_reply["sweep_id"].get<std::int64_t>();
  ASSERT_TRUE(finished_within(loose, 120s)) << server_->log();
  request.set_sweep_id(loose);
  v1::GetResultsResponse loose_results;
  ASSERT_TRUE(client_->GetResults(call().get(), request, &loose_results).ok());
  asked.set_until_relative_ci95(0.5);
  asked.set_max_seeds(6);
  expect_points_judged_from_their_runs(loose_results, asked);
}

// The connection may be given before the command's name or after it, or by the environment; an
// unreachable address in the weaker place shows which one won.
TEST_F(ServiceFixture, CliConnectionFlagsBeforeTheCommandAfterItAndFromTheEnvironment) {
  start_server();
  const std::string token = (dir_ / "client.token").string();
  const std::string unreachable = "127.0.0.1:1";
  const std::string good = " --server " + address() + " --token-file " + token;
  EXPECT_EQ(hopper_cli(dir_, good.substr(1) + " sweeps").exit_code, 0) << "before the name";
  EXPECT_EQ(hopper_cli(dir_, "--server " + unreachable + " sweeps" + good).exit_code, 0)
      << "after the name beats before it";
  EXPECT_EQ(hopper_cli(dir_, good.substr(1) + " sweeps", "HOPPER_SERVER=" + unreachable).exit_code,
            0)
      << "a flag beats the environment";
  EXPECT_EQ(hopper_cli(dir_, "sweeps", "HOPPER_SERVER=" + address() + " HOPPER_TOKEN_FILE=" + token)
                .exit_code,
            0)
      << "the environment alone";
  const CliOutcome refused =
      hopper_cli(dir_, "--server " + unreachable + " sweeps --token-file " + token);
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_THAT(refused.err, HasSubstr("127.0.0.1:1"));
}

TEST_F(ServiceFixture, CliSubmitsWatchesAndFetchesResultsOverTheWire) {
  start_server();
  start_worker();
  write_tiny_scene_file(dir_ / "base.yaml");
  std::ofstream(dir_ / "s.sweep.yaml")
      << "name: cli\nscene: base.yaml\naxes:\n"
         "  hopper.outlet_width_m: [0.008, 0.01, 0.012]\n  seed: [1, 2]\n";
  const std::string connection =
      " --server " + address() + " --token-file " + (dir_ / "client.token").string();

  const CliOutcome submitted =
      hopper_cli(dir_, "submit --json " + (dir_ / "s.sweep.yaml").string() + connection);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const auto reply = nlohmann::json::parse(submitted.out);
  EXPECT_EQ(reply["jobs"], 6);
  const std::string id = std::to_string(reply["sweep_id"].get<std::int64_t>());

  const CliOutcome watched = hopper_cli(dir_, "watch " + id + connection);
  EXPECT_EQ(watched.exit_code, 0) << watched.err;
  EXPECT_THAT(watched.out, HasSubstr("finished: 6 succeeded"));
  EXPECT_THAT(watched.out,
              HasSubstr("[hopper.outlet_width_m=0.008, seed=2]: running -> succeeded"));
  EXPECT_THAT(watched.out, HasSubstr("seed=2]: submitted -> queued"));
  EXPECT_THAT(watched.out, Not(HasSubstr("unspecified")));

  const CliOutcome csv = hopper_cli(dir_, "results " + id + " --format csv" + connection);
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  std::istringstream lines(csv.out);
  std::string line;
  std::getline(lines, line);
  EXPECT_THAT(
      line, HasSubstr("job_id,index,hopper.outlet_width_m,seed,state,status,discharge_rate_kg_s"));
  EXPECT_THAT(line, HasSubstr(",attempts,from_cache,scene_hash"));
  // The CSV and the JSON carry the same numbers, digit for digit.
  const CliOutcome json = hopper_cli(dir_, "results " + id + " --format json" + connection);
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const auto json_rows = nlohmann::json::parse(json.out);
  ASSERT_EQ(json_rows.size(), 6u);
  int rows = 0;
  while (std::getline(lines, line)) {
    EXPECT_THAT(line, HasSubstr(",succeeded,completed,"));
    std::vector<std::string> cells;
    std::istringstream cell_stream(line);
    for (std::string cell; std::getline(cell_stream, cell, ',');) cells.push_back(cell);
    ASSERT_GE(cells.size(), 7u);
    const auto& row = json_rows[static_cast<std::size_t>(rows)];
    EXPECT_EQ(std::stoll(cells[0]), row["job_id"].get<std::int64_t>());
    EXPECT_EQ(std::stod(cells[2]), row["hopper.outlet_width_m"].get<double>());
    EXPECT_EQ(std::stod(cells[6]), row["discharge_rate_kg_s"].get<double>());
    // The tiny scene ends at 60% discharged: its mass fraction crossed it at the run's end.
    EXPECT_GE(row["discharged_fraction"].get<double>(), 0.6);
    EXPECT_LT(row["discharged_fraction"].get<double>(), 0.7);
    // A seed is a whole number in both, not 1.0.
    EXPECT_THAT(cells[3], ::testing::MatchesRegex("[0-9]+"));
    EXPECT_TRUE(row["seed"].is_number_integer()) << row["seed"];
    ++rows;
  }
  EXPECT_EQ(rows, 6);

  // The fit sees one dry outlet series of three widths, two replicates each.
  const CliOutcome fitted = hopper_cli(dir_, "fit --json " + id + connection);
  ASSERT_EQ(fitted.exit_code, 0) << fitted.err;
  const auto fit = nlohmann::json::parse(fitted.out);
  EXPECT_EQ(fit["runs"], 6);
  ASSERT_EQ(fit["beverloo"].size(), 1u);
  EXPECT_EQ(fit["beverloo"][0]["bond_number"], 0.0);
  ASSERT_EQ(fit["beverloo"][0]["points"].size(), 3u);
  for (const auto& point : fit["beverloo"][0]["points"]) EXPECT_EQ(point["replicates"], 2);
  EXPECT_EQ(fit["jammed_runs"], 0);
  EXPECT_EQ(fit["jammed_included"], false);
  // The tiny scene reports no bulk density, so the 3/2 fit is refused, and with it the free
  // exponent, which starts from it: each says so.
  EXPECT_THAT(fit["beverloo"][0]["free_exponent_error"].get<std::string>(),
              HasSubstr("it starts from the 3/2 fit"));
  const CliOutcome fitted_text = hopper_cli(dir_, "fit --include-jammed " + id + connection);
  ASSERT_EQ(fitted_text.exit_code, 0) << fitted_text.err;
  EXPECT_THAT(fitted_text.out, HasSubstr("exponent free: free-exponent Beverloo fit refused"));

  // Figures: M(t) with one line per run; the rate against the outlet width with one marker per
  // width (three) plus the legend's.
  const CliOutcome plotted =
      hopper_cli(dir_, "plot " + id + " --out " + (dir_ / "plots").string() + connection);
  ASSERT_EQ(plotted.exit_code, 0) << plotted.err;
  const std::string curves = slurp(dir_ / "plots" / "discharge-curves.svg");
  auto occurrences = [](const std::string& text, const std::string& what) {
    int n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_GE(occurrences(curves, "<polyline"), 6);
  EXPECT_THAT(curves, HasSubstr("discharged mass M (kg)"));
  const std::string rates = slurp(dir_ / "plots" / "rate-vs-outlet-width.svg");
  EXPECT_THAT(rates, HasSubstr("outlet width W_o (m)"));
  EXPECT_GE(occurrences(rates, "<circle"), 3);
  // Each figure's data beside it: the header and one row per run's M(t) sample or width.
  const std::string rate_rows = slurp(dir_ / "plots" / "rate-vs-outlet-width.csv");
  EXPECT_THAT(rate_rows, ::testing::StartsWith("series,\"outlet width W_o (m)\","));
  EXPECT_GE(occurrences(rate_rows, "\n"), 4);
  EXPECT_THAT(plotted.out, HasSubstr("its data in rate-vs-outlet-width.csv"));

  // Refusals: an invalid sweep never reaches the server; a wrong token is the server's refusal.
  std::ofstream(dir_ / "bad.sweep.yaml")
      << "scene: base.yaml\naxes:\n  hopper.outlet_width_m: [0.001]\n";
  const CliOutcome invalid =
      hopper_cli(dir_, "submit " + (dir_ / "bad.sweep.yaml").string() + connection);
  EXPECT_EQ(invalid.exit_code, 2);
  EXPECT_THAT(invalid.err, HasSubstr("hopper.outlet_width_m"));
  const CliOutcome denied =
      hopper_cli(dir_, "results " + id + " --server " + address() + " --token-file " +
                           (dir_ / "worker.token").string());
  EXPECT_EQ(denied.exit_code, 1);
  EXPECT_THAT(denied.err, HasSubstr("worker token"));
}

// Periodic against walled thickness as one study: the enumerated knob goes over the wire as a
// number and comes back by name in the plan, the report and the results. Neither boundary is the
// more accurate, so the report measures the walls from the scene's own periodic slab.
TEST_F(ServiceFixture, WallsAgainstPeriodicIsOneStudyReportedByName) {
  start_server();
  start_worker();
  write_tiny_scene_file(dir_ / "base.yaml");
  const std::string connection =
      " --server " + address() + " --token-file " + (dir_ / "client.token").string();
  const CliOutcome submitted =
      hopper_cli(dir_, "tradeoff " + (dir_ / "base.yaml").string() +
                           " --vary hopper.thickness_boundary=walls --seeds 1 --json" + connection);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  EXPECT_THAT(submitted.out, HasSubstr("1: thickness_boundary=walls\n"));
  const auto reply = nlohmann::json::parse(submitted.out.substr(submitted.out.rfind('{')));
  EXPECT_EQ(reply["jobs"], 2);
  const std::string id = std::to_string(reply["sweep_id"].get<std::int64_t>());
  ASSERT_EQ(hopper_cli(dir_, "watch " + id + connection).exit_code, 0);

  const CliOutcome reported = hopper_cli(dir_, "tradeoff-report " + id + " --json" + connection);
  ASSERT_EQ(reported.exit_code, 0) << reported.err;
  const auto report = nlohmann::json::parse(reported.out);
  ASSERT_EQ(report["settings"].size(), 2u);
  EXPECT_EQ(report["settings"][0]["setting"]["hopper.thickness_boundary"], "periodic");
  EXPECT_EQ(report["settings"][1]["setting"]["hopper.thickness_boundary"], "walls");
  EXPECT_EQ(report["reference"], 0);
  EXPECT_EQ(report["rate_unit"], "kg/s");
  const CliOutcome csv = hopper_cli(dir_, "results " + id + " --format csv" + connection);
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  EXPECT_THAT(csv.out, HasSubstr(",hopper.thickness_boundary,"));
  EXPECT_THAT(csv.out, HasSubstr(",walls,"));
  EXPECT_THAT(csv.out, HasSubstr(",periodic,"));
}

// hopper tradeoff plans and submits a study, the worker runs it, hopper tradeoff-report reads it
// back: three settings of the time-step fraction (the scene's 0.2, then 0.4, and 0.1 as the most
// accurate), two seeds each.
TEST_F(ServiceFixture, TradeoffStudyIsSubmittedRunAndReported) {
  start_server();
  start_worker();
  write_tiny_scene_file(dir_ / "base.yaml");
  const std::string connection =
      " --server " + address() + " --token-file " + (dir_ / "client.token").string();
  const CliOutcome planned =
      hopper_cli(dir_, "tradeoff " + (dir_ / "base.yaml").string() +
                           " --vary numerics.time_step_fraction=0.1,0.4 --seeds 2 --dry-run");
  ASSERT_EQ(planned.exit_code, 0) << planned.err;
  EXPECT_THAT(planned.out, HasSubstr("3 settings x 2 seeds (1 to 2) = 6 jobs"));
  EXPECT_THAT(planned.out, HasSubstr("2: time_step_fraction=0.1  (most accurate)"));

  const CliOutcome submitted = hopper_cli(
      dir_, "tradeoff " + (dir_ / "base.yaml").string() +
                " --vary numerics.time_step_fraction=0.1,0.4 --seeds 2 --json" + connection);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string last_line = submitted.out.substr(submitted.out.rfind('{'));
  const auto reply = nlohmann::json::parse(last_line);
  EXPECT_EQ(reply["jobs"], 6);
  const std::string id = std::to_string(reply["sweep_id"].get<std::int64_t>());
  ASSERT_EQ(hopper_cli(dir_, "watch " + id + connection).exit_code, 0);

  // With --plot the figure is written too, and stdout stays the JSON alone.
  const std::filesystem::path figure = dir_ / "plots" / "tradeoff.svg";
  const CliOutcome reported =
      hopper_cli(dir_, "tradeoff-report " + id + " --json --tolerance 1 --plot " + figure.string() +
                           connection);
  ASSERT_EQ(reported.exit_code, 0) << reported.err;
  const auto report = nlohmann::json::parse(reported.out);
  EXPECT_THAT(reported.err, HasSubstr("wrote " + figure.string()));
  std::ifstream svg_file(figure);
  const std::string svg((std::istreambuf_iterator<char>(svg_file)),
                        std::istreambuf_iterator<char>());
  EXPECT_THAT(svg, HasSubstr("</svg>"));
  std::size_t labels = 0;
  for (std::size_t at = svg.find("class=\"point-label\""); at != std::string::npos;
       at = svg.find("class=\"point-label\"", at + 1)) {
    ++labels;
  }
  EXPECT_EQ(labels, 3u);  // one per setting
  ASSERT_EQ(report["settings"].size(), 3u);
  std::vector<double> fractions;
  for (const auto& s : report["settings"]) {
    EXPECT_EQ(s["replicates"], 2);
    EXPECT_GT(s["rate"].get<double>(), 0);
    EXPECT_FALSE(s["rate_ci95_half_width"].is_null());
    fractions.push_back(s["setting"]["numerics.time_step_fraction"].get<double>());
  }
  EXPECT_EQ(fractions, (std::vector<double>{0.2, 0.4, 0.1}));
  // The smallest step runs four times the steps of the largest: it is the costliest, hence the
  // reference, and the largest the cheapest, hence recommended when any deviation is tolerated.
  EXPECT_EQ(report["reference"], 2);
  EXPECT_EQ(report["settings"][2]["deviation"], 0.0);
  EXPECT_EQ(report["recommended"], 1);
  EXPECT_TRUE(report["settings"][1]["pareto"].get<bool>());
  EXPECT_TRUE(report["settings"][2]["pareto"].get<bool>());

  const CliOutcome table = hopper_cli(dir_, "tradeoff-report " + id + connection);
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_THAT(table.out, HasSubstr("[reference]"));
  EXPECT_THAT(table.out, HasSubstr("Recommended (the cheapest within 2% of the reference)"));
}

TEST_F(ServiceFixture, CancelJobFromTheCliCancelsOneQueuedJob) {
  start_server();  // no worker: the jobs stay queued
  const auto submitted = submit(seed_sweep(2), "cancel-one");
  const auto job = job_at(*client_, submitted.sweep_id(), 0);
  ASSERT_TRUE(job.has_value());
  const std::string connection =
      " --server " + address() + " --token-file " + (dir_ / "client.token").string();
  const CliOutcome cancelled =
      hopper_cli(dir_, "cancel-job " + std::to_string(job->job_id()) + connection);
  EXPECT_EQ(cancelled.exit_code, 0) << cancelled.err;
  EXPECT_THAT(cancelled.out, HasSubstr("job " + std::to_string(job->job_id()) + " (sweep " +
                                       std::to_string(submitted.sweep_id()) + "): cancelled"));
  EXPECT_EQ(job_at(*client_, submitted.sweep_id(), 0)->state(), v1::CANCELLED);
  EXPECT_EQ(job_at(*client_, submitted.sweep_id(), 1)->state(), v1::QUEUED);
  const CliOutcome unknown = hopper_cli(dir_, "cancel-job 999999" + connection);
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_THAT(unknown.err, HasSubstr("cancel-job"));
}

// `hopper export` writes what a sweep found as files, and a job's resolved scene reproduces the
// job: `hopper run` on it gives the worker's rate to the bit, under the same scene hash.
TEST_F(ServiceFixture, ExportWritesEachJobsFilesAndItsSceneReproducesTheJobToTheBit) {
  start_server();
  start_worker();
  write_tiny_scene_file(dir_ / "base.yaml");
  std::ofstream(dir_ / "e.sweep.yaml")
      << "name: export\nscene: base.yaml\naxes:\n  hopper.outlet_width_m: [0.008, 0.01]\n";
  const std::string connection =
      " --server " + address() + " --token-file " + (dir_ / "client.token").string();
  const CliOutcome submitted =
      hopper_cli(dir_, "submit --json " + (dir_ / "e.sweep.yaml").string() + connection);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::int64_t sweep_id = nlohmann::json::parse(submitted.out)["sweep_id"];
  ASSERT_TRUE(finished_within(sweep_id, 120s));

  const auto out = dir_ / "export";
  const CliOutcome exported = hopper_cli(
      dir_, "export " + std::to_string(sweep_id) + " --out " + out.string() + connection);
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_THAT(exported.out, HasSubstr("(2 jobs, 2 with results)"));
  EXPECT_EQ(nlohmann::json::parse(slurp(out / "sweep.json"))["name"], "export");
  EXPECT_TRUE(nlohmann::json::parse(slurp(out / "fit.json")).contains("beverloo"));
  EXPECT_THAT(slurp(out / "results.csv"), HasSubstr("job_id,index,hopper.outlet_width_m,state"));

  const auto jobs = results(sweep_id);
  ASSERT_EQ(jobs.size(), 2u);
  for (const v1::JobResult& r : jobs) {
    const auto job_dir = out / "jobs" / std::to_string(r.job().job_id());
    const auto summary = nlohmann::json::parse(slurp(job_dir / "summary.json"));
    EXPECT_EQ(summary["summary"]["solver_version"], dem::solver_version());
    EXPECT_EQ(summary["summary"]["source_revision"], dem::source_revision());
    EXPECT_EQ(summary["summary"]["scene_hash"], r.job().scene_hash());
    EXPECT_TRUE(summary["summary"]["curve"].empty());  // in discharge.csv instead
    EXPECT_EQ(nlohmann::json::parse(slurp(job_dir / "job.json"))["scene_hash"],
              r.job().scene_hash());

    const CliOutcome rerun =
        hopper_cli(dir_, "run --json --quiet --threads 1 --out " + (job_dir / "rerun").string() +
                             " " + (job_dir / "scene.yaml").string());
    ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
    const auto again = nlohmann::json::parse(rerun.out);
    EXPECT_EQ(again["scene_hash"], r.job().scene_hash());
    EXPECT_EQ(again["discharge_rate_kg_s"].get<double>(),
              summary["summary"]["discharge_rate_kg_s"].get<double>());
    // One summary message: `hopper run --json` prints what the worker reported.
    EXPECT_EQ(again["steps"], summary["summary"]["steps"]);
    // The same M(t), to the digit: both are written with every bit.
    const std::string curve = slurp(job_dir / "discharge.csv");
    EXPECT_EQ(curve, slurp(job_dir / "rerun" / "discharge.csv"));
    EXPECT_GT(std::count(curve.begin(), curve.end(), '\n'), 5);
  }

  const std::int64_t first_job = jobs[0].job().job_id();
  const CliOutcome one = hopper_cli(dir_, "export --job " + std::to_string(first_job) + " --out " +
                                              (dir_ / "one").string() + connection);
  ASSERT_EQ(one.exit_code, 0) << one.err;
  for (const char* file : {"job.json", "scene.yaml", "summary.json", "discharge.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(dir_ / "one" / file)) << file;
  }
  const CliOutcome unknown =
      hopper_cli(dir_, "export 999999 --out " + (dir_ / "none").string() + connection);
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_THAT(unknown.err, HasSubstr("export"));
}

// `hopper predict` against a real server, on results completed by hand as a worker would, whose
// rates follow Beverloo's law with two seeds 1% either side of it at five widths: at a width the
// sweep did not run the prediction is the law's rate inside its interval, and the inverse gives
// the width back.
TEST_F(ServiceFixture, PredictGivesTheLawsRateAtAWidthTheSweepDidNotRunAndInvertsIt) {
  start_server();
  v1::SweepSpec spec = seed_sweep(2);
  spec.mutable_base()->mutable_hopper()->set_bin_width_m(0.04);
  auto* widths = spec.add_axes();
  widths->set_key("hopper.outlet_width_m");
  for (const double width_m : {0.010, 0.012, 0.016, 0.018, 0.022}) widths->add_values(width_m);
  const auto submitted = submit(spec, "predict");
  ASSERT_EQ(submitted.jobs(), 10);
  // tiny_scene's d and T, and g's default.
  const double c = 0.6, k = 1.4, d_m = 0.002, t_m = 0.005, rho_kg_m3 = 1500, g_m_s2 = 9.81;
  const auto law_kg_s = [&](double width_m) {
    return c * rho_kg_m3 * std::sqrt(g_m_s2) * t_m * std::pow(width_m - k * d_m, 1.5);
  };
  for (int job = 0; job < 10; ++job) {
    v1::LeaseJobRequest lease;
    lease.set_worker_id("by-hand");
    lease.set_free_slots(1);
    v1::LeaseJobResponse granted;
    ASSERT_TRUE(worker_stub_->LeaseJob(call(kWorkerToken).get(), lease, &granted).ok());
    ASSERT_TRUE(granted.granted());
    v1::CompleteJobRequest done;
    *done.mutable_lease() = granted.lease();
    done.mutable_summary()->set_status(v1::RUN_STATUS_COMPLETED);
    done.mutable_summary()->set_end_reason(v1::END_REASON_MASS_FRACTION);
    const double scatter = granted.scene().seed() == 1 ? 1.01 : 0.99;
    done.mutable_summary()->set_discharge_rate_kg_s(
        law_kg_s(granted.scene().hopper().outlet_width_m()) * scatter);
    done.mutable_summary()->set_bulk_density_kg_m3(rho_kg_m3);
    v1::JobStateResponse state;
    ASSERT_TRUE(worker_stub_->CompleteJob(call(kWorkerToken).get(), done, &state).ok());
  }
  const std::string connection =
      " --server " + address() + " --token-file " + (dir_ / "client.token").string();
  const std::string id = std::to_string(submitted.sweep_id());

  const CliOutcome rate = hopper_cli(
      dir_, "predict " + id + " --bond-number 0 --outlet-width-m 0.014 --json" + connection);
  ASSERT_EQ(rate.exit_code, 0) << rate.err;
  const auto predicted = nlohmann::json::parse(rate.out);
  const double truth_kg_s = law_kg_s(0.014);
  EXPECT_NEAR(predicted["rate_kg_s"].get<double>(), truth_kg_s, 1e-9 * truth_kg_s);
  EXPECT_LT(predicted["prediction_interval_95"]["lower"].get<double>(), 0.99 * truth_kg_s);
  EXPECT_GT(predicted["prediction_interval_95"]["upper"].get<double>(), 1.01 * truth_kg_s);
  // The runs' 1.15% standard deviation, times t, sets the interval; not a blanket.
  EXPECT_LT(predicted["prediction_interval_95"]["upper"].get<double>(), 1.05 * truth_kg_s);
  EXPECT_EQ(predicted["correlation"], "series_beverloo");
  EXPECT_EQ(predicted["extrapolated"], false);

  const CliOutcome width = hopper_cli(dir_, "predict " + id + " --bond-number 0 --rate-kg-s " +
                                                std::to_string(truth_kg_s) + connection);
  ASSERT_EQ(width.exit_code, 0) << width.err;
  EXPECT_THAT(width.out, HasSubstr("W_o = 0.014 m, 95% interval 0.01"));

  const CliOutcome wet =
      hopper_cli(dir_, "predict " + id + " --bond-number 2 --outlet-width-m 0.014" + connection);
  EXPECT_EQ(wet.exit_code, 3);
  EXPECT_THAT(wet.err, HasSubstr("no series has Bo = 2 (the series have Bo = 0)"));
  const CliOutcome neither = hopper_cli(dir_, "predict " + id + " --bond-number 0" + connection);
  EXPECT_EQ(neither.exit_code, 64);
  EXPECT_THAT(neither.err, HasSubstr("--outlet-width-m or --rate-kg-s"));
}

TEST_F(ServiceFixture, TlsServerServesVerifyingClientsAndRefusesPlainOnes) {
  ASSERT_TRUE(make_certificates(dir_)) << slurp(dir_ / "openssl.log");
  start_server(
      {"--tls-cert", (dir_ / "server.crt").string(), "--tls-key", (dir_ / "server.key").string()});
  const auto tls = wire::make_channel({address(), (dir_ / "ca.crt").string(), "localhost"});
  auto client = v1::HopperService::NewStub(tls);
  v1::ListSweepsRequest list;
  v1::ListSweepsResponse sweeps;
  const grpc::Status verified = client->ListSweeps(call().get(), list, &sweeps);
  EXPECT_TRUE(verified.ok()) << verified.error_message();

  // client_ (from the fixture) speaks plain TCP to the same port: no connection.
  const grpc::Status plain = client_->ListSweeps(call(kClientToken, 3s).get(), list, &sweeps);
  EXPECT_EQ(plain.error_code(), grpc::StatusCode::UNAVAILABLE);
  // The command-line client says what to do about it.
  const CliOutcome plain_cli = hopper_cli(
      dir_, "sweeps --server " + address() + " --token-file " + (dir_ / "client.token").string());
  EXPECT_EQ(plain_cli.exit_code, 1);
  EXPECT_THAT(plain_cli.err, HasSubstr("speaks TLS")) << plain_cli.err;
  EXPECT_THAT(plain_cli.err, HasSubstr("--tls-ca"));

  start_worker({"--tls-ca", (dir_ / "ca.crt").string(), "--tls-server-name", "localhost"});
  v1::SubmitSweepRequest submit;
  submit.set_request_id("tls");
  *submit.mutable_sweep() = seed_sweep(1);
  v1::SubmitSweepResponse submitted;
  ASSERT_TRUE(client->SubmitSweep(call().get(), submit, &submitted).ok());
  ASSERT_TRUE(eventually(
      [&] {
        v1::GetSweepRequest get;
        get.set_sweep_id(submitted.sweep_id());
        v1::Sweep sweep;
        return client->GetSweep(call().get(), get, &sweep).ok() && sweep.finished();
      },
      60s));
}

}  // namespace
}  // namespace service_test

// Hostile and malformed input at the service's boundary, with a real server: who may call, what a
// request may carry, and what the server answers when it may not.
#include <gmock/gmock.h>
#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>

#include <cmath>
#include <future>

#include "service_support.hpp"

namespace service_test {
namespace {

using ::testing::HasSubstr;

class ServiceInput : public ServiceFixture {};

TEST_F(ServiceInput, TwoAuthorizationHeadersAreRefusedEvenWhenTheFirstIsValid) {
  start_server();
  grpc::ClientContext context;
  wire::prepare_call(context, kClientToken, std::chrono::seconds(10));
  context.AddMetadata("authorization", "Bearer someone-elses-token-000");
  v1::ListSweepsRequest request;
  v1::ListSweepsResponse response;
  const grpc::Status status = client_->ListSweeps(&context, request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED) << status.error_message();
  EXPECT_THAT(status.error_message(), HasSubstr("more than one authorization header"));
}

TEST_F(ServiceInput, AServerRefusesATokensFileOtherUsersCanRead) {
  std::filesystem::permissions(
      dir_ / "tokens", std::filesystem::perms::group_read | std::filesystem::perms::others_read,
      std::filesystem::perm_options::add);
  Process server({HOPPER_SERVER_BINARY, "--db", (dir_ / "jobs.db").string(), "--listen",
                  "127.0.0.1:0", "--tokens", (dir_ / "tokens").string()},
                 dir_ / "refused.log");
  EXPECT_EQ(server.wait_exit(20s), 2) << server.log();
  EXPECT_THAT(server.log(),
              HasSubstr((dir_ / "tokens").string() +
                        ": the tokens file is accessible by other users (mode 0644)"));
}

// A job leased by hand, for calls a real worker would never make.
v1::LeaseJobResponse lease_by_hand(v1::WorkerService::Stub& stub) {
  v1::LeaseJobRequest request;
  request.set_worker_id("by-hand");
  request.set_free_slots(1);
  v1::LeaseJobResponse granted;
  EXPECT_TRUE(stub.LeaseJob(call(kWorkerToken).get(), request, &granted).ok());
  EXPECT_TRUE(granted.granted());
  return granted;
}

TEST_F(ServiceInput, ASceneNameOfAMegabyteIsRefusedNotCopiedIntoEveryJob) {
  start_server();
  v1::SweepSpec spec = seed_sweep(50);
  spec.mutable_base()->set_name(std::string(1 << 20, 'n'));
  v1::SubmitSweepResponse response;
  const grpc::Status status = try_submit(spec, "huge-name", response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("name: "));
  EXPECT_THAT(status.error_message(),
              HasSubstr("1048576 bytes; allowed text of at most 200 bytes"));
  EXPECT_LT(status.error_message().size(), 2000u);
  EXPECT_LT(std::filesystem::file_size(dir_ / "jobs.db"), 1u << 20);
}

TEST_F(ServiceInput, AnUnknownCombinationIsRefusedNotRunAsAGrid) {
  start_server();
  v1::SweepSpec spec = seed_sweep(2);
  spec.set_combination(static_cast<v1::Combination>(7));
  v1::SubmitSweepResponse response;
  const grpc::Status status = try_submit(spec, "combination-7", response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("combination: 7 is not a combination"));
}

TEST_F(ServiceInput, AHeartbeatWithNanOrImpossibleProgressIsRefusedNamingTheField) {
  start_server();
  submit(seed_sweep(1), "progress");
  const v1::LeaseJobResponse granted = lease_by_hand(*worker_stub_);
  const auto heartbeat = [&](const v1::MetricSample& progress) {
    v1::HeartbeatRequest request;
    *request.mutable_lease() = granted.lease();
    *request.mutable_progress() = progress;
    v1::HeartbeatResponse response;
    return worker_stub_->Heartbeat(call(kWorkerToken).get(), request, &response);
  };
  v1::MetricSample progress;
  progress.set_phase(v1::PHASE_DISCHARGE);
  progress.set_filled_mass_kg(0.01);
  progress.set_discharged_mass_kg(0.004);
  EXPECT_TRUE(heartbeat(progress).ok());

  v1::MetricSample nan = progress;
  nan.set_time_s(std::nan(""));
  grpc::Status status = heartbeat(nan);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_THAT(status.error_message(), HasSubstr("progress.time_s: nan; allowed: finite"));

  v1::MetricSample more_than_filled = progress;
  more_than_filled.set_discharged_mass_kg(0.02);
  status = heartbeat(more_than_filled);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_THAT(status.error_message(), HasSubstr("progress.discharged_mass_kg: 0.02 kg"));

  v1::MetricSample negative = progress;
  negative.set_particles_left(-5);
  status = heartbeat(negative);
  EXPECT_THAT(status.error_message(),
              HasSubstr("progress.particles_left: -5; allowed: at least 0"));

  v1::MetricSample unknown_phase = progress;
  unknown_phase.set_phase(static_cast<v1::Phase>(7));  // a number the enum does not name
  status = heartbeat(unknown_phase);
  EXPECT_THAT(status.error_message(),
              HasSubstr("progress.phase: 7; allowed fill, discharge (hopper.v1.Phase)"));

  // The job still holds its lease, and the last good progress stands.
  EXPECT_TRUE(heartbeat(progress).ok());
}

TEST_F(ServiceInput, AResultWithNanOrAMegabyteHostNameIsRefusedNamingTheField) {
  start_server();
  submit(seed_sweep(1), "result");
  const v1::LeaseJobResponse granted = lease_by_hand(*worker_stub_);
  v1::CompleteJobRequest request;
  *request.mutable_lease() = granted.lease();
  request.mutable_summary()->set_status(v1::RUN_STATUS_COMPLETED);
  request.mutable_summary()->set_end_reason(v1::END_REASON_MASS_FRACTION);
  request.mutable_summary()->set_discharge_rate_kg_s(std::nan(""));
  v1::JobStateResponse response;
  grpc::Status status = worker_stub_->CompleteJob(call(kWorkerToken).get(), request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_THAT(status.error_message(), HasSubstr("summary.discharge_rate_kg_s: nan"));

  request.mutable_summary()->set_discharge_rate_kg_s(0.01);
  request.set_worker_host(std::string(1 << 20, 'h'));
  status = worker_stub_->CompleteJob(call(kWorkerToken).get(), request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_THAT(status.error_message(), HasSubstr("worker_host: 1048576 bytes; allowed 0 to 200"));
}

// A worker of the release before sends the run status, end reason and phase as text at the field
// numbers the enums replaced: the server reads them into the enums (docs/service.md, Upgrades).
TEST_F(ServiceInput, AWorkerOfTheReleaseBeforeIsUnderstood) {
  start_server();
  const auto submitted = submit(seed_sweep(1), "older worker");
  const v1::LeaseJobResponse granted = lease_by_hand(*worker_stub_);
  const auto as_text = [](google::protobuf::Message& message, int field, const std::string& text) {
    message.GetReflection()->MutableUnknownFields(&message)->AddLengthDelimited(field, text);
  };
  v1::HeartbeatRequest beat;
  *beat.mutable_lease() = granted.lease();
  as_text(*beat.mutable_progress(), 1, "discharge");
  v1::HeartbeatResponse beat_response;
  ASSERT_TRUE(worker_stub_->Heartbeat(call(kWorkerToken).get(), beat, &beat_response).ok());
  const std::optional<v1::Job> running = job_at(*client_, submitted.sweep_id(), 0);
  ASSERT_TRUE(running);
  EXPECT_EQ(running->phase(), v1::PHASE_DISCHARGE);

  // Text the enum does not name stays unspecified, and is refused as such.
  v1::CompleteJobRequest misspelt;
  *misspelt.mutable_lease() = granted.lease();
  as_text(*misspelt.mutable_summary(), 1, "jamed");
  as_text(*misspelt.mutable_summary(), 2, "jammed");
  v1::JobStateResponse response;
  grpc::Status status = worker_stub_->CompleteJob(call(kWorkerToken).get(), misspelt, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_THAT(status.error_message(), HasSubstr("summary.status: 0; allowed completed, jammed"));

  v1::CompleteJobRequest request;
  *request.mutable_lease() = granted.lease();
  as_text(*request.mutable_summary(), 1, "jammed");
  as_text(*request.mutable_summary(), 2, "jammed");
  status = worker_stub_->CompleteJob(call(kWorkerToken).get(), request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(response.state(), v1::SUCCEEDED);
  v1::GetResultsRequest results_request;
  results_request.set_sweep_id(submitted.sweep_id());
  v1::GetResultsResponse results;
  ASSERT_TRUE(client_->GetResults(call().get(), results_request, &results).ok());
  ASSERT_EQ(results.results_size(), 1);
  EXPECT_EQ(results.results(0).result().summary().status(), v1::RUN_STATUS_JAMMED);
  EXPECT_EQ(results.results(0).result().summary().end_reason(), v1::END_REASON_JAMMED);
}

TEST_F(ServiceInput, WatchStreamsPastTheLimitAreRefusedAndASlotFreesWhenAWatcherLeaves) {
  start_server({"--max-watch-streams", "2"});
  const auto submitted = submit(seed_sweep(1), "watched");  // no worker: it stays open
  struct Watcher {
    std::unique_ptr<grpc::ClientContext> context = call(kClientToken, 60s);
    std::unique_ptr<grpc::ClientReader<v1::Event>> reader;
  };
  const auto open_watch = [&](Watcher& w) {
    v1::WatchSweepRequest request;
    request.set_sweep_id(submitted.sweep_id());
    w.reader = client_->WatchSweep(w.context.get(), request);
    v1::Event event;
    return w.reader->Read(&event);  // the submission's first event: the stream is served
  };
  Watcher first, second, third;
  ASSERT_TRUE(open_watch(first));
  ASSERT_TRUE(open_watch(second));
  EXPECT_FALSE(open_watch(third));
  const grpc::Status refused = third.reader->Finish();
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << refused.error_message();
  EXPECT_THAT(refused.error_message(), HasSubstr("2 watch streams (--max-watch-streams)"));

  first.context->TryCancel();
  first.reader->Finish();
  EXPECT_TRUE(eventually(
      [&] {
        Watcher again;
        const bool served = open_watch(again);
        if (served) again.context->TryCancel();
        if (again.reader) again.reader->Finish();
        return served;
      },
      20s));
}

// Bytes that are no protobuf message (a length-delimited field 1 that claims 5 bytes and has 2),
// sent to each kind of method through the generic stub.
TEST_F(ServiceInput, MalformedRequestBytesAnswerInvalidArgumentNamingTheMethod) {
  start_server();
  grpc::GenericStub stub(channel_);
  const std::string garbage =
      "\x0a\x05"
      "ab";
  for (const auto& [method, token] :
       {std::pair{"/hopper.v1.HopperService/SubmitSweep", kClientToken},
        std::pair{"/hopper.v1.HopperService/WatchSweep", kClientToken},
        std::pair{"/hopper.v1.WorkerService/Heartbeat", kWorkerToken}}) {
    grpc::Slice slice(garbage);
    grpc::ByteBuffer request(&slice, 1), response;
    auto context = call(token);
    std::promise<grpc::Status> done;
    stub.UnaryCall(context.get(), method, grpc::StubOptions(), &request, &response,
                   [&done](grpc::Status status) { done.set_value(status); });
    const grpc::Status status = done.get_future().get();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << method << ": " << status.error_message();
    EXPECT_THAT(status.error_message(), HasSubstr(std::string(method) + ": the request is not"))
        << method;
  }
  // The server goes on serving well-formed calls.
  EXPECT_EQ(sweep(submit(seed_sweep(1), "after-garbage").sweep_id()).jobs(), 1);
}

}  // namespace
}  // namespace service_test

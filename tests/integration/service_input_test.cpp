// Hostile and malformed input at the service's boundary, with a real server: who may call, what a
// request may carry, and what the server answers when it may not.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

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
  std::filesystem::permissions(dir_ / "tokens", std::filesystem::perms::group_read |
                                                    std::filesystem::perms::others_read,
                               std::filesystem::perm_options::add);
  Process server({HOPPER_SERVER_BINARY, "--db", (dir_ / "jobs.db").string(), "--listen",
                  "127.0.0.1:0", "--tokens", (dir_ / "tokens").string()},
                 dir_ / "refused.log");
  EXPECT_EQ(server.wait_exit(20s), 2) << server.log();
  EXPECT_THAT(server.log(), HasSubstr((dir_ / "tokens").string() +
                                      ": the tokens file is accessible by other users (mode 0644)"));
}

}  // namespace
}  // namespace service_test

// Who may talk to the service and with what (server/tokens.hpp, proto/wire/rpc.hpp): the tokens
// file and the token files must be private to their owner, the bearer header must be one, plain
// TCP is allowed only on a loopback address, and lease and request ids come from the kernel's
// random source.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tokens.hpp"
#include "wire/rpc.hpp"

namespace {

namespace fs = std::filesystem;

constexpr char kClientToken[] = "client-token-0123456789";
constexpr char kWorkerToken[] = "worker-token-0123456789";

class AccessFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("hopper-access-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text, fs::perms mode) {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    fs::permissions(path, mode);
    return path;
  }
  fs::path tokens_file(fs::perms mode) {
    return write("tokens",
                 std::string("client ") + kClientToken + "\nworker " + kWorkerToken + "\n", mode);
  }

  fs::path dir_;
};

std::string load_error(const fs::path& path) {
  try {
    server::TokenTable::load(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

constexpr fs::perms kOwnerReadWrite = fs::perms::owner_read | fs::perms::owner_write;

TEST_F(AccessFiles, ATokensFileOthersCanReadIsRefusedNamingTheFileAndItsMode) {
  const fs::path path =
      tokens_file(kOwnerReadWrite | fs::perms::group_read | fs::perms::others_read);
  const std::string error = load_error(path);
  EXPECT_NE(error.find(path.string()), std::string::npos) << error;
  EXPECT_NE(error.find("0644"), std::string::npos) << error;
  EXPECT_NE(error.find("chmod 600"), std::string::npos) << error;
}

TEST_F(AccessFiles, ATokensFileTheGroupCanWriteIsRefused) {
  const std::string error = load_error(tokens_file(kOwnerReadWrite | fs::perms::group_write));
  EXPECT_NE(error.find("0620"), std::string::npos) << error;
}

TEST_F(AccessFiles, ATokensFileOnlyItsOwnerCanReadIsLoaded) {
  EXPECT_EQ(load_error(tokens_file(kOwnerReadWrite)), "");
  EXPECT_EQ(load_error(tokens_file(fs::perms::owner_read)), "");
}

// Others, whoever owns the file; a group only where root does not (PrivateFile.* in
// private_file_test.cpp: Kubernetes mounts secrets root-owned and group-readable).
TEST_F(AccessFiles, AWorkerTokenFileOthersCanReadIsRefused) {
  const fs::path path = write("worker.token", std::string(kWorkerToken) + "\n",
                              kOwnerReadWrite | fs::perms::others_read);
  try {
    wire::read_token_file(path);
    FAIL() << "a token file others can read was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("0604"), std::string::npos) << e.what();
  }
  fs::permissions(path, kOwnerReadWrite);
  EXPECT_EQ(wire::read_token_file(path), kWorkerToken);
}

using Metadata = std::multimap<grpc::string_ref, grpc::string_ref>;

TEST_F(AccessFiles, TheBearerTokenNamesItsRole) {
  const server::TokenTable table = server::TokenTable::load(tokens_file(kOwnerReadWrite));
  const std::string client = std::string("Bearer ") + kClientToken;
  const std::string unknown = "Bearer not-a-token-of-this-server";
  EXPECT_TRUE(table.authorize(Metadata{{"authorization", client}}, server::Role::client).ok());
  EXPECT_EQ(table.authorize(Metadata{{"authorization", client}}, server::Role::worker).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(
      table.authorize(Metadata{{"authorization", unknown}}, server::Role::client).error_code(),
      grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(table.authorize(Metadata{}, server::Role::client).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
}

TEST_F(AccessFiles, TwoAuthorizationHeadersAreRefusedWhicheverComesFirst) {
  const server::TokenTable table = server::TokenTable::load(tokens_file(kOwnerReadWrite));
  const std::string client = std::string("Bearer ") + kClientToken;
  const std::string other = "Bearer someone-elses-token-000";
  for (const auto& [first, second] : {std::pair{client, other}, std::pair{other, client}}) {
    Metadata metadata;
    metadata.emplace("authorization", first);
    metadata.emplace("authorization", second);
    const grpc::Status status = table.authorize(metadata, server::Role::client);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_NE(status.error_message().find("more than one"), std::string::npos)
        << status.error_message();
  }
}

// gRPC aborts a call whose metadata holds a byte outside printable ASCII: such a token is refused
// where it is read, naming the file and line, never sent.
TEST_F(AccessFiles, ATokenOutsidePrintableAsciiIsRefusedWhereItIsRead) {
  const fs::path tokens = write(
      "tokens", "client " + std::string(kClientToken) + "\nworker caf\xc3\xa9-token-0123456789\n",
      kOwnerReadWrite);
  EXPECT_NE(load_error(tokens).find("tokens:2: a token is printable ASCII"), std::string::npos)
      << load_error(tokens);
  const fs::path token_file =
      write("client.token", "tok\x01en-0123456789abcdef\n", kOwnerReadWrite);
  try {
    wire::read_token_file(token_file);
    ADD_FAILURE() << "a control byte in a token file was taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("printable ASCII"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(wire::is_token_text(kClientToken));
  EXPECT_FALSE(wire::is_token_text(""));
  EXPECT_FALSE(wire::is_token_text("caf\xc3\xa9"));
  EXPECT_FALSE(wire::is_token_text("a\tb"));
  EXPECT_FALSE(wire::is_token_text(std::string(wire::kMaxTokenLength + 1, 'a')));
  EXPECT_TRUE(wire::is_token_text(std::string(wire::kMaxTokenLength, 'a')));
}

TEST(LoopbackAddress, OnlyNumericLoopbackAddressesAndLocalhostCount) {
  for (const char* loopback : {"127.0.0.1:50051", "127.5.6.7:1", "localhost:50051", "[::1]:50051",
                               "[::ffff:127.0.0.1]:50051"}) {
    EXPECT_TRUE(wire::is_loopback_address(loopback)) << loopback;
  }
  for (const char* remote : {"127.attacker.example:50051", "127.0.0.1.example.org:50051",
                             "0.0.0.0:50051", "[::]:50051", "10.1.2.3:50051", "128.0.0.1:1",
                             "localhost.example.org:1", "[::ffff:10.0.0.1]:1", "server:50051"}) {
    EXPECT_FALSE(wire::is_loopback_address(remote)) << remote;
  }
}

TEST(RandomId, IdsAre128BitsOfHexAndDistinctAcrossThreads) {
  std::vector<std::vector<std::string>> per_thread(4);
  std::vector<std::thread> threads;
  for (auto& ids : per_thread) {
    threads.emplace_back([&ids] {
      for (int i = 0; i < 2000; ++i) ids.push_back(wire::random_id());
    });
  }
  for (auto& t : threads) t.join();
  std::set<std::string> all;
  for (const auto& ids : per_thread) {
    for (const std::string& id : ids) {
      ASSERT_EQ(id.size(), 32u);
      ASSERT_EQ(id.find_first_not_of("0123456789abcdef"), std::string::npos) << id;
      all.insert(id);
    }
  }
  EXPECT_EQ(all.size(), 8000u);
}

}  // namespace

// wire::require_private_file: tokens and TLS keys must not be readable by other users; a
// root-owned file may be read by its group (Kubernetes' secret volumes under an fsGroup).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "wire/rpc.hpp"

namespace {

namespace fs = std::filesystem;

class PrivateFile : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = fs::temp_directory_path() / ("hopper-private-" + std::to_string(::getpid()));
    std::ofstream(path_) << "client 0123456789abcdef0123\n";
  }
  void TearDown() override { fs::remove(path_); }
  void set_mode(fs::perms mode) { fs::permissions(path_, mode, fs::perm_options::replace); }
  fs::path path_;
};

using P = fs::perms;

TEST_F(PrivateFile, OwnerOnlyIsAccepted) {
  set_mode(P::owner_read | P::owner_write);
  EXPECT_NO_THROW(wire::require_private_file(path_, "the tokens file"));
  set_mode(P::owner_read);
  EXPECT_NO_THROW(wire::require_private_file(path_, "the tokens file"));
}

TEST_F(PrivateFile, ReadableByOthersIsRefusedNamingTheModeAndTheFix) {
  set_mode(P::owner_read | P::owner_write | P::others_read);
  EXPECT_THAT([&] { wire::require_private_file(path_, "the tokens file"); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr(
                  "the tokens file is accessible by other users (mode 0604); chmod 600")));
}

TEST_F(PrivateFile, GroupReadableIsRefusedUnlessRootOwnsTheFile) {
  set_mode(P::owner_read | P::group_read);
  if (::geteuid() != 0) {
    // Our own file: a group may not read it.
    EXPECT_THROW(wire::require_private_file(path_, "the TLS key"), std::runtime_error);
    GTEST_SKIP() << "a root-owned file needs root to create; the non-root case is checked above";
  }
  EXPECT_NO_THROW(wire::require_private_file(path_, "the TLS key"));  // root:root 0440
  set_mode(P::owner_read | P::group_read | P::group_write);
  EXPECT_THROW(wire::require_private_file(path_, "the TLS key"), std::runtime_error);
  set_mode(P::owner_read | P::group_read);
  ASSERT_EQ(::chown(path_.c_str(), 65534, 65534), 0);  // nobody's file: its group may not read
  EXPECT_THROW(wire::require_private_file(path_, "the TLS key"), std::runtime_error);
}

}  // namespace

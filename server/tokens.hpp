// Bearer tokens and their roles, from the server's tokens file: one "ROLE TOKEN" per line, ROLE
// `client` or `worker`; empty lines and lines starting with # are ignored.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include <grpcpp/grpcpp.h>

namespace server {

enum class Role { client, worker };

class TokenTable {
 public:
  // Throws std::runtime_error naming the file and line of the first problem (an unknown role,
  // a token given twice, a token shorter than 16 characters, no token at all).
  static TokenTable load(const std::filesystem::path& path);

  // OK when the call's `authorization: Bearer TOKEN` names a token of the role;
  // UNAUTHENTICATED when it is missing or unknown, PERMISSION_DENIED for the other role.
  grpc::Status authorize(const grpc::ServerContext& context, Role role) const;

  std::size_t size() const { return roles_.size(); }

 private:
  std::map<std::string, Role> roles_;
};

}  // namespace server

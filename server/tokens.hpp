// Bearer tokens and their roles, from the server's tokens file: one "ROLE TOKEN" per line, ROLE
// `client` or `worker`; empty lines and lines starting with # are ignored. The file must be private
// to its owner. The table keeps the tokens' SHA-256 digests, never the tokens: a memory dump or a
// core file does not hand them out.
#pragma once

#include <grpcpp/grpcpp.h>

#include <filesystem>
#include <map>
#include <optional>
#include <string>

namespace server {

enum class Role { client, worker };

class TokenTable {
 public:
  // Throws std::runtime_error naming the file and line of the first problem (an unknown role,
  // a token given twice, a token shorter than 16 characters or not token text, as
  // wire::is_token_text says; no token at all), or the file and its mode when others may read or
  // write it.
  static TokenTable load(const std::filesystem::path& path);
  // The same rules on the file's text; `source_name` prefixes each message.
  static TokenTable parse(const std::string& text, const std::string& source_name);

  // OK when the call's `authorization: Bearer TOKEN` names a token of the role;
  // UNAUTHENTICATED when it is missing, unknown or given twice, PERMISSION_DENIED for the other
  // role.
  grpc::Status authorize(const grpc::ServerContext& context, Role role) const {
    return authorize(context.client_metadata(), role);
  }
  grpc::Status authorize(const std::multimap<grpc::string_ref, grpc::string_ref>& metadata,
                         Role role) const;

  std::size_t size() const { return roles_.size(); }

 private:
  std::map<std::string, Role> roles_;  // by the token's SHA-256, in hex
};

}  // namespace server

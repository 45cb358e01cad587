#include "tokens.hpp"

#include <sstream>
#include <stdexcept>

#include "wire/rpc.hpp"

namespace server {

constexpr std::size_t kMinTokenLength = 16;

TokenTable TokenTable::load(const std::filesystem::path& path) {
  wire::require_private_file(path, "the tokens file");
  return parse(wire::read_file(path), path.string());
}

TokenTable TokenTable::parse(const std::string& text, const std::string& source_name) {
  TokenTable table;
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    std::istringstream words(line);
    std::string role, token, extra;
    words >> role >> token >> extra;
    if (role.empty() || role[0] == '#') continue;
    const std::string where = source_name + ":" + std::to_string(number) + ": ";
    if (token.empty() || !extra.empty()) throw std::runtime_error(where + "expected ROLE TOKEN");
    if (role != "client" && role != "worker") {
      throw std::runtime_error(where + "role '" + role + "' is not client or worker");
    }
    if (!wire::is_token_text(token)) {
      throw std::runtime_error(where + "a token is printable ASCII without spaces, at most " +
                               std::to_string(wire::kMaxTokenLength) + " characters");
    }
    if (token.size() < kMinTokenLength) {
      throw std::runtime_error(where + "a token needs at least " + std::to_string(kMinTokenLength) +
                               " characters");
    }
    if (!table.roles_
             .emplace(wire::sha256_hex(token), role == "client" ? Role::client : Role::worker)
             .second) {
      throw std::runtime_error(where + "token given twice");
    }
  }
  if (table.roles_.empty()) throw std::runtime_error(source_name + " holds no token");
  return table;
}

grpc::Status TokenTable::authorize(
    const std::multimap<grpc::string_ref, grpc::string_ref>& metadata, Role role) const {
  const auto [header, after] = metadata.equal_range("authorization");
  static const std::string kPrefix = "Bearer ";
  if (header == after) {
    return {grpc::StatusCode::UNAUTHENTICATED, "missing authorization: Bearer TOKEN"};
  }
  // Whichever one a check read, a proxy or a log may read the other.
  if (std::next(header) != after) {
    return {grpc::StatusCode::UNAUTHENTICATED, "more than one authorization header"};
  }
  const std::string value(header->second.data(), header->second.size());
  if (value.rfind(kPrefix, 0) != 0) {
    return {grpc::StatusCode::UNAUTHENTICATED, "authorization must be 'Bearer TOKEN'"};
  }
  const auto entry = roles_.find(wire::sha256_hex(value.substr(kPrefix.size())));
  if (entry == roles_.end()) return {grpc::StatusCode::UNAUTHENTICATED, "unknown token"};
  if (entry->second != role) {
    return {grpc::StatusCode::PERMISSION_DENIED,
            role == Role::client ? "a worker token cannot call the client service"
                                 : "a client token cannot call the worker service"};
  }
  return grpc::Status::OK;
}

}  // namespace server

#include "tokens.hpp"

#include <sstream>
#include <stdexcept>

#include "wire/rpc.hpp"

namespace server {

constexpr std::size_t kMinTokenLength = 16;

TokenTable TokenTable::load(const std::filesystem::path& path) {
  TokenTable table;
  std::istringstream lines(wire::read_file(path));
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    std::istringstream words(line);
    std::string role, token, extra;
    words >> role >> token >> extra;
    if (role.empty() || role[0] == '#') continue;
    const std::string where = path.string() + ":" + std::to_string(number) + ": ";
    if (token.empty() || !extra.empty()) throw std::runtime_error(where + "expected ROLE TOKEN");
    if (role != "client" && role != "worker") {
      throw std::runtime_error(where + "role '" + role + "' is not client or worker");
    }
    if (token.size() < kMinTokenLength) {
      throw std::runtime_error(where + "a token needs at least " +
                               std::to_string(kMinTokenLength) + " characters");
    }
    if (!table.roles_.emplace(token, role == "client" ? Role::client : Role::worker).second) {
      throw std::runtime_error(where + "token given twice");
    }
  }
  if (table.roles_.empty()) throw std::runtime_error(path.string() + " holds no token");
  return table;
}

grpc::Status TokenTable::authorize(const grpc::ServerContext& context, Role role) const {
  const auto& metadata = context.client_metadata();
  const auto header = metadata.find("authorization");
  static const std::string kPrefix = "Bearer ";
  if (header == metadata.end()) {
    return {grpc::StatusCode::UNAUTHENTICATED, "missing authorization: Bearer TOKEN"};
  }
  const std::string value(header->second.data(), header->second.size());
  if (value.rfind(kPrefix, 0) != 0) {
    return {grpc::StatusCode::UNAUTHENTICATED, "authorization must be 'Bearer TOKEN'"};
  }
  const auto entry = roles_.find(value.substr(kPrefix.size()));
  if (entry == roles_.end()) return {grpc::StatusCode::UNAUTHENTICATED, "unknown token"};
  if (entry->second != role) {
    return {grpc::StatusCode::PERMISSION_DENIED,
            role == Role::client ? "a worker token cannot call the client service"
                                 : "a client token cannot call the worker service"};
  }
  return grpc::Status::OK;
}

}  // namespace server

// libFuzzer target: the server's tokens file (server::TokenTable::parse) and the check of an
// authorization header against the table.
//
// The input's first line is taken as the value of an `authorization` header, the rest as the
// file. Properties, beyond "no crash, leak or undefined behaviour": a table that loads holds at
// least one token; every answer is OK, UNAUTHENTICATED or PERMISSION_DENIED; and a header of the
// file's own first token is accepted for that token's role, and is token text (gRPC can send it).
#include <cstddef>
#include <cstdint>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

#include "fuzz_check.hpp"
#include "tokens.hpp"
#include "wire/rpc.hpp"

namespace {

bool is_auth_answer(const grpc::Status& status) {
  const auto code = status.error_code();
  return code == grpc::StatusCode::OK || code == grpc::StatusCode::UNAUTHENTICATED ||
         code == grpc::StatusCode::PERMISSION_DENIED;
}

grpc::Status authorize(const server::TokenTable& table, const std::string& header,
                       server::Role role) {
  std::multimap<grpc::string_ref, grpc::string_ref> metadata;
  metadata.emplace("authorization", header);
  return table.authorize(metadata, role);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t newline = input.find('\n');
  const std::string header = input.substr(0, newline);
  const std::string file = newline == std::string::npos ? "" : input.substr(newline + 1);

  server::TokenTable table;
  try {
    table = server::TokenTable::parse(file, "tokens");
  } catch (const std::runtime_error&) {
    return 0;
  }
  FUZZ_CHECK(table.size() > 0);
  for (const server::Role role : {server::Role::client, server::Role::worker}) {
    FUZZ_CHECK(is_auth_answer(authorize(table, header, role)));
  }

  std::istringstream lines(file);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string role, token;
    words >> role >> token;
    if (role.empty() || role[0] == '#') continue;
    const server::Role expected = role == "client" ? server::Role::client : server::Role::worker;
    FUZZ_CHECK(wire::is_token_text(token));
    FUZZ_CHECK(authorize(table, "Bearer " + token, expected).ok());
    break;
  }
  return 0;
}

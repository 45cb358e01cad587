// What the programs that call the service share: bearer tokens, channels (TLS or loopback) and
// deadlines on every call.
#pragma once

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>

namespace wire {

// The token a client or worker presents: the first line of the file that is neither empty nor a
// comment (#), either the token alone or "ROLE TOKEN" as in the server's tokens file. Throws
// std::runtime_error naming the file if it cannot be read or holds no token.
std::string read_token_file(const std::filesystem::path& path);

struct ChannelOptions {
  std::string address;       // HOST:PORT
  std::string tls_ca_file;   // PEM roots to verify the server by; empty: plain TCP
  std::string tls_server_name;  // overrides the name checked in the server's certificate
};
std::shared_ptr<grpc::Channel> make_channel(const ChannelOptions& options);

// Sets the bearer token and a deadline on a call.
void prepare_call(grpc::ClientContext& context, const std::string& token,
                  std::chrono::milliseconds deadline);

// True for an address whose host is a loopback name or address (localhost, 127.x.x.x, ::1).
bool is_loopback_address(const std::string& address);

// 128 random bits as 32 hex characters: lease ids, request ids.
std::string random_id();

// Reads a whole file; throws std::runtime_error naming it.
std::string read_file(const std::filesystem::path& path);

}  // namespace wire

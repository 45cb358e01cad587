// What the programs that call the service share: bearer tokens, channels (TLS or loopback) and
// deadlines on every call.
#pragma once

#include <google/protobuf/message.h>
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace wire {

// A bearer token travels as gRPC metadata, whose values gRPC C++ 1.51 takes only as printable
// ASCII: a call given another byte aborts the process. So a token is 1 to kMaxTokenLength of the
// characters '!' to '~' (no space, no control or non-ASCII byte), checked wherever one enters:
// token files, the server's tokens file, the dashboard's login and headers.
inline constexpr std::size_t kMaxTokenLength = 4096;
bool is_token_text(std::string_view token);

// The token a client or worker presents: the first line of the file that is neither empty nor a
// comment (#), either the token alone or "ROLE TOKEN" as in the server's tokens file. Throws
// std::runtime_error naming the file if it cannot be read, holds no token, holds one that is not
// token text (is_token_text) or is not private (require_private_file).
std::string read_token_file(const std::filesystem::path& path);

struct ChannelOptions {
  std::string address;          // HOST:PORT
  std::string tls_ca_file;      // PEM roots to verify the server by; empty: plain TCP
  std::string tls_server_name;  // overrides the name checked in the server's certificate
};
std::shared_ptr<grpc::Channel> make_channel(const ChannelOptions& options);

// Sets the bearer token and a deadline on a call.
void prepare_call(grpc::ClientContext& context, const std::string& token,
                  std::chrono::milliseconds deadline);

// A message as JSON, as `hopper fit --json`, `hopper export` and the dashboard write it:
// protobuf's JSON mapping with the proto's field names, every field present, indented (64-bit
// integers are strings in that mapping).
std::string message_json(const google::protobuf::Message& message);

// True for an address whose host is localhost or a numeric loopback address (127.0.0.0/8, ::1,
// ::ffff:127.x.x.x); a host name is never taken for one by its spelling.
bool is_loopback_address(const std::string& address);

// Lower-case hex SHA-256 of the bytes: 64 characters.
std::string sha256_hex(std::string_view bytes);

// 128 bits from the kernel's random source (getrandom(2)) as 32 hex characters: lease ids,
// request ids.
std::string random_id();

// Throws std::runtime_error naming the file, its mode and the fix when users other than its owner
// may read or write it (as ssh refuses a private key others can read): tokens and TLS keys. A file
// owned by root may also be read by its group (as PostgreSQL allows for its key): Kubernetes
// mounts a pod's secrets so.
// `what` names the file's role in the message ("the tokens file").
void require_private_file(const std::filesystem::path& path, std::string_view what);

// The largest data field of a CheckpointChunk: a checkpoint of any size travels in pieces that pass
// every server's --max-message-bytes.
inline constexpr std::size_t kCheckpointChunkBytes = 1u << 20;

// Reads a whole file; throws std::runtime_error naming it.
std::string read_file(const std::filesystem::path& path);

}  // namespace wire

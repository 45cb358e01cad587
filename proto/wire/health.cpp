#include "wire/health.hpp"

#include <grpcpp/generic/generic_stub.h>

#include <future>
#include <vector>

namespace wire {

HealthAnswer check_health(const std::shared_ptr<grpc::Channel>& channel, const std::string& service,
                          std::chrono::milliseconds deadline) {
  grpc::GenericStub stub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + deadline);
  // Field 1, length-delimited (tag 0x0a), with a one-byte length: names up to 127 bytes.
  const std::string request_bytes =
      service.empty() || service.size() > 127
          ? std::string()
          : std::string(1, '\x0a') + static_cast<char>(service.size()) + service;
  grpc::Slice encoded(request_bytes);
  grpc::ByteBuffer request(&encoded, 1), response;
  std::promise<grpc::Status> done;
  stub.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request, &response,
                 [&](grpc::Status status) { done.set_value(std::move(status)); });
  HealthAnswer answer;
  answer.call = done.get_future().get();
  if (!answer.call.ok()) return answer;
  std::vector<grpc::Slice> slices;
  response.Dump(&slices);
  std::string bytes;
  for (const grpc::Slice& slice : slices) {
    bytes.append(reinterpret_cast<const char*>(slice.begin()), slice.size());
  }
  // Field 1, varint (tag 0x08); SERVING (1) and NOT_SERVING (2) fit in one byte.
  if (bytes.size() == 2 && bytes[0] == 0x08) answer.serving_status = bytes[1];
  return answer;
}

}  // namespace wire

// gRPC answers a request whose bytes do not parse as the method's message with INTERNAL and no
// message, before any handler runs. That is the client's error, not the server's: this
// interceptor turns it into INVALID_ARGUMENT naming the method.
#pragma once

#include <grpcpp/support/server_interceptor.h>

#include <memory>

namespace server {

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>
malformed_request_interceptor_factory();

}  // namespace server

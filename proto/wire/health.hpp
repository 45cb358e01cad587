// The standard gRPC health check (grpc.health.v1.Health/Check), asked of a hopper-server: for
// `hopper health`, container probes and the tests. The two messages are encoded by hand (request
// field 1: the service name; reply field 1: the serving status), so no second proto is built.
#pragma once

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <string>

namespace wire {

struct HealthAnswer {
  grpc::Status call;       // of the Check call: NOT_FOUND for a service the server does not know
  int serving_status = 0;  // when the call succeeded: 1 SERVING, 2 NOT_SERVING, 0 unknown
  bool serving() const { return call.ok() && serving_status == 1; }
};

// The health of the whole server (service empty) or of one of its services by name
// ("hopper.v1.HopperService").
HealthAnswer check_health(const std::shared_ptr<grpc::Channel>& channel, const std::string& service,
                          std::chrono::milliseconds deadline);

}  // namespace wire

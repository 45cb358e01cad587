// The gRPC handlers of both services. Each is thin: authorize, validate the request into typed
// values, call the job store, translate a StoreError into its canonical status.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>

#include "hopper/v1/service.grpc.pb.h"
#include "job_store.hpp"
#include "tokens.hpp"
#include "wire/sweep_expansion.hpp"

namespace server {

// Wakes the watch streams when the store wrote something.
class ChangeSignal {
 public:
  void notify();
  // Waits until a change after `seen` or the timeout; returns the current change count.
  std::uint64_t wait(std::uint64_t seen, std::chrono::milliseconds timeout);
  std::uint64_t current();

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::uint64_t changes_ = 0;
};

struct ServiceLimits {
  wire::SweepLimits sweeps;
  // Each open watch stream holds a server thread while it waits for news; past this many a new
  // one is refused with RESOURCE_EXHAUSTED rather than the server running out of threads.
  int max_watch_streams = 256;
  // The largest checkpoint stored (bytes): a larger one is refused with RESOURCE_EXHAUSTED and the
  // job goes on without it. SQLite's own limit on a value is 10^9 bytes.
  std::int64_t max_checkpoint_bytes = 512ll << 20;
};

class Services {
 public:
  Services(JobStore& store, TokenTable tokens, ServiceLimits limits);
  ~Services();

  grpc::Service* client_service();
  grpc::Service* worker_service();
  ChangeSignal& changes();

  // From now on: no new leases or submissions (UNAVAILABLE), watch streams end.
  void begin_shutdown();

 private:
  struct State;
  class Client;
  class Worker;
  std::unique_ptr<State> state_;
  std::unique_ptr<Client> client_;
  std::unique_ptr<Worker> worker_;
};

}  // namespace server

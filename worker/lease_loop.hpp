// The worker: lease a job, run the solver, heartbeat and stream progress, report once.
#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>

#include "hopper/v1/service.grpc.pb.h"
#include "wire/rpc.hpp"

namespace worker {

struct WorkerOptions {
  wire::ChannelOptions channel;
  std::string token;
  std::string worker_id;
  std::string host;
  std::string solver_version;
  int slots = 1;                  // jobs run at once
  int threads = 1;                // solver threads of each job
  double sample_interval_s = 1;   // wall seconds between progress samples sent
  double idle_poll_s = 1;         // wait between lease requests when the queue is empty
  double report_give_up_s = 600;  // keep retrying a final report this long while the server is away
  // Wall seconds between checkpoints of a running job; 0: only when it is handed back.
  double checkpoint_interval_s = 300;
};

class Worker {
 public:
  explicit Worker(WorkerOptions options);
  ~Worker();

  // Runs the slots until stop_leasing() and every running job has ended.
  void run();
  // No new leases; running jobs finish (SIGTERM).
  void stop_leasing();
  // Running jobs stop now and are handed back to the queue (grace period over).
  void hand_back_now();

 private:
  struct Job;
  void slot_loop(int slot);
  void run_job(const hopper::v1::LeaseJobResponse& granted);
  bool sleep_unless_stopping(double seconds);

  WorkerOptions options_;
  std::unique_ptr<hopper::v1::WorkerService::Stub> stub_;
  std::atomic<bool> stop_leasing_{false};
  std::atomic<bool> hand_back_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
};

}  // namespace worker

// Whether the job store takes writes, for the gRPC health service: load balancers, systemd and
// Kubernetes probes then stop sending work to a server that would only fail it. NOT_SERVING while
// a write fails (a full disk, a read-only file, a lock held past SQLite's busy timeout), while the
// database's file system has less free space than the watermark, or while no write has finished
// for `stalled_after` (a blocked or frozen disk); SERVING again after the next good write.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>

#include "job_store.hpp"

namespace server {

struct StoreHealthOptions {
  std::filesystem::path database;
  std::uint64_t min_free_bytes = 0;  // free space on the database's file system, bytes
  std::chrono::milliseconds stalled_after{3000};
};

class StoreHealth {
 public:
  StoreHealth(JobStore& store, StoreHealthOptions options);

  // One write through the store and a look at the free space; the server's maintenance thread
  // calls it every second. Never throws.
  void probe(double now);

  // Why the store cannot take work now; nothing when it can. Answers at once even while probe()
  // is stuck in a write.
  std::optional<std::string> problem() const;

 private:
  JobStore& store_;
  StoreHealthOptions options_;
  mutable std::mutex mutex_;
  std::string problem_;
  std::chrono::steady_clock::time_point last_probe_;
};

}  // namespace server

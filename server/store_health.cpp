#include "store_health.hpp"

#include <sys/statvfs.h>

#include <cmath>

namespace server {

StoreHealth::StoreHealth(JobStore& store, StoreHealthOptions options)
    : store_(store), options_(std::move(options)), last_probe_(std::chrono::steady_clock::now()) {}

void StoreHealth::probe(double now) {
  std::string problem;
  try {
    store_.probe_write(now);
  } catch (const std::exception& e) {
    problem = std::string("the database cannot be written: ") + e.what();
  }
  if (problem.empty()) {
    const std::filesystem::path folder = std::filesystem::absolute(options_.database).parent_path();
    struct statvfs disk {};
    if (::statvfs(folder.c_str(), &disk) == 0) {
      const std::uint64_t free_bytes = static_cast<std::uint64_t>(disk.f_bavail) * disk.f_frsize;
      if (free_bytes < options_.min_free_bytes) {
        problem = "the database's file system (" + folder.string() + ") has " +
                  std::to_string(free_bytes) + " bytes free, below --min-free-disk-bytes " +
                  std::to_string(options_.min_free_bytes);
      }
    }
  }
  std::lock_guard lock(mutex_);
  problem_ = std::move(problem);
  last_probe_ = std::chrono::steady_clock::now();
}

std::optional<std::string> StoreHealth::problem() const {
  std::lock_guard lock(mutex_);
  const auto silent = std::chrono::steady_clock::now() - last_probe_;
  if (silent > options_.stalled_after) {
    const double seconds = std::chrono::duration<double>(silent).count();
    return "no write to the database has finished for " + std::to_string(std::lround(seconds)) +
           " s (a blocked or frozen disk)";
  }
  if (!problem_.empty()) return problem_;
  return std::nullopt;
}

}  // namespace server

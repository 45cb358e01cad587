// Wall-clock time as the wire and the job store record it.
#pragma once

#include <chrono>

namespace wire {

// Unix time, s.
inline double now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace wire

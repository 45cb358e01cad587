// Job states as the store, the logs and the client spell them.
#pragma once

#include "hopper/v1/service.pb.h"

namespace wire {

// "queued", "running", "succeeded", "failed", "cancelled", "dead"; "unspecified" otherwise.
inline const char* job_state_name(hopper::v1::JobState state) {
  switch (state) {
    case hopper::v1::QUEUED:
      return "queued";
    case hopper::v1::RUNNING:
      return "running";
    case hopper::v1::SUCCEEDED:
      return "succeeded";
    case hopper::v1::FAILED:
      return "failed";
    case hopper::v1::CANCELLED:
      return "cancelled";
    case hopper::v1::DEAD:
      return "dead";
    default:
      return "unspecified";
  }
}

inline bool is_terminal(hopper::v1::JobState state) {
  return state == hopper::v1::SUCCEEDED || state == hopper::v1::FAILED ||
         state == hopper::v1::CANCELLED || state == hopper::v1::DEAD;
}

}  // namespace wire

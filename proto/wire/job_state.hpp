// Job states, and the outcomes of replicates by precision, as the store, the logs and the client
// spell them.
#pragma once

#include "hopper/v1/service.pb.h"

namespace wire {

// "queued", "running", "succeeded", "failed", "cancelled", "dead", "held", "skipped";
// "unspecified" otherwise.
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
    case hopper::v1::HELD:
      return "held";
    case hopper::v1::SKIPPED:
      return "skipped";
    default:
      return "unspecified";
  }
}

inline bool is_terminal(hopper::v1::JobState state) {
  return state == hopper::v1::SUCCEEDED || state == hopper::v1::FAILED ||
         state == hopper::v1::CANCELLED || state == hopper::v1::DEAD ||
         state == hopper::v1::SKIPPED;
}

// "pending", "reached", "max_reached", "stopped", "no_rate": a point of a sweep with replicates by
// precision, as the store and the client spell it.
inline const char* replicates_outcome_name(hopper::v1::ReplicatesOutcome outcome) {
  switch (outcome) {
    case hopper::v1::REACHED:
      return "reached";
    case hopper::v1::MAX_REACHED:
      return "max_reached";
    case hopper::v1::STOPPED:
      return "stopped";
    case hopper::v1::NO_RATE:
      return "no_rate";
    default:
      return "pending";
  }
}

}  // namespace wire

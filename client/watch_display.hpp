// What `hopper watch` shows. On a terminal: a live block with one line per running job (phase,
// discharged fraction, particle-steps/s) and an overall bar with the counts by state and an ETA,
// redrawn in place, with a permanent line for each job that ends. Otherwise: one plain line per
// event, for logs and pipes.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <ostream>
#include <string>

#include "hopper/v1/service.pb.h"

namespace hopper {

// A running job's phase as the progress lines write it: "fill", "discharge", or "starting" before
// its first step.
std::string phase_text(hopper::v1::Phase phase);

class WatchDisplay {
 public:
  WatchDisplay(std::map<std::int64_t, hopper::v1::Job> jobs, bool terminal, std::ostream& out);
  void on_event(const hopper::v1::Event& event);
  // Draws the final state (on a terminal) and leaves the cursor below it.
  void finish();

 private:
  struct Live {
    hopper::v1::JobState state = hopper::v1::QUEUED;
    hopper::v1::MetricSample sample;
    std::string worker;
    double running_since = 0;  // Unix s, from the event
  };
  std::string label(std::int64_t job_id) const;
  void print_plain(const hopper::v1::Event& event);
  void redraw(bool force);
  std::string overall_line() const;

  std::map<std::int64_t, hopper::v1::Job> jobs_;
  std::map<std::int64_t, Live> live_;
  bool terminal_;
  std::ostream& out_;
  int drawn_lines_ = 0;
  std::chrono::steady_clock::time_point last_draw_{};
  double finished_wall_s_ = 0;  // summed run times of the jobs that ended after running
  int finished_runs_ = 0;
  double latest_event_at_ = 0;
};

std::string job_parameters_text(const hopper::v1::Job& job);
std::string parameters_text(
    const google::protobuf::RepeatedPtrField<hopper::v1::Parameter>& parameters);
// One line on a point of a sweep with replicates by precision: its seeds, mean rate and interval
// against the target, and what was decided.
// A checkpoint stored, resumed from or refused, for the watch's log.
std::string checkpoint_event_text(const hopper::v1::CheckpointEvent& event);
std::string replicates_decision_text(const hopper::v1::ReplicatesDecision& decision);

}  // namespace hopper

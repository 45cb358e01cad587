#include "watch_display.hpp"

#include <algorithm>
#include <cstdio>

#include "number_text.hpp"
#include "wire/enum_text.hpp"
#include "wire/job_state.hpp"

namespace hopper {

std::string phase_text(v1::Phase phase) {
  return phase == v1::PHASE_UNSPECIFIED ? "starting" : wire::enum_text(phase);
}
namespace {

namespace v1 = hopper::v1;

double discharged_fraction(const v1::MetricSample& s) {
  return s.filled_mass_kg() > 0 ? s.discharged_mass_kg() / s.filled_mass_kg() : 0;
}

std::string duration_text(double seconds) {
  const int s = static_cast<int>(seconds + 0.5);
  char buffer[32];
  if (s >= 3600) {
    std::snprintf(buffer, sizeof buffer, "%dh%02dm", s / 3600, (s % 3600) / 60);
  } else if (s >= 60) {
    std::snprintf(buffer, sizeof buffer, "%dm%02ds", s / 60, s % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%ds", s);
  }
  return buffer;
}

}  // namespace

std::string parameters_text(const google::protobuf::RepeatedPtrField<v1::Parameter>& parameters) {
  std::string text;
  for (const auto& p : parameters) {
    if (!text.empty()) text += ", ";
    text += p.key();
    text += '=';
    text += parameter_text(p.key(), p.value(), 6);
  }
  return text;
}

std::string job_parameters_text(const v1::Job& job) {
  return parameters_text(job.parameters());
}

std::string replicates_decision_text(const v1::ReplicatesDecision& decision) {
  const v1::ReplicatePoint& point = decision.point();
  std::string text = "point [" + parameters_text(point.parameters()) +
                     "]: " + std::to_string(point.seeds_ended()) + " seeds ended, " +
                     std::to_string(point.rates()) + " with a rate";
  if (point.has_relative_ci95()) {
    text += ", mean " + text::significant(point.mean_rate_kg_s(), 4) + " kg/s +-" +
            text::significant(100 * point.relative_ci95(), 3) + "%";
  }
  text += " (target +-" + text::significant(100 * decision.target_relative_ci95(), 3) + "%): ";
  switch (point.outcome()) {
    case v1::REACHED:
      return text + "target reached";
    case v1::MAX_REACHED:
      return text + "the maximum of seeds ended short of the target";
    case v1::NO_RATE:
      return text + "no seed gave a rate (each jammed or failed): the point does not flow";
    default:
      return text + std::to_string(decision.seeds_added()) + " more seed" +
             (decision.seeds_added() == 1 ? "" : "s");
  }
}

std::string checkpoint_event_text(const v1::CheckpointEvent& event) {
  const v1::CheckpointInfo& c = event.checkpoint();
  const std::string where = "the checkpoint at " + wire::enum_text(c.phase()) +
                            " t=" + text::significant(c.time_s(), 4) + " s (step " +
                            std::to_string(c.step()) + ")";
  const std::string attempt = "attempt " + std::to_string(event.attempt());
  switch (event.kind()) {
    case v1::CheckpointEvent::STORED:
      return "stored " + where + ", " + text::significant(c.size_bytes() / 1e6, 3) + " MB (" +
             attempt + ")";
    case v1::CheckpointEvent::RESUMED:
      return "resumed from " + where + " (" + attempt + ")";
    case v1::CheckpointEvent::REFUSED:
      return "refused " + where + ": " + event.refusal() + "; starting at t = 0 (" + attempt + ")";
    default:
      return "checkpoint event of an unknown kind";
  }
}

WatchDisplay::WatchDisplay(std::map<std::int64_t, v1::Job> jobs, bool terminal, std::ostream& out)
    : jobs_(std::move(jobs)), terminal_(terminal), out_(out) {
  for (const auto& [id, job] : jobs_) live_[id].state = v1::QUEUED;
}

std::string WatchDisplay::label(std::int64_t job_id) const {
  const auto job = jobs_.find(job_id);
  std::string text = "job ";
  text += std::to_string(job_id);
  text += " [";
  if (job != jobs_.end()) text += job_parameters_text(job->second);
  text += ']';
  return text;
}

void WatchDisplay::print_plain(const v1::Event& event) {
  if (event.has_replicates()) {
    out_ << replicates_decision_text(event.replicates()) << '\n';
    return;
  }
  out_ << label(event.job_id()) << ": ";
  if (event.has_transition()) {
    const auto& t = event.transition();
    // A job's first transition comes from no state: it was just submitted.
    out_ << (t.from() == v1::JOB_STATE_UNSPECIFIED ? "submitted" : wire::job_state_name(t.from()))
         << " -> " << wire::job_state_name(t.to());
    if (!t.worker().empty()) out_ << " (" << t.worker() << ", attempt " << t.attempt() << ")";
    if (!t.error().empty()) out_ << ": " << t.error();
  } else if (event.has_checkpoint()) {
    out_ << checkpoint_event_text(event.checkpoint());
  } else {
    const auto& s = event.sample();
    out_ << wire::enum_text(s.phase()) << " t=" << text::significant(s.time_s(), 4) << " s, "
         << text::significant(100 * discharged_fraction(s), 3) << "% discharged, "
         << text::significant(s.particle_steps_per_s(), 3) << " particle-steps/s";
  }
  out_ << '\n';
}

void WatchDisplay::on_event(const v1::Event& event) {
  latest_event_at_ = std::max(latest_event_at_, event.at());
  Live& live = live_[event.job_id()];
  bool permanent_line = !terminal_;
  if (event.has_transition()) {
    const auto& t = event.transition();
    if (t.to() == v1::RUNNING) {
      live.running_since = event.at();
      live.worker = t.worker();
      live.sample.Clear();
    }
    if (wire::is_terminal(t.to())) {
      if (t.from() == v1::RUNNING) {
        finished_wall_s_ += event.at() - live.running_since;
        ++finished_runs_;
      }
      permanent_line = true;
    }
    live.state = t.to();
  } else if (event.has_sample()) {
    live.sample = event.sample();
  } else {
    permanent_line = true;
  }
  if (!terminal_) {
    print_plain(event);
    out_.flush();
    return;
  }
  if (permanent_line) {
    if (drawn_lines_ > 0) out_ << "\x1b[" << drawn_lines_ << "F\x1b[J";
    drawn_lines_ = 0;
    print_plain(event);
  }
  redraw(permanent_line);
}

std::string WatchDisplay::overall_line() const {
  std::map<v1::JobState, int> counts;
  for (const auto& [id, live] : live_) ++counts[live.state];
  const int total = static_cast<int>(live_.size());
  int done = 0;
  for (const auto& [state, n] : counts) {
    if (wire::is_terminal(state)) done += n;
  }
  constexpr int kBarWidth = 30;
  const int filled = total > 0 ? kBarWidth * done / total : 0;
  std::string line(1, '[');
  line.append(static_cast<std::size_t>(filled), '#');
  line.append(static_cast<std::size_t>(kBarWidth - filled), '.');
  line += "] ";
  line += std::to_string(done);
  line += '/';
  line += std::to_string(total);
  line += " done";
  for (const auto& [state, n] : counts) {
    line += ", ";
    line += std::to_string(n);
    line += ' ';
    line += wire::job_state_name(state);
  }
  const int running = counts.count(v1::RUNNING) ? counts.at(v1::RUNNING) : 0;
  // Held seeds may never run: the ETA is of the queued and running jobs, and says so.
  const int held = counts.count(v1::HELD) ? counts.at(v1::HELD) : 0;
  if (finished_runs_ > 0 && done + held < total) {
    // Remaining jobs at the mean run time so far, shared among the jobs running now.
    const double mean_s = finished_wall_s_ / finished_runs_;
    const double eta_s = mean_s * (total - done - held) / std::max(1, running);
    line += ", ETA ";
    line += duration_text(eta_s);
    if (held > 0) line += " before the held seeds";
  }
  return line;
}

void WatchDisplay::redraw(bool force) {
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_draw_ < std::chrono::milliseconds(200)) return;
  last_draw_ = now;
  if (drawn_lines_ > 0) out_ << "\x1b[" << drawn_lines_ << "F\x1b[J";
  drawn_lines_ = 0;
  for (const auto& [id, live] : live_) {
    if (live.state != v1::RUNNING) continue;
    out_ << "  " << label(id) << "  " << live.worker << "  " << phase_text(live.sample.phase())
         << "  " << text::significant(100 * discharged_fraction(live.sample), 3) << "%  "
         << text::significant(live.sample.particle_steps_per_s(), 3) << " p-s/s\n";
    ++drawn_lines_;
  }
  out_ << overall_line() << '\n';
  ++drawn_lines_;
  out_.flush();
}

void WatchDisplay::finish() {
  if (terminal_) redraw(true);
}

}  // namespace hopper

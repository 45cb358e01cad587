#include "wire/steady_rate.hpp"

#include <span>

#include "analysis/discharge_rate.hpp"

namespace wire {

hopper::v1::DischargeEvents discharge_events(const dem::RunResult& result) {
  hopper::v1::DischargeEvents events;
  events.mutable_exit_times_s()->Add(result.exit_times_s.begin(), result.exit_times_s.end());
  events.mutable_exit_masses_kg()->Add(result.exit_masses_kg.begin(), result.exit_masses_kg.end());
  return events;
}

void read_steady_rate(const hopper::v1::DischargeEvents& events, double window_start,
                      double window_end, hopper::v1::RunSummary& summary) {
  const auto rate = analysis::discharge_rate(
      std::span<const double>(events.exit_times_s().data(), events.exit_times_s().size()),
      std::span<const double>(events.exit_masses_kg().data(), events.exit_masses_kg().size()),
      window_start, window_end);
  if (rate) {
    summary.set_discharge_rate_kg_s(rate->rate_kg_s);
    summary.set_discharge_rate_standard_error_kg_s(rate->standard_error_kg_s);
    summary.set_rate_window_start_s(rate->window_start_s);
    summary.set_rate_window_end_s(rate->window_end_s);
    summary.set_rate_points(rate->points);
  } else {
    summary.clear_discharge_rate_kg_s();
    summary.clear_discharge_rate_standard_error_kg_s();
    summary.clear_rate_window_start_s();
    summary.clear_rate_window_end_s();
    summary.set_rate_points(0);
  }
}

}  // namespace wire

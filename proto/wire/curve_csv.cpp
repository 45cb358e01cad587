#include "wire/curve_csv.hpp"

#include <vector>

#include "text/number_text.hpp"

namespace wire {

std::string mass_csv(std::span<const dem::MassSample> samples) {
  std::string csv = "time_s,discharged_mass_kg,particles_left,bridges\n";
  for (const dem::MassSample& s : samples) {
    csv += text::shortest(s.time_s) + ',' + text::shortest(s.discharged_mass_kg) + ',' +
           std::to_string(s.particles_left) + ',' + std::to_string(s.bridges) + '\n';
  }
  return csv;
}

std::string curve_csv(const hopper::v1::RunSummary& summary) {
  std::vector<dem::MassSample> samples;
  samples.reserve(static_cast<std::size_t>(summary.curve_size()));
  for (const hopper::v1::CurvePoint& p : summary.curve()) {
    samples.push_back({p.time_s(), p.discharged_mass_kg(), p.particles_left(), p.bridges()});
  }
  return mass_csv(samples);
}

}  // namespace wire

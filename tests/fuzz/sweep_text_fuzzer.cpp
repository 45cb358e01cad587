// libFuzzer target: a sweep file's text, as `hopper submit` reads it, with its relative `scene`
// resolved in the project's scenes/ folder (so the shipped base scenes are reachable).
//
// Properties, beyond "no crash, leak, hang or undefined behaviour": a spec comes back exactly
// when there are no errors, and the jobs it counts are within the limit.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.hpp"
#include "sweep_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Small limits keep one input fast; the limit code is the same at any size.
  const wire::SweepLimits limits{.max_jobs = 64, .max_particles = 20000};
  const hopper::SweepFileResult result =
      hopper::read_sweep_text(text, "fuzz.sweep.yaml", HOPPER_SCENES_DIR, limits);
  FUZZ_CHECK(result.spec.has_value() == result.errors.empty());
  FUZZ_CHECK(result.jobs <= limits.max_jobs);
  if (result.spec) FUZZ_CHECK(result.jobs > 0);
  return 0;
}

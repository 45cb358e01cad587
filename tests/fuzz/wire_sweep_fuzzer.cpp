// libFuzzer target: a SweepSpec message's bytes as the server receives them in a SubmitSweep,
// expanded into jobs by the same code the server runs (wire::expand_sweep).
//
// Properties, beyond "no crash, leak, hang or undefined behaviour": jobs come back exactly when
// there are no errors, never more than the limit, and every job's scene is valid and hashed.
#include <google/protobuf/stubs/logging.h>

#include <cstddef>
#include <cstdint>

#include "fuzz_check.hpp"
#include "wire/sweep_expansion.hpp"

// Invalid UTF-8 in a string field makes the parse fail, as it does on the server; the library's
// log line for each such input would drown the fuzzer's own output.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  hopper::v1::SweepSpec spec;
  if (!spec.ParseFromArray(data, static_cast<int>(size))) return 0;
  const wire::SweepLimits limits{.max_jobs = 64, .max_particles = 20000};
  const wire::SweepExpansion expansion = wire::expand_sweep(spec, limits);
  FUZZ_CHECK(expansion.jobs.empty() == !expansion.errors.empty());
  FUZZ_CHECK(expansion.jobs.size() <= limits.max_jobs);
  for (const wire::ExpandedJob& job : expansion.jobs) {
    FUZZ_CHECK(job.scene_hash.size() == 64);
    FUZZ_CHECK(job.resolved.particles.count <= limits.max_particles);
  }
  return 0;
}

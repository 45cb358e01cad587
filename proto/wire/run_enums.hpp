// The solver's run status, end reason and phase as the wire's enums. Each maps by its text
// (dem::to_string against wire::enum_text), so no value is listed twice here.
#pragma once

#include "dem/simulation.hpp"
#include "hopper/v1/service.pb.h"
#include "wire/enum_text.hpp"

namespace wire {

// Throws std::logic_error where the solver names a value the proto lacks (run_enums_test checks
// every value).
hopper::v1::RunStatus to_proto(dem::RunStatus status);
hopper::v1::EndReason to_proto(dem::EndReason reason);
hopper::v1::Phase to_proto(dem::Phase phase);

}  // namespace wire

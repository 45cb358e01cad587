// The run status, end reason and phase as peers from before the enums sent them, and as schema 10
// stored them: text at the field numbers the enums replaced (RunSummary 1 and 2, MetricSample 1,
// CheckpointInfo 2), which a message now holds as unknown fields. Each function reads that text
// into the enum (wire/enum_text.hpp) and drops it; a message without it is left as it is. So a
// server accepts the workers of the release before (docs/service.md, Upgrades), and the store
// converts an older file with the same code.
#pragma once

#include "hopper/v1/service.pb.h"

namespace wire {

// True when the message held such text (and now holds the enum instead).
bool upgrade_text_enums(hopper::v1::RunSummary& summary);
bool upgrade_text_enums(hopper::v1::MetricSample& sample);
bool upgrade_text_enums(hopper::v1::CheckpointInfo& checkpoint);

}  // namespace wire

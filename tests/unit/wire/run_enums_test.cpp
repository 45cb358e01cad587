// The run status, end reason and phase on the wire: the proto lists the values, the solver's
// dem::to_string spells them, and wire::enum_text reads one as the other.
#include "wire/run_enums.hpp"

#include <gtest/gtest.h>

namespace {

namespace v1 = hopper::v1;

TEST(RunEnums, EverySolverValueHasTheWiresValueOfItsText) {
  for (dem::RunStatus s : {dem::RunStatus::completed, dem::RunStatus::jammed,
                           dem::RunStatus::diverged, dem::RunStatus::cancelled}) {
    EXPECT_EQ(wire::enum_text(wire::to_proto(s)), dem::to_string(s));
  }
  for (dem::EndReason r :
       {dem::EndReason::empty, dem::EndReason::mass_fraction, dem::EndReason::time_limit,
        dem::EndReason::flow_stopped, dem::EndReason::jammed, dem::EndReason::diverged,
        dem::EndReason::cancelled}) {
    EXPECT_EQ(wire::enum_text(wire::to_proto(r)), dem::to_string(r));
  }
  for (dem::Phase p : {dem::Phase::fill, dem::Phase::discharge}) {
    EXPECT_EQ(wire::enum_text(wire::to_proto(p)), dem::to_string(p));
  }
  // And the wire has no value the solver lacks, but the unspecified one.
  EXPECT_EQ(v1::RunStatus_descriptor()->value_count(), 1 + 4);
  EXPECT_EQ(v1::EndReason_descriptor()->value_count(), 1 + 7);
  EXPECT_EQ(v1::Phase_descriptor()->value_count(), 1 + 2);
}

TEST(RunEnums, TextIsTheNameWithoutTheEnumsPrefixInLowerCase) {
  EXPECT_EQ(wire::enum_text(v1::RUN_STATUS_JAMMED), "jammed");
  EXPECT_EQ(wire::enum_text(v1::END_REASON_FLOW_STOPPED), "flow_stopped");
  EXPECT_EQ(wire::enum_text(v1::PHASE_DISCHARGE), "discharge");
  EXPECT_EQ(wire::enum_text(v1::PHASE_UNSPECIFIED), "unspecified");
  EXPECT_EQ(wire::enum_text(static_cast<v1::RunStatus>(99)), "unknown");
  EXPECT_EQ(wire::enum_from_text<v1::EndReason>("mass_fraction"), v1::END_REASON_MASS_FRACTION);
  EXPECT_EQ(wire::enum_from_text<v1::Phase>("fill"), v1::PHASE_FILL);
  // Unknown text, and the unspecified value's, read as nothing.
  EXPECT_FALSE(wire::enum_from_text<v1::Phase>("settle"));
  EXPECT_FALSE(wire::enum_from_text<v1::Phase>("unspecified"));
  EXPECT_FALSE(wire::enum_from_text<v1::RunStatus>("COMPLETED"));
}

}  // namespace

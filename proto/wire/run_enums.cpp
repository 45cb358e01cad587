#include "wire/run_enums.hpp"

#include <stdexcept>
#include <string>

namespace wire {

namespace {

template <class Enum>
Enum by_text(const char* text) {
  if (const auto value = enum_from_text<Enum>(text)) return *value;
  throw std::logic_error(std::string("the wire has no ") +
                         google::protobuf::GetEnumDescriptor<Enum>()->name() + " '" + text + "'");
}

}  // namespace

hopper::v1::RunStatus to_proto(dem::RunStatus status) {
  return by_text<hopper::v1::RunStatus>(dem::to_string(status));
}
hopper::v1::EndReason to_proto(dem::EndReason reason) {
  return by_text<hopper::v1::EndReason>(dem::to_string(reason));
}
hopper::v1::Phase to_proto(dem::Phase phase) {
  return by_text<hopper::v1::Phase>(dem::to_string(phase));
}

}  // namespace wire

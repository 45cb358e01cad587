#include "wire/text_enums.hpp"

#include <google/protobuf/unknown_field_set.h>

#include <optional>
#include <string>

#include "wire/enum_text.hpp"

namespace wire {

namespace {

namespace v1 = hopper::v1;

// The text of the message's unknown length-delimited field `number`, removed from it; nothing
// when it has none.
std::optional<std::string> take_text(google::protobuf::Message& message, int number) {
  google::protobuf::UnknownFieldSet* unknown =
      message.GetReflection()->MutableUnknownFields(&message);
  std::optional<std::string> text;
  for (int i = 0; i < unknown->field_count(); ++i) {
    const google::protobuf::UnknownField& field = unknown->field(i);
    if (field.number() == number &&
        field.type() == google::protobuf::UnknownField::TYPE_LENGTH_DELIMITED) {
      text = field.length_delimited();
    }
  }
  if (text) unknown->DeleteByNumber(number);
  return text;
}

// The enum of the text; text it does not name stays unspecified (the handlers then refuse it).
template <class Enum>
Enum enum_of(const std::string& text) {
  return enum_from_text<Enum>(text).value_or(static_cast<Enum>(0));
}

}  // namespace

bool upgrade_text_enums(v1::RunSummary& summary) {
  const std::optional<std::string> status = take_text(summary, 1);
  const std::optional<std::string> end_reason = take_text(summary, 2);
  if (status) summary.set_status(enum_of<v1::RunStatus>(*status));
  if (end_reason) summary.set_end_reason(enum_of<v1::EndReason>(*end_reason));
  return status || end_reason;
}

bool upgrade_text_enums(v1::MetricSample& sample) {
  const std::optional<std::string> phase = take_text(sample, 1);
  if (phase) sample.set_phase(enum_of<v1::Phase>(*phase));
  return phase.has_value();
}

bool upgrade_text_enums(v1::CheckpointInfo& checkpoint) {
  const std::optional<std::string> phase = take_text(checkpoint, 2);
  if (phase) checkpoint.set_phase(enum_of<v1::Phase>(*phase));
  return phase.has_value();
}

}  // namespace wire

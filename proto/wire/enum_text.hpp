// The text of a protobuf enum value for people, logs and the store's columns: its name without
// the enum's prefix, in lower case (RUN_STATUS_JAMMED: "jammed", PHASE_FILL: "fill"), and back.
// The proto is then the one list of the values; the solver's dem::to_string spells the same
// words, and a unit test holds the two to one another (run_enums_test).
#pragma once

#include <google/protobuf/descriptor.h>
#include <google/protobuf/generated_enum_reflection.h>

#include <cctype>
#include <optional>
#include <string>
#include <string_view>

namespace wire {

namespace detail {
// "RunStatus" -> "RUN_STATUS_": the prefix protobuf's style gives an enum's values.
inline std::string value_prefix(std::string_view enum_name) {
  std::string prefix;
  for (std::size_t i = 0; i < enum_name.size(); ++i) {
    const char c = enum_name[i];
    if (i > 0 && std::isupper(static_cast<unsigned char>(c))) prefix += '_';
    prefix += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  return prefix + '_';
}
}  // namespace detail

// "unknown" for a number the enum does not name.
template <class Enum>
std::string enum_text(Enum value) {
  const google::protobuf::EnumDescriptor* type = google::protobuf::GetEnumDescriptor<Enum>();
  const google::protobuf::EnumValueDescriptor* named = type->FindValueByNumber(value);
  if (named == nullptr) return "unknown";
  std::string_view name = named->name();
  const std::string prefix = detail::value_prefix(type->name());
  if (name.substr(0, prefix.size()) == prefix) name.remove_prefix(prefix.size());
  std::string text;
  for (char c : name) text += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

// The value whose text is `text`; nothing for an unknown text or the unspecified value's.
template <class Enum>
std::optional<Enum> enum_from_text(std::string_view text) {
  const google::protobuf::EnumDescriptor* type = google::protobuf::GetEnumDescriptor<Enum>();
  for (int i = 0; i < type->value_count(); ++i) {
    const auto value = static_cast<Enum>(type->value(i)->number());
    if (type->value(i)->number() != 0 && enum_text(value) == text) return value;
  }
  return std::nullopt;
}

}  // namespace wire

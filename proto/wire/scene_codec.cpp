#include "wire/scene_codec.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <charconv>
#include <cmath>

#include "text/closest_name.hpp"
#include "text/number_text.hpp"

namespace wire {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

void flatten(const Message& message, const std::string& prefix, dem::RawScene& out) {
  const Reflection& reflection = *message.GetReflection();
  std::vector<const FieldDescriptor*> fields;
  reflection.ListFields(message, &fields);
  for (const FieldDescriptor* field : fields) {
    const std::string key = prefix.empty() ? field->name() : prefix + "." + field->name();
    switch (field->cpp_type()) {
      case FieldDescriptor::CPPTYPE_MESSAGE:
        flatten(reflection.GetMessage(message, field), key, out);
        break;
      case FieldDescriptor::CPPTYPE_DOUBLE:
        out[key] = text::shortest(reflection.GetDouble(message, field));
        break;
      case FieldDescriptor::CPPTYPE_INT64:
        out[key] = std::to_string(reflection.GetInt64(message, field));
        break;
      case FieldDescriptor::CPPTYPE_STRING:
        out[key] = reflection.GetString(message, field);
        break;
      default:
        break;  // scene.proto uses no other types (the parity test holds it to that)
    }
  }
}

void list_keys(const Descriptor& descriptor, const std::string& prefix,
               std::vector<std::string>& out) {
  for (int i = 0; i < descriptor.field_count(); ++i) {
    const FieldDescriptor& field = *descriptor.field(i);
    const std::string key = prefix.empty() ? field.name() : prefix + "." + field.name();
    if (field.cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      list_keys(*field.message_type(), key, out);
    } else {
      out.push_back(key);
    }
  }
}

// Sets one scalar field from text; returns the reason it could not, or an empty string.
std::string set_scalar(Message& message, const FieldDescriptor& field, const std::string& text) {
  const Reflection& reflection = *message.GetReflection();
  const char* first = text.data();
  const char* last = text.data() + text.size();
  switch (field.cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE: {
      double value = 0;
      const auto [ptr, ec] = std::from_chars(first, last, value);
      if (ec != std::errc() || ptr != last || !std::isfinite(value)) {
        return "'" + text + "' is not a finite number";
      }
      reflection.SetDouble(&message, &field, value);
      return {};
    }
    case FieldDescriptor::CPPTYPE_INT64: {
      std::int64_t whole = 0;
      const auto [ptr, ec] = std::from_chars(first, last, whole);
      if (ec != std::errc() || ptr != last) {
        double value = 0;
        const auto [real_end, real_ec] = std::from_chars(first, last, value);
        if (real_ec != std::errc() || real_end != last || value != std::floor(value) ||
            std::abs(value) > 9.007199254740992e15) {
          return "'" + text + "' is not a whole number";
        }
        whole = static_cast<std::int64_t>(value);
      }
      reflection.SetInt64(&message, &field, whole);
      return {};
    }
    case FieldDescriptor::CPPTYPE_STRING:
      reflection.SetString(&message, &field, text);
      return {};
    default:
      return "has no scalar value";
  }
}

}  // namespace

dem::RawScene scene_to_keys(const hopper::v1::Scene& scene) {
  dem::RawScene keys;
  flatten(scene, "", keys);
  return keys;
}

std::vector<dem::FieldError> scene_from_keys(const dem::RawScene& keys, hopper::v1::Scene& scene) {
  std::vector<dem::FieldError> errors;
  for (const auto& [key, text] : keys) {
    Message* message = &scene;
    std::string::size_type start = 0;
    const FieldDescriptor* field = nullptr;
    while (true) {
      const auto dot = key.find('.', start);
      const std::string part = key.substr(start, dot == std::string::npos ? dot : dot - start);
      field = message->GetDescriptor()->FindFieldByName(part);
      if (field == nullptr) break;
      if (dot == std::string::npos) break;
      if (field->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE) {
        field = nullptr;
        break;
      }
      message = message->GetReflection()->MutableMessage(message, field);
      start = dot + 1;
    }
    if (field == nullptr || field->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      errors.push_back({key, "unknown key" + text::did_you_mean(key, scene_wire_keys())});
      continue;
    }
    if (std::string reason = set_scalar(*message, *field, text); !reason.empty()) {
      errors.push_back({key, reason});
    }
  }
  return errors;
}

dem::SceneParseResult parse_wire_scene(const hopper::v1::Scene& scene) {
  return dem::parse_scene(scene_to_keys(scene));
}

std::vector<std::string> scene_wire_keys() {
  std::vector<std::string> keys;
  list_keys(*hopper::v1::Scene::descriptor(), "", keys);
  return keys;
}

}  // namespace wire

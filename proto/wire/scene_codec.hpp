// The one converter between the wire's Scene message and the solver's scene keys.
//
// The proto's field names are the scene keys' path components (proto/hopper/v1/scene.proto), so
// the conversion walks the message by reflection and needs no per-field code: a new scene key is
// a new schema row in dem/src/scene_schema.cpp plus a new proto field, and a unit test fails when
// the two disagree. Validation is the solver's own (dem::parse_scene) on the flattened keys.
#pragma once

#include <string>
#include <vector>

#include "dem/scene.hpp"
#include "hopper/v1/scene.pb.h"

namespace wire {

// Every field set in the message, as dotted key -> text; numbers in their shortest exact form,
// so parsing the text gives back the same double.
dem::RawScene scene_to_keys(const hopper::v1::Scene& scene);

// Sets the message's fields from dotted keys. A key that names no field, or whose text does not
// read as the field's type, is reported (key and reason) and skipped; ranges are not checked here.
std::vector<dem::FieldError> scene_from_keys(const dem::RawScene& keys, hopper::v1::Scene& scene);

// Validates a scene from the wire with the solver's schema.
dem::SceneParseResult parse_wire_scene(const hopper::v1::Scene& scene);

// The dotted key of every scalar field of Scene, in declaration order.
std::vector<std::string> scene_wire_keys();

}  // namespace wire

// libFuzzer target: a Scene message's bytes as the server receives them in a SubmitSweep, through
// the one converter between the wire and the solver's keys (wire::parse_wire_scene).
//
// Properties, beyond "no crash, leak, hang or undefined behaviour":
// - the keys of a message read back into a message give the same keys, except the non-finite
//   numbers, which the converter refuses (and names);
// - a message with a non-finite number never becomes a scene;
// - a scene comes back exactly when there are no errors.
#include <google/protobuf/stubs/logging.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "fuzz_check.hpp"
#include "wire/scene_codec.hpp"
#include "wire/scene_hash.hpp"

// Invalid UTF-8 in a string field makes the parse fail, as it does on the server; the library's
// log line for each such input would drown the fuzzer's own output.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  hopper::v1::Scene message;
  if (!message.ParseFromArray(data, static_cast<int>(size))) return 0;

  const dem::RawScene keys = wire::scene_to_keys(message);
  hopper::v1::Scene again;
  dem::RawScene readable = keys;
  const std::vector<dem::FieldError> refused = wire::scene_from_keys(keys, again);
  for (const dem::FieldError& e : refused) {
    FUZZ_CHECK(readable.contains(e.key));
    FUZZ_CHECK(!std::isfinite(std::strtod(readable.at(e.key).c_str(), nullptr)));
    readable.erase(e.key);
  }
  FUZZ_CHECK(wire::scene_to_keys(again) == readable);

  const dem::SceneParseResult parsed = wire::parse_wire_scene(message);
  FUZZ_CHECK(parsed.scene.has_value() == parsed.errors.empty());
  if (!refused.empty()) FUZZ_CHECK(!parsed.scene.has_value());
  if (parsed.scene) FUZZ_CHECK(wire::scene_hash(*parsed.scene).size() == 64);
  return 0;
}

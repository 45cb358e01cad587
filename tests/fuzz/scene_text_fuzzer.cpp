// libFuzzer target: a scene file's text, as `hopper run` and `hopper submit` read it.
//
// Properties, beyond "no crash, leak, hang or undefined behaviour":
// - a scene comes back exactly when there are no errors;
// - a valid scene survives the trip a submitted scene takes (keys -> wire message -> the
//   server's parse) with the same scene hash, so the client and the server agree on what runs.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.hpp"
#include "scene_file.hpp"
#include "wire/scene_codec.hpp"
#include "wire/scene_hash.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const hopper::SceneFileResult result = hopper::read_scene_text(text, "fuzz.yaml");
  FUZZ_CHECK(result.scene.has_value() == result.errors.empty());
  if (!result.scene) return 0;

  const hopper::SceneKeys keys = hopper::read_scene_keys(text, "fuzz.yaml");
  hopper::v1::Scene message;
  FUZZ_CHECK(wire::scene_from_keys(keys.keys, message).empty());
  const dem::SceneParseResult on_server = wire::parse_wire_scene(message);
  FUZZ_CHECK(on_server.scene.has_value());
  FUZZ_CHECK(wire::scene_hash(*on_server.scene) == wire::scene_hash(*result.scene));
  return 0;
}

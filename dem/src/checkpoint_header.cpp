#include "checkpoint_header.hpp"

#include <cstdint>

#include "dem/version.hpp"
#include "state_io.hpp"

namespace dem {
namespace {

constexpr char kMagic[8] = {'H', 'O', 'P', 'P', 'E', 'R', 'C', 'P'};
constexpr std::uint32_t kFormat = 1;
constexpr std::uint32_t kByteOrderMark = 0x01020304;

std::uint64_t scene_fingerprint(const Scene& scene) {
  return fnv1a_64(canonical_scene_text(scene));
}

}  // namespace

std::string checkpoint_header(const Scene& scene, int threads, std::string_view state) {
  StateWriter header;
  header.bytes().append(kMagic, sizeof kMagic);
  header.value(kFormat);
  header.value(kByteOrderMark);
  header.text(solver_version());
  header.value(scene_fingerprint(scene));
  header.value<std::int32_t>(threads);
  header.value(fnv1a_64(state));
  return std::move(header.bytes());
}

CheckedCheckpoint check_checkpoint_header(std::string_view bytes, const Scene& scene, int threads) {
  auto refuse = [](std::string why) { return CheckedCheckpoint{{}, std::move(why)}; };
  try {
    StateReader in(bytes);
    std::string magic(sizeof kMagic, '\0');
    for (char& c : magic) c = in.value<char>();
    if (magic != std::string_view(kMagic, sizeof kMagic)) return refuse("not a hopper checkpoint");
    if (const auto format = in.value<std::uint32_t>(); format != kFormat) {
      return refuse("checkpoint format " + std::to_string(format) + ", this solver reads format " +
                    std::to_string(kFormat));
    }
    if (in.value<std::uint32_t>() != kByteOrderMark) {
      return refuse("the checkpoint was written on a host of the other byte order");
    }
    if (const std::string version = in.text(); version != solver_version()) {
      return refuse("the checkpoint was written by solver " + quoted_for_message(version) +
                    ", this is solver " + solver_version());
    }
    if (in.value<std::uint64_t>() != scene_fingerprint(scene)) {
      return refuse("the checkpoint belongs to another scene");
    }
    if (const auto written = in.value<std::int32_t>(); written != threads) {
      return refuse("the checkpoint was written by a run on " + std::to_string(written) +
                    " threads, this run has " + std::to_string(threads) +
                    " (the bits depend on the count)");
    }
    const auto checksum = in.value<std::uint64_t>();
    const std::string_view state = bytes.substr(bytes.size() - in.remaining());
    if (fnv1a_64(state) != checksum) return refuse("the checkpoint is corrupt (checksum)");
    return {state, std::nullopt};
  } catch (const CorruptState& e) {
    return refuse(std::string("the checkpoint is corrupt: ") + e.what());
  }
}

}  // namespace dem

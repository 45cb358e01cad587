#include "wire/scene_hash.hpp"

#include <openssl/evp.h>

#include <stdexcept>

namespace wire {

std::string sha256_hex(std::string_view bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(), nullptr) != 1) {
    throw std::runtime_error("SHA-256 failed");
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(2 * length);
  for (unsigned int i = 0; i < length; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 0xf];
  }
  return hex;
}

std::string scene_hash(const dem::Scene& scene) {
  return sha256_hex(dem::canonical_scene_text(scene));
}

std::string run_hash(const dem::Scene& scene) {
  dem::Scene run = scene;
  run.discharge.steady_window_start = 0;
  run.discharge.steady_window_end = 1;
  // The prefix keeps the two key spaces apart: no run hash equals a scene hash.
  return sha256_hex("run\n" + dem::canonical_scene_text(run));
}

}  // namespace wire

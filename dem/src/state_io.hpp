// The solver's state as bytes, for checkpoints (dem/simulation.hpp): values in the host's own
// representation (the header records the byte order, and a reader of the other order refuses
// it), so that a double comes back to the bit. A reader never trusts a length: every read is
// bounded by what is left, and a short or malformed state throws CorruptState.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace dem {

struct CorruptState : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class StateWriter {
 public:
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void vector(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    value<std::uint64_t>(v.size());
    bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void vector(const std::vector<bool>& v) {
    value<std::uint64_t>(v.size());
    for (bool b : v) flag(b);
  }
  // A bool as one byte, 0 or 1: reading a bool's own bytes back from damaged state is undefined.
  void flag(bool b) { value<std::uint8_t>(b ? 1 : 0); }
  void text(std::string_view s) {
    value<std::uint64_t>(s.size());
    bytes_.append(s);
  }
  // One field of a state, written so that StateReader::field reads it back: a state's writer and
  // reader can be one list of field() calls, walked with either.
  template <class T>
  void field(const T& v) {
    value(v);
  }
  void field(bool b) { flag(b); }
  template <class T>
  void field(const std::vector<T>& v) {
    vector(v);
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

class StateReader {
 public:
  explicit StateReader(std::string_view bytes) : rest_(bytes) {}

  template <class T>
  T value() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    std::memcpy(&v, take(sizeof(T)), sizeof(T));
    return v;
  }
  template <class T>
  void vector(std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::size_t count = length(sizeof(T));
    v.resize(count);
    if (count > 0) std::memcpy(v.data(), take(count * sizeof(T)), count * sizeof(T));
  }
  void vector(std::vector<bool>& v) {
    const std::size_t count = length(1);
    v.resize(count);
    for (std::size_t i = 0; i < count; ++i) v[i] = flag();
  }
  bool flag() { return value<std::uint8_t>() != 0; }
  std::string text() {
    const std::size_t count = length(1);
    return std::string(take(count), count);
  }
  template <class T>
  void field(T& v) {
    v = value<T>();
  }
  void field(bool& b) { b = flag(); }
  template <class T>
  void field(std::vector<T>& v) {
    vector(v);
  }
  std::size_t remaining() const { return rest_.size(); }

 private:
  // A count of elements of `size` bytes that the rest can hold.
  std::size_t length(std::size_t size) {
    const auto count = value<std::uint64_t>();
    if (count > rest_.size() / size) throw CorruptState("a length runs past the end of the state");
    return static_cast<std::size_t>(count);
  }
  const char* take(std::size_t n) {
    if (n > rest_.size()) throw CorruptState("the state ends early");
    const char* start = rest_.data();
    rest_.remove_prefix(n);
    return start;
  }
  std::string_view rest_;
};

// FNV-1a, 64 bits: detects the accidental corruption of a stored checkpoint (any single flipped
// bit, any truncation), not tampering, which the service's authentication keeps out.
inline std::uint64_t fnv1a_64(std::string_view bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 0x100000001b3ull;
  }
  return hash;
}

}  // namespace dem

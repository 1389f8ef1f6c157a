#pragma once

// 64-bit FNV-1a: the one non-cryptographic hash of the project (run names
// into the validation split, lightmap cache keys and checksums). Same bytes
// -> same hash on every platform.

#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>

namespace monofrontier {

class Fnv1a {
 public:
  static constexpr uint64_t kOffset = 14695981039346656037ull;
  static constexpr uint64_t kPrime = 1099511628211ull;

  void Add(const void* data, size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; ++i) {
      hash_ ^= p[i];
      hash_ *= kPrime;
    }
  }
  void Add(const std::string& text) {
    Add(static_cast<uint64_t>(text.size()));
    Add(text.data(), text.size());
  }
  // The value's bytes as laid out in memory (callers hash fixed-size
  // integers and IEEE doubles/floats).
  template <typename T>
  void Add(const T& value) {
    static_assert(std::is_arithmetic_v<T>, "hash plain numbers");
    Add(&value, sizeof(T));
  }
  uint64_t value() const { return hash_; }

 private:
  uint64_t hash_ = kOffset;
};

// FNV-1a of the bytes of `text` (no length prefix).
inline uint64_t Fnv1a64(const std::string& text) {
  Fnv1a h;
  h.Add(text.data(), text.size());
  return h.value();
}

}  // namespace monofrontier

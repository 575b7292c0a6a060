// The byte buffers of firefleet's binary files (model files, world and training checkpoints) and
// the FNV-1a 64 hash that checks them (and makes the forest digest). Values are written in the
// host's byte order, little-endian on every supported host (x86-64, aarch64).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "runtime/core/check.h"

namespace firefleet::core {

inline constexpr std::uint64_t kFnv1a64Basis = 0xcbf29ce484222325ULL;
inline constexpr std::uint64_t kFnv1a64Prime = 0x100000001b3ULL;

// One byte into an FNV-1a 64 hash.
constexpr std::uint64_t Fnv1a64Mix(std::uint64_t hash, std::uint8_t byte) {
  return (hash ^ byte) * kFnv1a64Prime;
}

// FNV-1a 64 of `bytes`, continuing from `hash`.
inline std::uint64_t Fnv1a64(std::span<const std::uint8_t> bytes,
                             std::uint64_t hash = kFnv1a64Basis) {
  for (const std::uint8_t b : bytes) hash = Fnv1a64Mix(hash, b);
  return hash;
}

// Appends values to a growing byte vector.
class ByteWriter {
 public:
  template <typename T>
  void Put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    PutRaw(&value, sizeof(T));
  }
  void PutRaw(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    bytes_.insert(bytes_.end(), b, b + n);
  }
  // A length (u64) and the floats.
  void PutFloats(std::span<const float> v) {
    Put<std::uint64_t>(v.size());
    PutRaw(v.data(), v.size_bytes());
  }
  std::vector<std::uint8_t>& bytes() { return bytes_; }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

// Reads values from a byte span, checking every read against its end: a short read throws
// firefleet::Error "<name>: truncated (N bytes) while reading <what> at byte P".
class ByteReader {
 public:
  ByteReader(std::span<const std::uint8_t> bytes, std::string name)
      : bytes_(bytes), name_(std::move(name)) {}
  template <typename T>
  T Get(const char* what = "a value") {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    GetRaw(&value, sizeof(T), what);
    return value;
  }
  void GetRaw(void* p, std::size_t n, const char* what = "bytes") {
    FIREFLEET_THROW_UNLESS(n <= bytes_.size() - pos_, name_, ": truncated (", bytes_.size(),
                           " bytes) while reading ", what, " at byte ", pos_);
    std::memcpy(p, bytes_.data() + pos_, n);
    pos_ += n;
  }
  // What ByteWriter::PutFloats wrote, into `v`, whose size it must have.
  void GetFloats(std::span<float> v, const char* what = "floats") {
    const auto n = Get<std::uint64_t>(what);
    FIREFLEET_THROW_UNLESS(n == v.size(), name_, ": ", n, " ", what, " where ", v.size(),
                           " were expected (a different configuration?)");
    GetRaw(v.data(), v.size_bytes(), what);
  }
  std::size_t pos() const { return pos_; }
  const std::string& name() const { return name_; }

 private:
  std::span<const std::uint8_t> bytes_;
  std::string name_;
  std::size_t pos_ = 0;
};

}  // namespace firefleet::core

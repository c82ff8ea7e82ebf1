#pragma once

// Ids unique across sessions (maplab's unique-id idea): 128 random bits, so two maps built on
// different robots on different days can be joined without renumbering. With 1e9 ids in one map
// the chance that any two collide is about n^2 / 2^129 ~ 1e-21; the consistency check and
// JoinMaps still reject a collision instead of trusting the odds. Ids come from an IdGenerator the
// caller owns and passes in: no static counters (STYLE.md). The all-zero id means "none".

#include <compare>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <string_view>

#include "shared/core/status.h"

namespace longmap::map {

template <typename Tag>
class Id {
 public:
  constexpr Id() = default;
  constexpr Id(uint64_t hi, uint64_t lo) : hi_(hi), lo_(lo) {}

  constexpr bool valid() const { return hi_ != 0 || lo_ != 0; }
  constexpr uint64_t hi() const { return hi_; }
  constexpr uint64_t lo() const { return lo_; }

  // 32 lowercase hex digits, hi first: the form the CLI prints and accepts.
  std::string Hex() const {
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string s(32, '0');
    for (int i = 0; i < 16; ++i) {
      s[15 - i] = kDigits[(hi_ >> (4 * i)) & 0xf];
      s[31 - i] = kDigits[(lo_ >> (4 * i)) & 0xf];
    }
    return s;
  }
  static core::Expected<Id> FromHex(std::string_view hex) {
    if (hex.size() != 32) {
      return core::InvalidArgument("id '" + std::string(hex) + "': expected 32 hex digits");
    }
    uint64_t parts[2] = {0, 0};
    for (size_t i = 0; i < 32; ++i) {
      const char c = hex[i];
      int v = -1;
      if (c >= '0' && c <= '9') v = c - '0';
      if (c >= 'a' && c <= 'f') v = c - 'a' + 10;
      if (c >= 'A' && c <= 'F') v = c - 'A' + 10;
      if (v < 0) return core::InvalidArgument("id '" + std::string(hex) + "': not a hex digit");
      parts[i / 16] = (parts[i / 16] << 4) | static_cast<uint64_t>(v);
    }
    return Id(parts[0], parts[1]);
  }

  friend constexpr auto operator<=>(const Id&, const Id&) = default;

 private:
  uint64_t hi_ = 0;
  uint64_t lo_ = 0;
};

struct MissionIdTag {};
struct VertexIdTag {};
struct LandmarkIdTag {};
struct EdgeIdTag {};
using MissionId = Id<MissionIdTag>;
using VertexId = Id<VertexIdTag>;
using LandmarkId = Id<LandmarkIdTag>;
using EdgeId = Id<EdgeIdTag>;

// Random 128-bit ids from xoshiro256** (Blackman & Vigna 2018), seeded through splitmix64. A fixed
// seed gives reproducible maps in tests; FromEntropy() is for real sessions, where two robots must
// never draw the same ids.
class IdGenerator {
 public:
  explicit IdGenerator(uint64_t seed) {
    for (uint64_t& s : state_) s = SplitMix64(&seed);
  }
  static IdGenerator FromEntropy() {
    std::random_device device;
    const uint64_t seed = (static_cast<uint64_t>(device()) << 32) ^ device();
    IdGenerator generator(seed);
    // Mix in more entropy than one 64-bit seed carries: 256 bits of state from the device.
    for (uint64_t& s : generator.state_) s ^= (static_cast<uint64_t>(device()) << 32) ^ device();
    if ((generator.state_[0] | generator.state_[1] | generator.state_[2] | generator.state_[3]) == 0) {
      generator.state_[0] = 1;  // xoshiro's one forbidden state
    }
    return generator;
  }

  template <typename IdType>
  IdType Next() {
    while (true) {
      const uint64_t hi = NextU64();
      const uint64_t lo = NextU64();
      if (hi != 0 || lo != 0) return IdType(hi, lo);
    }
  }

  uint64_t NextU64() {
    // xoshiro256**: result = rotl(s1 * 5, 7) * 9, then the linear state update.
    const uint64_t result = Rotl(state_[1] * 5, 7) * 9;
    const uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = Rotl(state_[3], 45);
    return result;
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static uint64_t SplitMix64(uint64_t* x) {
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  uint64_t state_[4];
};

}  // namespace longmap::map

// Ids are random, so folding the halves is already a good hash.
template <typename Tag>
struct std::hash<longmap::map::Id<Tag>> {
  size_t operator()(const longmap::map::Id<Tag>& id) const noexcept {
    return static_cast<size_t>(id.hi() ^ (id.lo() * 0x9e3779b97f4a7c15ULL));
  }
};

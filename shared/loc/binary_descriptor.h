#pragma once

// A 512-bit BRISK descriptor (OpenCV's BRISK: 64 bytes) and the two operations retrieval needs on
// it: the Hamming distance and the unpacking into 0/1 floats that the projection (descriptor_
// projection.h) multiplies. Bit i is bit (i % 8) of byte i / 8, as OpenCV packs them.
//
// Hamming distance is the inner loop of matching. Debian's compilers target baseline x86-64,
// where __builtin_popcountll becomes a ~15-instruction bit trick; the POPCNT instruction (every
// x86-64 CPU since 2008, x86-64-v2) does it in one. We cannot use -march=native (STYLE.md), so the
// hot loops are compiled twice, once inside __attribute__((target("popcnt"))) functions, and
// HasHardwarePopcount() picks one at run time. On non-x86 targets the builtin is already native.

#include <array>
#include <cstdint>
#include <span>

#include <Eigen/Core>

namespace longmap::loc {

inline constexpr int kDescriptorBytes = 64;
inline constexpr int kDescriptorBits = 8 * kDescriptorBytes;
inline constexpr int kDescriptorWords = kDescriptorBytes / 8;

// 8-byte aligned so that a descriptor is read as eight uint64 words.
struct alignas(8) Descriptor {
  std::array<uint8_t, kDescriptorBytes> bytes{};

  bool Bit(int i) const { return (bytes[i >> 3] >> (i & 7)) & 1u; }
  void SetBit(int i, bool value) {
    const uint8_t mask = static_cast<uint8_t>(1u << (i & 7));
    bytes[i >> 3] = value ? (bytes[i >> 3] | mask) : (bytes[i >> 3] & ~mask);
  }
  bool operator==(const Descriptor&) const = default;
};
static_assert(sizeof(Descriptor) == kDescriptorBytes);

using DescriptorBits = Eigen::Matrix<float, kDescriptorBits, 1>;

// Bits as 0/1 floats, no centring (the projection is learned on the same 0/1 vectors).
DescriptorBits UnpackBits(const Descriptor& d);
// Row j of `out` (n x 512, row-major friendly for batched products) = bits of descriptors[j].
void UnpackBits(std::span<const Descriptor> descriptors,
                Eigen::Matrix<float, Eigen::Dynamic, kDescriptorBits, Eigen::RowMajor>* out);

// True when the CPU has POPCNT (checked once, then cached; the answer cannot change).
bool HasHardwarePopcount();

// Portable Hamming distance (in [0, 512]); fine outside hot loops.
int HammingDistance(const Descriptor& a, const Descriptor& b);

// distances[i] = Hamming(query, candidates[i]), the loop retrieval runs per candidate list;
// dispatches to the POPCNT build when the CPU has it.
void HammingDistances(const Descriptor& query, std::span<const Descriptor> candidates,
                      std::span<uint16_t> distances);

// Second moments of bits, for learning the projection: (*counts)(a, b) += the number of
// descriptors[indices[i]] with bits a and b both set (512 x 512, symmetric), (*ones)(a) += the
// number with bit a set. Bit-sliced: the descriptors are transposed into one bit column per bit
// and each entry is a popcount of an AND, 64 descriptors per instruction, so 1M descriptors take
// ~1 s instead of the ~60 s of a float GEMM on unpacked bits.
void AccumulateBitCooccurrence(std::span<const Descriptor> descriptors,
                               std::span<const int64_t> indices, Eigen::MatrixXd* counts,
                               Eigen::VectorXd* ones);

}  // namespace longmap::loc

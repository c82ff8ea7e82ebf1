#include "shared/loc/binary_descriptor.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "shared/core/check.h"

namespace longmap::loc {
namespace {

// The body is always inlined into the two wrappers below, so inside the target("popcnt") one the
// builtin expands to the POPCNT instruction.
[[gnu::always_inline]] inline int HammingBody(const Descriptor& a, const Descriptor& b) {
  uint64_t wa[kDescriptorWords];
  uint64_t wb[kDescriptorWords];
  std::memcpy(wa, a.bytes.data(), kDescriptorBytes);
  std::memcpy(wb, b.bytes.data(), kDescriptorBytes);
  int d = 0;
  for (int w = 0; w < kDescriptorWords; ++w) d += __builtin_popcountll(wa[w] ^ wb[w]);
  return d;
}

[[gnu::always_inline]] inline void DistancesBody(const Descriptor& query,
                                                 std::span<const Descriptor> candidates,
                                                 std::span<uint16_t> distances) {
  for (size_t i = 0; i < candidates.size(); ++i) {
    distances[i] = static_cast<uint16_t>(HammingBody(query, candidates[i]));
  }
}

#if defined(__x86_64__)
__attribute__((target("popcnt"))) void DistancesPopcnt(const Descriptor& query,
                                                        std::span<const Descriptor> candidates,
                                                        std::span<uint16_t> distances) {
  DistancesBody(query, candidates, distances);
}
#endif

void DistancesGeneric(const Descriptor& query, std::span<const Descriptor> candidates,
                      std::span<uint16_t> distances) {
  DistancesBody(query, candidates, distances);
}

// 16384 descriptors per chunk: the 512 bit columns of 256 words (1 MB) stay in L2 while every
// pair of columns is ANDed.
constexpr int kChunkWords = 256;
constexpr int kChunkDescriptors = 64 * kChunkWords;

[[gnu::always_inline]] inline void PairCountsBody(const uint64_t* columns, int words,
                                                  int64_t* counts) {
  for (int a = 0; a < kDescriptorBits; ++a) {
    const uint64_t* ca = columns + static_cast<size_t>(a) * kChunkWords;
    for (int b = a; b < kDescriptorBits; ++b) {
      const uint64_t* cb = columns + static_cast<size_t>(b) * kChunkWords;
      int64_t s = 0;
      for (int w = 0; w < words; ++w) s += __builtin_popcountll(ca[w] & cb[w]);
      counts[a * kDescriptorBits + b] += s;
    }
  }
}

#if defined(__x86_64__)
__attribute__((target("popcnt"))) void PairCountsPopcnt(const uint64_t* columns, int words,
                                                         int64_t* counts) {
  PairCountsBody(columns, words, counts);
}
#endif

void PairCountsGeneric(const uint64_t* columns, int words, int64_t* counts) {
  PairCountsBody(columns, words, counts);
}

}  // namespace

void AccumulateBitCooccurrence(std::span<const Descriptor> descriptors,
                               std::span<const int64_t> indices, Eigen::MatrixXd* counts,
                               Eigen::VectorXd* ones) {
  LONGMAP_CHECK(counts->rows() == kDescriptorBits && counts->cols() == kDescriptorBits,
                "counts must be 512 x 512");
  LONGMAP_CHECK(ones->size() == kDescriptorBits, "ones must have 512 entries");
  std::vector<uint64_t> columns(static_cast<size_t>(kDescriptorBits) * kChunkWords);
  std::vector<int64_t> upper(static_cast<size_t>(kDescriptorBits) * kDescriptorBits, 0);
  std::vector<int64_t> bit_counts(kDescriptorBits, 0);
  for (size_t start = 0; start < indices.size(); start += kChunkDescriptors) {
    const size_t n = std::min(indices.size() - start, static_cast<size_t>(kChunkDescriptors));
    const int words = static_cast<int>((n + 63) / 64);
    std::fill(columns.begin(), columns.end(), 0);
    for (size_t p = 0; p < n; ++p) {
      uint64_t w[kDescriptorWords];
      std::memcpy(w, descriptors[indices[start + p]].bytes.data(), kDescriptorBytes);
      const uint64_t mask = 1ull << (p & 63);
      for (int k = 0; k < kDescriptorWords; ++k) {
        for (uint64_t v = w[k]; v != 0; v &= v - 1) {
          const int bit = 64 * k + __builtin_ctzll(v);
          columns[static_cast<size_t>(bit) * kChunkWords + (p >> 6)] |= mask;
          ++bit_counts[bit];
        }
      }
    }
#if defined(__x86_64__)
    if (HasHardwarePopcount()) {
      PairCountsPopcnt(columns.data(), words, upper.data());
      continue;
    }
#endif
    PairCountsGeneric(columns.data(), words, upper.data());
  }
  for (int a = 0; a < kDescriptorBits; ++a) {
    (*ones)(a) += static_cast<double>(bit_counts[a]);
    for (int b = a; b < kDescriptorBits; ++b) {
      const double v = static_cast<double>(upper[a * kDescriptorBits + b]);
      (*counts)(a, b) += v;
      if (b != a) (*counts)(b, a) += v;
    }
  }
}

DescriptorBits UnpackBits(const Descriptor& d) {
  DescriptorBits bits;
  for (int i = 0; i < kDescriptorBits; ++i) bits[i] = d.Bit(i) ? 1.0f : 0.0f;
  return bits;
}

void UnpackBits(std::span<const Descriptor> descriptors,
                Eigen::Matrix<float, Eigen::Dynamic, kDescriptorBits, Eigen::RowMajor>* out) {
  out->resize(static_cast<Eigen::Index>(descriptors.size()), kDescriptorBits);
  for (size_t j = 0; j < descriptors.size(); ++j) {
    float* row = out->row(static_cast<Eigen::Index>(j)).data();
    const auto& bytes = descriptors[j].bytes;
    for (int byte = 0; byte < kDescriptorBytes; ++byte) {
      for (int bit = 0; bit < 8; ++bit) row[8 * byte + bit] = static_cast<float>((bytes[byte] >> bit) & 1u);
    }
  }
}

bool HasHardwarePopcount() {
#if defined(__x86_64__)
  static const bool has_popcnt = __builtin_cpu_supports("popcnt");
  return has_popcnt;
#else
  return true;
#endif
}

int HammingDistance(const Descriptor& a, const Descriptor& b) { return HammingBody(a, b); }

void HammingDistances(const Descriptor& query, std::span<const Descriptor> candidates,
                      std::span<uint16_t> distances) {
  LONGMAP_CHECK(distances.size() >= candidates.size(), "distance buffer too small");
#if defined(__x86_64__)
  if (HasHardwarePopcount()) {
    DistancesPopcnt(query, candidates, distances);
    return;
  }
#endif
  DistancesGeneric(query, candidates, distances);
}

}  // namespace longmap::loc

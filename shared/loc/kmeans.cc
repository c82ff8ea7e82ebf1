#include "shared/loc/kmeans.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "shared/core/check.h"
#include "shared/core/random.h"

namespace longmap::loc {

Codebook::Codebook(int dimension, int num_words, std::vector<float> centers_soa)
    : dimension_(dimension), num_words_(num_words), centers_soa_(std::move(centers_soa)) {
  LONGMAP_CHECK(dimension_ > 0 && num_words_ > 0, "empty codebook");
  LONGMAP_CHECK(num_words_ <= kMaxCodebookWords, "codebook too large");
  LONGMAP_CHECK(centers_soa_.size() == static_cast<size_t>(dimension_) * num_words_,
                "codebook size mismatch");
}

namespace {

// The running selection of NearestWords: words[0, size) sorted by (distance bits, word). The
// bits of non-negative floats order like the floats, and a NaN sorts last, as a packed key would.
struct Selection {
  int* words;
  float* distances;
  int count;
  int size = 0;

  // Words arrive in increasing index, so a tie goes after the equal distances already held.
  void Offer(float d, int w) {
    const uint32_t bits = std::bit_cast<uint32_t>(d);
    if (size == count && bits >= std::bit_cast<uint32_t>(distances[count - 1])) return;
    int pos = size == count ? count - 1 : size++;
    while (pos > 0 && std::bit_cast<uint32_t>(distances[pos - 1]) > bits) {
      words[pos] = words[pos - 1];
      distances[pos] = distances[pos - 1];
      --pos;
    }
    words[pos] = w;
    distances[pos] = d;
  }
  // Every distance that can still enter is <= this (+inf until full); NaN passes the SIMD test.
  float Threshold() const {
    return size == count ? distances[count - 1] : std::numeric_limits<float>::infinity();
  }
};

// |x - c_w|^2 in the order every kernel uses.
[[gnu::always_inline]] inline float ScalarDistance(const float* soa, int k, int dim, const float* x, int w) {
  float diff = soa[w] - x[0];
  float s = diff * diff;
  for (int r = 1; r < dim; ++r) {
    diff = soa[static_cast<size_t>(r) * k + w] - x[r];
    s += diff * diff;
  }
  return s;
}

void DistancesScalar(const float* soa, int k, int dim, const float* x, float* out, int first = 0) {
  for (int w = first; w < k; ++w) out[w] = ScalarDistance(soa, k, dim, x, w);
}

void NearestScalar(const float* soa, int k, int dim, const float* x, Selection* sel, int first = 0) {
  for (int w = first; w < k; ++w) sel->Offer(ScalarDistance(soa, k, dim, x, w), w);
}

#if defined(__x86_64__)
[[gnu::always_inline]] inline __m128 Block4(const float* soa, int k, int dim, const float* x, int w) {
  __m128 diff = _mm_sub_ps(_mm_loadu_ps(soa + w), _mm_set1_ps(x[0]));
  __m128 s = _mm_mul_ps(diff, diff);
  for (int r = 1; r < dim; ++r) {
    diff = _mm_sub_ps(_mm_loadu_ps(soa + static_cast<size_t>(r) * k + w), _mm_set1_ps(x[r]));
    s = _mm_add_ps(s, _mm_mul_ps(diff, diff));
  }
  return s;
}

void DistancesSse2(const float* soa, int k, int dim, const float* x, float* out) {
  int w = 0;
  for (; w + 4 <= k; w += 4) _mm_storeu_ps(out + w, Block4(soa, k, dim, x, w));
  DistancesScalar(soa, k, dim, x, out, w);
}

void NearestSse2(const float* soa, int k, int dim, const float* x, Selection* sel) {
  int w = 0;
  for (; w + 4 <= k; w += 4) {
    const __m128 d = Block4(soa, k, dim, x, w);
    // Lanes not greater than the threshold (unordered compares true, so NaN is offered too).
    int mask = _mm_movemask_ps(_mm_cmpngt_ps(d, _mm_set1_ps(sel->Threshold())));
    if (mask == 0) continue;
    alignas(16) float lanes[4];
    _mm_store_ps(lanes, d);
    for (; mask != 0; mask &= mask - 1) {
      const int lane = __builtin_ctz(static_cast<unsigned>(mask));
      sel->Offer(lanes[lane], w + lane);
    }
  }
  NearestScalar(soa, k, dim, x, sel, w);
}

// target("avx2") without "fma": the compiler cannot contract mul + add, so the lanes compute
// exactly what the scalar and SSE2 kernels do.
__attribute__((target("avx2"))) inline __m256 Block8(const float* soa, int k, int dim, const float* x, int w) {
  __m256 diff = _mm256_sub_ps(_mm256_loadu_ps(soa + w), _mm256_set1_ps(x[0]));
  __m256 s = _mm256_mul_ps(diff, diff);
  for (int r = 1; r < dim; ++r) {
    diff = _mm256_sub_ps(_mm256_loadu_ps(soa + static_cast<size_t>(r) * k + w), _mm256_set1_ps(x[r]));
    s = _mm256_add_ps(s, _mm256_mul_ps(diff, diff));
  }
  return s;
}

__attribute__((target("avx2"))) void DistancesAvx2(const float* soa, int k, int dim, const float* x, float* out) {
  int w = 0;
  for (; w + 8 <= k; w += 8) _mm256_storeu_ps(out + w, Block8(soa, k, dim, x, w));
  DistancesScalar(soa, k, dim, x, out, w);
}

__attribute__((target("avx2"))) void NearestAvx2(const float* soa, int k, int dim, const float* x, Selection* sel) {
  int w = 0;
  for (; w + 8 <= k; w += 8) {
    const __m256 d = Block8(soa, k, dim, x, w);
    int mask = _mm256_movemask_ps(_mm256_cmp_ps(d, _mm256_set1_ps(sel->Threshold()), _CMP_NGT_UQ));
    if (mask == 0) continue;
    alignas(32) float lanes[8];
    _mm256_store_ps(lanes, d);
    for (; mask != 0; mask &= mask - 1) {
      const int lane = __builtin_ctz(static_cast<unsigned>(mask));
      sel->Offer(lanes[lane], w + lane);
    }
  }
  NearestScalar(soa, k, dim, x, sel, w);
}
#endif

DistanceKernel Resolve(DistanceKernel kernel) {
  if (kernel != DistanceKernel::kAuto) {
    LONGMAP_CHECK(DistanceKernelSupported(kernel), "distance kernel not supported on this CPU");
    return kernel;
  }
  // Decided once: the CPU cannot change under a running process.
  static const DistanceKernel best = DistanceKernelSupported(DistanceKernel::kAvx2)   ? DistanceKernel::kAvx2
                                     : DistanceKernelSupported(DistanceKernel::kSse2) ? DistanceKernel::kSse2
                                                                                      : DistanceKernel::kScalar;
  return best;
}

}  // namespace

bool DistanceKernelSupported(DistanceKernel kernel) {
  switch (kernel) {
    case DistanceKernel::kAuto:
    case DistanceKernel::kScalar:
      return true;
#if defined(__x86_64__)
    case DistanceKernel::kSse2:
      return true;
    case DistanceKernel::kAvx2:
      // libgcc's answer includes the OS check (XCR0 saves the ymm registers).
      return __builtin_cpu_supports("avx2");
#else
    case DistanceKernel::kSse2:
    case DistanceKernel::kAvx2:
      return false;
#endif
  }
  return false;
}

void Codebook::SquaredDistances(const float* x, float* out, DistanceKernel kernel) const {
  const float* soa = centers_soa_.data();
  switch (Resolve(kernel)) {
#if defined(__x86_64__)
    case DistanceKernel::kAvx2:
      DistancesAvx2(soa, num_words_, dimension_, x, out);
      return;
    case DistanceKernel::kSse2:
      DistancesSse2(soa, num_words_, dimension_, x, out);
      return;
#endif
    default:
      DistancesScalar(soa, num_words_, dimension_, x, out);
  }
}

void Codebook::NearestWords(const float* x, int count, int* words, float* squared_distances,
                            DistanceKernel kernel) const {
  LONGMAP_CHECK(count >= 1 && count <= num_words_, "NearestWords: count out of range");
  Selection sel{words, squared_distances, count};
  const float* soa = centers_soa_.data();
  switch (Resolve(kernel)) {
#if defined(__x86_64__)
    case DistanceKernel::kAvx2:
      NearestAvx2(soa, num_words_, dimension_, x, &sel);
      return;
    case DistanceKernel::kSse2:
      NearestSse2(soa, num_words_, dimension_, x, &sel);
      return;
#endif
    default:
      NearestScalar(soa, num_words_, dimension_, x, &sel);
  }
}

int Codebook::Nearest(const float* x, float* squared_distance) const {
  int word = 0;
  float d = 0.0f;
  NearestWords(x, 1, &word, &d);
  if (squared_distance != nullptr) *squared_distance = d;
  return word;
}

core::Status KMeansOptions::Validate() const {
  if (num_clusters < 1 || num_clusters > kMaxCodebookWords) {
    return core::InvalidArgument("kmeans: num_clusters must be in [1, 4096], got " +
                                 std::to_string(num_clusters));
  }
  if (max_iterations < 1) {
    return core::InvalidArgument("kmeans: max_iterations must be >= 1, got " +
                                 std::to_string(max_iterations));
  }
  if (!(min_changed_fraction >= 0.0)) {
    return core::InvalidArgument("kmeans: min_changed_fraction must be >= 0");
  }
  return core::Status::Ok();
}

core::Expected<Codebook> TrainKMeans(std::span<const float> points, int dimension,
                                     const KMeansOptions& options, KMeansSummary* summary) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  if (dimension < 1 || points.size() % static_cast<size_t>(dimension) != 0) {
    return core::InvalidArgument("kmeans: " + std::to_string(points.size()) +
                                 " floats are not rows of dimension " + std::to_string(dimension));
  }
  const size_t n = points.size() / dimension;
  const int k = options.num_clusters;
  if (n < static_cast<size_t>(k)) {
    return core::InvalidArgument("kmeans: " + std::to_string(n) + " points for " +
                                 std::to_string(k) + " clusters");
  }
  auto point = [&](size_t i) { return points.data() + i * dimension; };
  auto squared = [&](const float* a, const float* b) {
    float s = 0.0f;
    for (int r = 0; r < dimension; ++r) s += (a[r] - b[r]) * (a[r] - b[r]);
    return s;
  };

  // k-means++: each new centre is drawn with probability proportional to the squared distance to
  // the nearest centre so far, which spreads the seeds and bounds the expected error.
  core::Random random(options.seed);
  std::vector<float> centers(static_cast<size_t>(k) * dimension);  // row-major while training
  std::vector<float> nearest_sq(n, std::numeric_limits<float>::max());
  size_t first = random.UniformInt<size_t>(0, n - 1);
  std::copy_n(point(first), dimension, centers.begin());
  for (int c = 1; c <= k; ++c) {
    const float* last = centers.data() + static_cast<size_t>(c - 1) * dimension;
    double total = 0.0;
    for (size_t i = 0; i < n; ++i) {
      nearest_sq[i] = std::min(nearest_sq[i], squared(point(i), last));
      total += nearest_sq[i];
    }
    if (c == k) break;
    size_t chosen = 0;
    if (total > 0.0) {
      double target = random.UniformReal(0.0, total);
      for (chosen = 0; chosen + 1 < n; ++chosen) {
        target -= nearest_sq[chosen];
        if (target <= 0.0) break;
      }
    } else {
      chosen = random.UniformInt<size_t>(0, n - 1);  // all points coincide
    }
    std::copy_n(point(chosen), dimension, centers.begin() + static_cast<size_t>(c) * dimension);
  }

  auto to_codebook = [&]() {
    std::vector<float> soa(centers.size());
    for (int w = 0; w < k; ++w) {
      for (int r = 0; r < dimension; ++r) soa[static_cast<size_t>(r) * k + w] = centers[static_cast<size_t>(w) * dimension + r];
    }
    return Codebook(dimension, k, std::move(soa));
  };

  // Lloyd iterations with Hamerly's bounds (Hamerly 2010): per point an upper bound on the
  // distance to its centre and a lower bound on the distance to any other centre; when centres
  // move by delta, the bounds move by at most delta, and a point whose upper bound stays below its
  // lower bound cannot change cluster, so its k distances are skipped. Same result as plain Lloyd,
  // an order of magnitude fewer distance evaluations after the first iterations.
  std::vector<int> assignment(n, 0);
  std::vector<float> upper(n, 0.0f);
  std::vector<float> lower(n, 0.0f);
  std::vector<float> word_distances(static_cast<size_t>(k));
  std::vector<double> sums(static_cast<size_t>(k) * dimension);
  std::vector<int64_t> counts(static_cast<size_t>(k));
  std::vector<float> previous(centers.size());
  std::vector<float> moved(static_cast<size_t>(k), 0.0f);
  KMeansSummary local;
  Codebook codebook = to_codebook();
  auto full_scan = [&](size_t i) {
    codebook.SquaredDistances(point(i), word_distances.data());
    int best = 0;
    float d1 = std::numeric_limits<float>::max();
    float d2 = std::numeric_limits<float>::max();
    for (int w = 0; w < k; ++w) {
      const float d = word_distances[w];
      if (d < d1) {
        d2 = d1;
        d1 = d;
        best = w;
      } else if (d < d2) {
        d2 = d;
      }
    }
    assignment[i] = best;
    upper[i] = std::sqrt(d1);
    lower[i] = k > 1 ? std::sqrt(d2) : std::numeric_limits<float>::max();
  };
  for (size_t i = 0; i < n; ++i) full_scan(i);
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    local.iterations = iteration + 1;
    std::fill(sums.begin(), sums.end(), 0.0);
    std::fill(counts.begin(), counts.end(), 0);
    for (size_t i = 0; i < n; ++i) {
      ++counts[assignment[i]];
      for (int r = 0; r < dimension; ++r) sums[static_cast<size_t>(assignment[i]) * dimension + r] += point(i)[r];
    }
    previous = centers;
    // An empty cluster takes the point that is currently worst represented (deterministic),
    // which also lowers the error the most.
    std::vector<size_t> order;
    for (int w = 0; w < k; ++w) {
      if (counts[w] > 0) {
        for (int r = 0; r < dimension; ++r) {
          centers[static_cast<size_t>(w) * dimension + r] =
              static_cast<float>(sums[static_cast<size_t>(w) * dimension + r] / counts[w]);
        }
        continue;
      }
      if (order.empty()) {
        order.resize(n);
        for (size_t i = 0; i < n; ++i) order[i] = i;
        std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return upper[a] > upper[b]; });
      }
      const size_t victim = order[static_cast<size_t>(local.reseeded_clusters) % n];
      std::copy_n(point(victim), dimension, centers.begin() + static_cast<size_t>(w) * dimension);
      ++local.reseeded_clusters;
    }
    float max_moved = 0.0f;
    for (int w = 0; w < k; ++w) {
      moved[w] = std::sqrt(squared(&centers[static_cast<size_t>(w) * dimension], &previous[static_cast<size_t>(w) * dimension]));
      max_moved = std::max(max_moved, moved[w]);
    }
    codebook = to_codebook();
    size_t changed = 0;
    for (size_t i = 0; i < n; ++i) {
      upper[i] += moved[assignment[i]];
      lower[i] -= max_moved;
      if (upper[i] <= lower[i]) continue;
      upper[i] = std::sqrt(squared(point(i), &centers[static_cast<size_t>(assignment[i]) * dimension]));
      if (upper[i] <= lower[i]) continue;
      const int before = assignment[i];
      full_scan(i);
      changed += assignment[i] != before;
    }
    if (changed <= options.min_changed_fraction * static_cast<double>(n)) break;
  }
  double total = 0.0;
  for (size_t i = 0; i < n; ++i) {
    total += squared(point(i), &centers[static_cast<size_t>(assignment[i]) * dimension]);
  }
  local.mean_squared_error = total / static_cast<double>(n);
  if (summary != nullptr) *summary = local;
  return to_codebook();
}

}  // namespace longmap::loc

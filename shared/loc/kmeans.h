#pragma once

// Flat k-means (Lloyd, accelerated with Hamerly's bounds) with k-means++ seeding (Arthur & Vassilvitskii 2007), for the multi-index
// vocabularies: a few thousand low-dimensional (5-D) centres, trained on <= 1e5 points. The
// centres are stored dimension-major ("structure of arrays"), so the distance from one point to
// all k centres is `dim` passes of a vectorizable loop over k floats: the same layout serves
// training and every query's word lookup.
//
// The scans are the inner loop of a localization query (two halves x ~700 keypoints x 1000
// words), so they are written with SSE2 intrinsics (baseline x86-64) and again for AVX2, picked
// at run time: the binary stays portable. Every kernel does the same IEEE operations in the same
// order, (((d0^2 + d1^2) + d2^2) + ...), with no FMA, so all of them return bit-identical
// distances and therefore the same words.

#include <cstdint>
#include <span>
#include <vector>

#include "shared/core/status.h"

namespace longmap::loc {

inline constexpr int kMaxCodebookWords = 4096;

// Which implementation a scan runs. kAuto: the widest one this CPU supports (checked once).
enum class DistanceKernel { kAuto, kScalar, kSse2, kAvx2 };
// kScalar everywhere; kSse2 on x86-64; kAvx2 when the CPU and OS support it.
bool DistanceKernelSupported(DistanceKernel kernel);

class Codebook {
 public:
  Codebook() = default;
  // centers_soa[r * num_words + w] = coordinate r of word w.
  Codebook(int dimension, int num_words, std::vector<float> centers_soa);

  int dimension() const { return dimension_; }
  int num_words() const { return num_words_; }
  const std::vector<float>& centers_soa() const { return centers_soa_; }
  float Center(int word, int r) const { return centers_soa_[static_cast<size_t>(r) * num_words_ + word]; }

  // out[w] = |x - c_w|^2 for all words; out has num_words() entries. `kernel` must be supported.
  void SquaredDistances(const float* x, float* out, DistanceKernel kernel = DistanceKernel::kAuto) const;
  // The `count` nearest words (1 <= count <= num_words()), nearest first, ties to the smaller
  // word: exactly the first `count` words of all sorted by (SquaredDistances, word). Fused scan
  // and selection: the k distances stay in registers, compared against the count-th best so far,
  // and only the few words that beat it (~count ln(k / count) of k) reach the scalar insertion.
  void NearestWords(const float* x, int count, int* words, float* squared_distances,
                    DistanceKernel kernel = DistanceKernel::kAuto) const;
  // The nearest word and its squared distance.
  int Nearest(const float* x, float* squared_distance = nullptr) const;

 private:
  int dimension_ = 0;
  int num_words_ = 0;
  std::vector<float> centers_soa_;
};

struct KMeansOptions {
  int num_clusters = 1000;       // maplab lc_number_of_vocabulary_words
  int max_iterations = 30;       // Lloyd iterations at most
  double min_changed_fraction = 1e-4;  // stop when fewer points than this change cluster
  uint64_t seed = 1;             // k-means++ seeding; the same seed gives the same codebook
  core::Status Validate() const;
};

struct KMeansSummary {
  int iterations = 0;
  double mean_squared_error = 0.0;  // per point, after the last assignment
  int reseeded_clusters = 0;        // empty clusters moved to the worst-fit points
};

// points: n x dimension, row-major. Needs n >= num_clusters.
core::Expected<Codebook> TrainKMeans(std::span<const float> points, int dimension,
                                     const KMeansOptions& options,
                                     KMeansSummary* summary = nullptr);

}  // namespace longmap::loc

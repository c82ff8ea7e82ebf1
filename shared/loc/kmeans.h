#pragma once

// Flat k-means (Lloyd, accelerated with Hamerly's bounds) with k-means++ seeding (Arthur & Vassilvitskii 2007), for the multi-index
// vocabularies: a few thousand low-dimensional (5-D) centres, trained on <= 1e5 points. The
// centres are stored dimension-major ("structure of arrays"), so the distance from one point to
// all k centres is `dim` passes of a vectorizable loop over k floats: the same layout serves
// training and every query's word lookup.

#include <cstdint>
#include <span>
#include <vector>

#include "shared/core/status.h"

namespace longmap::loc {

inline constexpr int kMaxCodebookWords = 4096;

class Codebook {
 public:
  Codebook() = default;
  // centers_soa[r * num_words + w] = coordinate r of word w.
  Codebook(int dimension, int num_words, std::vector<float> centers_soa);

  int dimension() const { return dimension_; }
  int num_words() const { return num_words_; }
  const std::vector<float>& centers_soa() const { return centers_soa_; }
  float Center(int word, int r) const { return centers_soa_[static_cast<size_t>(r) * num_words_ + word]; }

  // out[w] = |x - c_w|^2 for all words; out has num_words() entries.
  void SquaredDistances(const float* x, float* out) const;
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

#pragma once

// The discriminative projection of binary descriptors (Lynen et al. 2014, "Placeless Place-
// Recognition"; after Mikolajczyk & Matas 2007): a learned linear map from the 512 unpacked bits
// to a few (default 10) Euclidean dimensions in which observations of one landmark are close and
// those of different landmarks far, so that a quantizer (inverted_multi_index.h) can index them.
//
// Learning, from feature tracks (descriptors grouped by the landmark they observe):
//   Sigma_m = 2 / (N - T) * sum_tracks sum_i (x_i - mu_t)(x_i - mu_t)^T   matching (within-track)
//   Sigma_n = 2 * Cov(all x)                                              non-matching
// (the factor 2 makes both the covariance of a difference of two descriptors). Then
//   Sigma_m + eps I = V S V^T,    W = S^-1/2 V^T          whitens matching differences,
//   W Sigma_n W^T  = U D U^T,     D sorted descending     non-match spread per whitened direction,
//   P = diag(w) U_k^T W,  w_i = sqrt(1 - 1 / d_i)         the top k directions, weighted.
// In a direction with match variance 1 and non-match variance d, the log-likelihood ratio of
// "match" vs "non-match" for a difference x is (1 - 1/d) x^2 / 2 + const, so squared L2 in the
// weighted space sums the per-direction evidence (maplab uses the similar 1 - d^-1/2). Directions
// with d <= 1 carry no evidence and get weight 0. The projection is applied to the raw 0/1 vector
// (no mean subtraction; L2 distances do not care).

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "shared/core/status.h"
#include "shared/loc/binary_descriptor.h"

namespace longmap::loc {

struct ProjectionTrainingOptions {
  int target_dimension = 10;         // output dimensions (maplab lc_target_dimensionality)
  int min_track_length = 5;          // shorter tracks give noisy means (maplab: 5)
  int max_tracks = 50000;            // cap on tracks used for Sigma_m (maplab: 50 000)
  int max_descriptors = 1000000;     // cap on descriptors used for Sigma_n (evenly subsampled)
  double ridge = 1e-3;               // eps = ridge * trace(Sigma_m) / 512: bits that never flip
                                     // inside a track would otherwise make Sigma_m singular
  core::Status Validate() const;
};

// What training measured, for logs and tests.
struct ProjectionTrainingSummary {
  int num_tracks = 0;                  // tracks used for Sigma_m
  int64_t num_track_descriptors = 0;   // descriptors in those tracks
  int64_t num_all_descriptors = 0;     // descriptors used for Sigma_n
  std::vector<double> eigenvalues;     // d_1 >= d_2 >= ... of the kept directions
};

class DescriptorProjection {
 public:
  using Matrix = Eigen::Matrix<float, Eigen::Dynamic, kDescriptorBits, Eigen::RowMajor>;

  DescriptorProjection() = default;
  // `matrix` is target_dimension x 512; rows ordered by discriminativeness.
  explicit DescriptorProjection(Matrix matrix);

  // Learns P from descriptors and their track (landmark) labels: track_ids[i] labels
  // descriptors[i]; any uint32 labels, not necessarily dense.
  static core::Expected<DescriptorProjection> Train(std::span<const Descriptor> descriptors,
                                                    std::span<const uint32_t> track_ids,
                                                    const ProjectionTrainingOptions& options,
                                                    ProjectionTrainingSummary* summary = nullptr);

  int dimension() const { return static_cast<int>(matrix_.rows()); }
  const Matrix& matrix() const { return matrix_; }

  // out = P * bits(d), dimension() floats.
  void Project(const Descriptor& d, float* out) const;
  // Row j of out = P * bits(descriptors[j]); n x dimension() floats, row-major. Bit-identical to
  // Project() on each, but byte-major over chunks of descriptors: one byte's 256-entry slice of
  // the 640 kB table (10 kB at 10-D) serves the whole chunk from L1, where per-descriptor
  // projection takes 64 cache misses scattered over the table.
  void ProjectMany(std::span<const Descriptor> descriptors, float* out) const;
  void ProjectAll(std::span<const Descriptor> descriptors, std::vector<float>* out) const;

  // File format (a core binary container, magic "LMPROJ", version 2): chunk 'shape' (int32 rows,
  // int32 cols = 512), chunk 'matrix' (rows*cols float32, row-major). Load validates the sizes,
  // finiteness and checksums.
  core::Status Save(const std::string& path) const;
  static core::Expected<DescriptorProjection> Load(const std::string& path);

 private:
  Matrix matrix_;
  // Column-blocked copy for Project(): for each byte b and value v in 0..255, the sum of the
  // columns of the bits set in v, so a projection is 64 table lookups-and-adds of `dimension`
  // floats instead of a 512-column product.
  std::vector<float> byte_table_;
  void BuildByteTable();
};

}  // namespace longmap::loc

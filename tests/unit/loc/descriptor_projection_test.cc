#include "shared/loc/descriptor_projection.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>
#include <zlib.h>
#include <gtest/gtest.h>

#include "shared/core/atomic_file.h"
#include "shared/sim/synthetic_descriptors.h"

namespace longmap::loc {
namespace {

struct TrackSet {
  std::vector<Descriptor> descriptors;
  std::vector<uint32_t> track_ids;
};

TrackSet MakeTracks(const sim::AppearanceModel& model, int num_landmarks, int track_length,
                    sim::FastNormalSampler* rng) {
  TrackSet set;
  std::vector<float> c(model.num_coefficients());
  std::vector<Descriptor> track(track_length);
  for (int l = 0; l < num_landmarks; ++l) {
    model.SampleLandmark(rng, c.data());
    model.ObserveTrack(c.data(), track_length, 1.0, rng, track.data());
    for (const Descriptor& d : track) {
      set.descriptors.push_back(d);
      set.track_ids.push_back(static_cast<uint32_t>(1000 + 7 * l));  // sparse labels
    }
  }
  return set;
}

// A retrieval benchmark: a database of several observations per landmark and, per query
// landmark, one observation from another "session" (independent drift, noise x noise_scale).
struct RetrievalSet {
  std::vector<Descriptor> database;
  std::vector<int> database_landmark;
  std::vector<Descriptor> queries;
};

RetrievalSet MakeRetrievalSet(const sim::AppearanceModel& model, int num_landmarks, int num_queries,
                              double noise_scale, sim::FastNormalSampler* rng) {
  RetrievalSet set;
  std::vector<float> c(model.num_coefficients());
  std::vector<Descriptor> track(4);
  for (int l = 0; l < num_landmarks; ++l) {
    model.SampleLandmark(rng, c.data());
    model.ObserveTrack(c.data(), 4, 1.0, rng, track.data());
    for (const Descriptor& d : track) {
      set.database.push_back(d);
      set.database_landmark.push_back(l);
    }
    if (l < num_queries) {
      Descriptor q;
      model.ObserveTrack(c.data(), 1, noise_scale, rng, &q);
      set.queries.push_back(q);
    }
  }
  return set;
}

// For each query, the rank (0-based) of the first database entry of its landmark under `distance`.
template <typename Distance>
std::vector<int> TrueRanks(const RetrievalSet& set, Distance distance) {
  std::vector<int> ranks;
  std::vector<float> d(set.database.size());
  for (size_t q = 0; q < set.queries.size(); ++q) {
    float best_true = 1e30f;
    for (size_t j = 0; j < set.database.size(); ++j) {
      d[j] = distance(q, j);
      if (set.database_landmark[j] == static_cast<int>(q)) best_true = std::min(best_true, d[j]);
    }
    ranks.push_back(static_cast<int>(std::count_if(d.begin(), d.end(), [&](float v) { return v < best_true; })));
  }
  return ranks;
}

double RecallAt(const std::vector<int>& ranks, int budget) {
  return static_cast<double>(std::count_if(ranks.begin(), ranks.end(), [&](int r) { return r < budget; })) /
         static_cast<double>(ranks.size());
}

std::function<float(size_t, size_t)> ProjectedDistance(const DescriptorProjection& projection,
                                                       const RetrievalSet& set,
                                                       std::vector<float>* pq, std::vector<float>* pd) {
  projection.ProjectAll(set.queries, pq);
  projection.ProjectAll(set.database, pd);
  const int dim = projection.dimension();
  return [pq, pd, dim](size_t q, size_t j) {
    float s = 0.0f;
    for (int r = 0; r < dim; ++r) {
      const float e = (*pq)[q * dim + r] - (*pd)[j * dim + r];
      s += e * e;
    }
    return s;
  };
}

class DescriptorProjectionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new sim::AppearanceModel(sim::AppearanceModelOptions{});
    sim::FastNormalSampler rng(21);
    const TrackSet tracks = MakeTracks(*model_, 3000, 8, &rng);
    ProjectionTrainingOptions options;
    options.target_dimension = 32;
    auto trained = DescriptorProjection::Train(tracks.descriptors, tracks.track_ids, options, &summary_);
    ASSERT_TRUE(trained.ok()) << trained.status().ToString();
    projection_ = new DescriptorProjection(std::move(trained).value());
  }
  static void TearDownTestSuite() {
    delete projection_;
    delete model_;
  }
  static sim::AppearanceModel* model_;
  static DescriptorProjection* projection_;
  static ProjectionTrainingSummary summary_;
};
sim::AppearanceModel* DescriptorProjectionTest::model_ = nullptr;
DescriptorProjection* DescriptorProjectionTest::projection_ = nullptr;
ProjectionTrainingSummary DescriptorProjectionTest::summary_;

TEST_F(DescriptorProjectionTest, TrainingSummaryIsConsistent) {
  EXPECT_EQ(summary_.num_tracks, 3000);
  EXPECT_EQ(summary_.num_track_descriptors, 24000);
  ASSERT_EQ(summary_.eigenvalues.size(), 32u);
  EXPECT_TRUE(std::is_sorted(summary_.eigenvalues.rbegin(), summary_.eigenvalues.rend()));
  // The best direction spreads non-matches far more than matches.
  EXPECT_GT(summary_.eigenvalues[0], 10.0);
}

// Under an appearance change (query noise x2), the learned 32-D metric ranks the true landmark
// higher than raw 512-bit Hamming: at the same candidate budget it finds more true matches, and on
// the ROC-style measure (fraction of queries whose true match beats all but B non-matches) it
// dominates at every budget tested.
TEST_F(DescriptorProjectionTest, LearnedMetricBeatsRawHammingAtTheSameCandidateBudget) {
  sim::FastNormalSampler rng(22);
  const RetrievalSet set = MakeRetrievalSet(*model_, 2000, 300, 2.0, &rng);
  std::vector<float> pq, pd;
  const auto projected = ProjectedDistance(*projection_, set, &pq, &pd);
  const std::vector<int> projected_ranks = TrueRanks(set, projected);
  const std::vector<int> hamming_ranks = TrueRanks(set, [&](size_t q, size_t j) {
    return static_cast<float>(HammingDistance(set.queries[q], set.database[j]));
  });
  for (int budget : {1, 4, 16, 64}) {
    const double learned = RecallAt(projected_ranks, budget);
    const double hamming = RecallAt(hamming_ranks, budget);
    std::printf("budget %3d: learned-32 recall %.3f, raw Hamming recall %.3f\n", budget, learned, hamming);
    EXPECT_GT(learned, hamming + 0.05) << "budget " << budget;
  }
}

// The 10 most discriminative rows (the default target dimension) against an unlearned projection
// of the same size (PCA of all descriptors: the directions of largest variance, which ignores
// what varies within a track): the learned one is the better candidate generator.
TEST_F(DescriptorProjectionTest, TenLearnedDimensionsBeatTenPcaDimensions) {
  const DescriptorProjection learned10(projection_->matrix().topRows(10));
  sim::FastNormalSampler rng(23);
  const RetrievalSet set = MakeRetrievalSet(*model_, 2000, 300, 1.0, &rng);

  Eigen::MatrixXd bits(static_cast<Eigen::Index>(set.database.size()), kDescriptorBits);
  for (size_t i = 0; i < set.database.size(); ++i) {
    bits.row(static_cast<Eigen::Index>(i)) = UnpackBits(set.database[i]).cast<double>().transpose();
  }
  const Eigen::MatrixXd centred = bits.rowwise() - bits.colwise().mean();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> pca(centred.transpose() * centred);
  DescriptorProjection::Matrix pca_matrix(10, kDescriptorBits);
  for (int r = 0; r < 10; ++r) pca_matrix.row(r) = pca.eigenvectors().col(kDescriptorBits - 1 - r).transpose().cast<float>();
  const DescriptorProjection pca10(pca_matrix);

  std::vector<float> a1, a2, b1, b2;
  const std::vector<int> learned_ranks = TrueRanks(set, ProjectedDistance(learned10, set, &a1, &a2));
  const std::vector<int> pca_ranks = TrueRanks(set, ProjectedDistance(pca10, set, &b1, &b2));
  for (int budget : {16, 64, 256}) {
    const double learned = RecallAt(learned_ranks, budget);
    const double unlearned = RecallAt(pca_ranks, budget);
    std::printf("budget %3d: learned-10 recall %.3f, PCA-10 recall %.3f\n", budget, learned, unlearned);
    EXPECT_GT(learned, unlearned) << "budget " << budget;
  }
  // A usable candidate generator: the true landmark is within 256 candidates of 8000 nearly always.
  EXPECT_GT(RecallAt(learned_ranks, 256), 0.9);
}

TEST_F(DescriptorProjectionTest, ProjectMatchesTheMatrixProduct) {
  sim::FastNormalSampler rng(24);
  const TrackSet set = MakeTracks(*model_, 5, 2, &rng);
  std::vector<float> out(32);
  for (const Descriptor& d : set.descriptors) {
    projection_->Project(d, out.data());
    const Eigen::VectorXf expected = projection_->matrix() * UnpackBits(d);
    for (int r = 0; r < 32; ++r) EXPECT_NEAR(out[r], expected[r], 1e-3f * (1.0f + std::abs(expected[r])));
  }
}

TEST_F(DescriptorProjectionTest, BatchedProjectionIsBitIdenticalToSingle) {
  // 300 random descriptors: two full chunks of the batched path and a partial one.
  std::mt19937 rng(5);
  std::vector<Descriptor> descriptors(300);
  for (Descriptor& d : descriptors) {
    for (uint8_t& b : d.bytes) b = static_cast<uint8_t>(rng() & 0xFF);
  }
  const size_t dim = static_cast<size_t>(projection_->dimension());
  std::vector<float> batched;
  projection_->ProjectAll(descriptors, &batched);
  ASSERT_EQ(batched.size(), descriptors.size() * dim);
  std::vector<float> single(dim);
  for (size_t i = 0; i < descriptors.size(); ++i) {
    projection_->Project(descriptors[i], single.data());
    for (size_t r = 0; r < dim; ++r) {
      ASSERT_EQ(std::bit_cast<uint32_t>(batched[i * dim + r]), std::bit_cast<uint32_t>(single[r]))
          << "descriptor " << i << " row " << r;
    }
  }
}

TEST_F(DescriptorProjectionTest, SavesLoadsAndRejectsDamagedFiles) {
  const std::string path = (std::filesystem::temp_directory_path() / "loc_projection_test.bin").string();
  ASSERT_TRUE(projection_->Save(path).ok());
  auto loaded = DescriptorProjection::Load(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_EQ(loaded->matrix(), projection_->matrix());

  auto contents = core::ReadFileToString(path);
  ASSERT_TRUE(contents.ok());
  // Layout (core binary container): 'shape' header at 32, 'matrix' header at 96, payload at 128.
  std::string damaged = *contents;
  damaged[200] ^= 0x01;
  ASSERT_TRUE(core::WriteFileAtomically(path, damaged).ok());
  auto corrupt = DescriptorProjection::Load(path);
  ASSERT_FALSE(corrupt.ok());
  EXPECT_EQ(corrupt.status().message(), path + ": chunk 'matrix' at offset 96: checksum mismatch (corrupt file)");

  ASSERT_TRUE(core::WriteFileAtomically(path, contents->substr(0, 5000)).ok());
  auto truncated = DescriptorProjection::Load(path);
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.status().message().find("chunk 'matrix'"), std::string::npos);
  EXPECT_NE(truncated.status().message().find("truncated"), std::string::npos);

  std::string wrong_version = *contents;
  wrong_version[8] = 9;
  const uint32_t header_crc =
      static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(wrong_version.data()), 12));
  std::memcpy(wrong_version.data() + 12, &header_crc, 4);
  ASSERT_TRUE(core::WriteFileAtomically(path, wrong_version).ok());
  auto unsupported = DescriptorProjection::Load(path);
  ASSERT_FALSE(unsupported.ok());
  EXPECT_EQ(unsupported.status().code(), core::StatusCode::kUnsupported);
  EXPECT_NE(unsupported.status().message().find("version 9"), std::string::npos);
  std::filesystem::remove(path);
}

TEST(DescriptorProjectionOptionsTest, RejectsBadInput) {
  ProjectionTrainingOptions options;
  options.target_dimension = 0;
  EXPECT_EQ(options.Validate().message(), "projection: target_dimension must be in [1, 512], got 0");
  options = {};
  std::vector<Descriptor> descriptors(3);
  std::vector<uint32_t> ids = {1, 1};
  auto result = DescriptorProjection::Train(descriptors, ids, options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().message(), "projection: 3 descriptors but 2 track ids");
  ids = {1, 1, 1};
  result = DescriptorProjection::Train(descriptors, ids, options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().message(), "projection: need at least 2 tracks of >= 5 descriptors, got 0");
}

}  // namespace
}  // namespace longmap::loc

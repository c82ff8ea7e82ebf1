#include "shared/loc/inverted_multi_index.h"

#include <algorithm>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include "shared/core/atomic_file.h"
#include "shared/sim/synthetic_descriptors.h"

namespace longmap::loc {
namespace {

// ~100k observations of 6000 landmarks, and one fresh observation (another session) of 300 of
// them; the index must return the exact brute-force Hamming nearest neighbour most of the time.
class InvertedMultiIndexTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const sim::AppearanceModel model{sim::AppearanceModelOptions{}};
    sim::FastNormalSampler rng(31);
    db_ = new LocalizationDatabase;
    queries_ = new std::vector<Descriptor>;
    std::vector<float> c(model.num_coefficients());
    std::vector<Descriptor> track(16);
    db_->num_keyframes = 1000;
    for (uint32_t l = 0; l < 6000; ++l) {
      model.SampleLandmark(&rng, c.data());
      model.ObserveTrack(c.data(), 16, 1.0, &rng, track.data());
      for (int o = 0; o < 16; ++o) {
        db_->descriptors.push_back(track[o]);
        db_->landmark_of.push_back(l);
        db_->keyframe_of.push_back((l / 6 + o) % 1000);
      }
      db_->p_G_landmarks.emplace_back(l, 0.0, 0.0);
      if (l % 20 == 0) {
        Descriptor q;
        model.ObserveTrack(c.data(), 1, 1.0, &rng, &q);
        queries_->push_back(q);
      }
    }
    // Projection from the map's own tracks, on a subset (fast), then the index.
    std::vector<Descriptor> train(db_->descriptors.begin(), db_->descriptors.begin() + 32000);
    std::vector<uint32_t> ids(db_->landmark_of.begin(), db_->landmark_of.begin() + 32000);
    auto projection = DescriptorProjection::Train(train, ids, ProjectionTrainingOptions{});
    ASSERT_TRUE(projection.ok()) << projection.status().ToString();
    MultiIndexBuildOptions build;
    build.num_words = 128;
    build.max_training_points = 20000;
    auto index = InvertedMultiIndex::Build(std::move(projection).value(), *db_, build);
    ASSERT_TRUE(index.ok()) << index.status().ToString();
    index_ = new InvertedMultiIndex(std::move(index).value());
  }
  static void TearDownTestSuite() {
    delete index_;
    delete queries_;
    delete db_;
  }

  // Index of the brute-force Hamming nearest observation.
  static uint32_t BruteForceNearest(const Descriptor& q) {
    uint32_t best = 0;
    int best_d = 1 << 20;
    for (uint32_t i = 0; i < db_->descriptors.size(); ++i) {
      const int d = HammingDistance(q, db_->descriptors[i]);
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    return best;
  }

  static LocalizationDatabase* db_;
  static std::vector<Descriptor>* queries_;
  static InvertedMultiIndex* index_;
};
LocalizationDatabase* InvertedMultiIndexTest::db_ = nullptr;
std::vector<Descriptor>* InvertedMultiIndexTest::queries_ = nullptr;
InvertedMultiIndex* InvertedMultiIndexTest::index_ = nullptr;

TEST_F(InvertedMultiIndexTest, HoldsEveryObservationOnce) {
  ASSERT_EQ(index_->size(), db_->descriptors.size());
  MultiIndexScratch scratch;
  MultiIndexQueryOptions everything;
  everything.words_per_half = 128;
  everything.max_cells = 1 << 20;
  everything.max_candidates = 1 << 30;
  std::vector<uint32_t> all;
  index_->Candidates((*queries_)[0], everything, &scratch, &all);
  std::sort(all.begin(), all.end());
  ASSERT_EQ(all.size(), db_->descriptors.size());
  for (uint32_t i = 0; i < all.size(); ++i) ASSERT_EQ(all[i], i);
}

// Recall against exhaustive Hamming search. The queries come from another "session" (independent
// appearance drift), so even brute force returns a look-alike of another landmark for ~9 % of
// them: the index is judged by how much of brute force's result it reproduces.
struct RecallFigures {
  double exact = 0.0;     // the brute-force nearest observation is among the k returned
  double landmark = 0.0;  // an observation of the query's true landmark is among them
};

RecallFigures MeasureRecall(const InvertedMultiIndex& index, const LocalizationDatabase& db,
                            const std::vector<Descriptor>& queries,
                            const std::vector<uint32_t>& nearest,
                            const std::vector<uint32_t>& true_landmark,
                            const MultiIndexQueryOptions& options) {
  MultiIndexScratch scratch;
  std::vector<IndexMatch> matches;
  index.Query(queries, options, &scratch, &matches);
  RecallFigures r;
  for (uint32_t q = 0; q < queries.size(); ++q) {
    bool exact = false, landmark = false;
    for (const IndexMatch& m : matches) {
      if (m.query != q) continue;
      exact |= m.observation == nearest[q];
      landmark |= m.landmark == true_landmark[q];
      EXPECT_EQ(m.landmark, db.landmark_of[m.observation]);
      EXPECT_EQ(m.keyframe, db.keyframe_of[m.observation]);
      EXPECT_EQ(m.distance, HammingDistance(queries[q], db.descriptors[m.observation]));
    }
    r.exact += exact;
    r.landmark += landmark;
  }
  r.exact /= queries.size();
  r.landmark /= queries.size();
  return r;
}

TEST_F(InvertedMultiIndexTest, FindsTheBruteForceNearestNeighbourWithHighProbability) {
  std::vector<uint32_t> nearest, true_landmark;
  double brute_force_landmark = 0.0;
  for (uint32_t q = 0; q < queries_->size(); ++q) {
    nearest.push_back(BruteForceNearest((*queries_)[q]));
    true_landmark.push_back(20 * q);  // one query per 20 landmarks, see SetUpTestSuite
    brute_force_landmark += db_->landmark_of[nearest.back()] == true_landmark.back();
  }
  brute_force_landmark /= queries_->size();

  const MultiIndexQueryOptions defaults;  // k auto (2 at 96k), 400 candidates, Hamming re-rank
  const RecallFigures fast = MeasureRecall(*index_, *db_, *queries_, nearest, true_landmark, defaults);
  MultiIndexQueryOptions wide;
  wide.max_candidates = 1600;
  wide.max_cells = 1000;
  wide.words_per_half = 64;
  const RecallFigures slow = MeasureRecall(*index_, *db_, *queries_, nearest, true_landmark, wide);
  std::printf("brute force landmark recall %.3f; index (400 candidates) exact %.3f landmark %.3f; "
              "index (1600) exact %.3f landmark %.3f\n",
              brute_force_landmark, fast.exact, fast.landmark, slow.exact, slow.landmark);
  EXPECT_GT(brute_force_landmark, 0.85);
  EXPECT_GE(fast.landmark, 0.9 * brute_force_landmark);
  EXPECT_GT(fast.exact, 0.75);
  EXPECT_GT(slow.exact, 0.9);
  EXPECT_GE(slow.landmark, 0.95 * brute_force_landmark);
}

TEST_F(InvertedMultiIndexTest, VisitsCellsInMultiSequenceOrder) {
  // With one cell allowed, the candidates are exactly the cell of the two nearest words.
  MultiIndexQueryOptions one_cell;
  one_cell.max_cells = 1;
  MultiIndexScratch scratch;
  std::vector<uint32_t> candidates;
  const Descriptor& q = db_->descriptors[1234];
  index_->Candidates(q, one_cell, &scratch, &candidates);
  ASSERT_FALSE(candidates.empty());
  // The query is itself in the database: its own cell is the first one visited iff it is the
  // nearest (word1, word2), which holds by construction of the cells.
  EXPECT_NE(std::find(candidates.begin(), candidates.end(), 1234u), candidates.end());
  // Budgets are monotone: more cells, superset of candidates.
  MultiIndexQueryOptions more = one_cell;
  more.max_cells = 20;
  std::vector<uint32_t> larger;
  index_->Candidates(q, more, &scratch, &larger);
  for (uint32_t c : candidates) EXPECT_NE(std::find(larger.begin(), larger.end(), c), larger.end());
}

TEST_F(InvertedMultiIndexTest, ProjectedL2RankingReturnsKNeighbours) {
  MultiIndexQueryOptions options;
  options.ranking = CandidateRanking::kProjectedL2;
  options.num_neighbors = 3;
  MultiIndexScratch scratch;
  std::vector<IndexMatch> matches;
  index_->Query(std::span(queries_->data(), 10), options, &scratch, &matches);
  EXPECT_EQ(matches.size(), 30u);
  for (size_t i = 1; i < matches.size(); ++i) {
    if (matches[i].query == matches[i - 1].query) {
      EXPECT_GE(matches[i].distance, matches[i - 1].distance);
    }
  }
}

TEST_F(InvertedMultiIndexTest, SavesLoadsAndRejectsDamage) {
  const std::string path = (std::filesystem::temp_directory_path() / "loc_imi_test.bin").string();
  ASSERT_TRUE(index_->Save(path).ok());
  auto loaded = InvertedMultiIndex::Load(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  MultiIndexQueryOptions options;
  MultiIndexScratch scratch;
  std::vector<IndexMatch> a, b;
  index_->Query(*queries_, options, &scratch, &a);
  loaded->Query(*queries_, options, &scratch, &b);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].observation, b[i].observation);

  auto contents = core::ReadFileToString(path);
  ASSERT_TRUE(contents.ok());
  std::string damaged = *contents;
  damaged[damaged.size() / 2] ^= 0x40;
  ASSERT_TRUE(core::WriteFileAtomically(path, damaged).ok());
  auto corrupt = InvertedMultiIndex::Load(path);
  ASSERT_FALSE(corrupt.ok());
  EXPECT_EQ(corrupt.status().message().rfind(path + ": chunk '", 0), 0u) << corrupt.status().message();
  EXPECT_NE(corrupt.status().message().find(": checksum mismatch (corrupt file)"), std::string::npos)
      << corrupt.status().message();

  ASSERT_TRUE(core::WriteFileAtomically(path, contents->substr(0, contents->size() / 3)).ok());
  auto truncated = InvertedMultiIndex::Load(path);
  ASSERT_FALSE(truncated.ok());
  EXPECT_EQ(truncated.status().code(), core::StatusCode::kCorrupt);
  EXPECT_NE(truncated.status().message().find("(truncated file)"), std::string::npos)
      << truncated.status().message();
  std::filesystem::remove(path);
}

TEST(InvertedMultiIndexOptionsTest, Validates) {
  MultiIndexQueryOptions q;
  q.words_per_half = 0;
  EXPECT_EQ(q.Validate().message(), "multi-index query: words_per_half must be in [1, 256], got 0");
  MultiIndexBuildOptions b;
  b.num_words = 5000;
  EXPECT_EQ(b.Validate().message(), "multi-index: num_words must be in [1, 4096], got 5000");
}

}  // namespace
}  // namespace longmap::loc

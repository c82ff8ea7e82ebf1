#include "shared/loc/frame_localizer_options_io.h"

#include <gtest/gtest.h>

#include "tests/testing/temp_dir_test.h"

namespace longmap::loc {
namespace {

class FrameLocalizerOptionsIoTest : public testing::TempDirTest {};

TEST_F(FrameLocalizerOptionsIoTest, ReadsEveryGroupOverTheDefaults) {
  const std::string path = Write("l.yaml",
                                 "localizer:\n"
                                 "  camera_index: 1\n"
                                 "  keypoints: detected\n"
                                 "  max_keypoints: 300\n"
                                 "  min_keypoints: 40\n"
                                 "  detector: {max_features: 400, grid_cols: 5, border_px: 16}\n"
                                 "  brisk: {pattern_scale: 1.5, keypoint_size_px: 9.0}\n"
                                 "  retrieval: {num_neighbors: 5, ranking: projected_l2}\n"
                                 "  covisibility: {keyframe_fraction: 0.5, min_keyframes: 2}\n"
                                 "  ransac: {pixel_sigma: 3.0, min_inliers: 15, refine: false, "
                                 "seed: 7}\n");
  const auto o = LoadFrameLocalizerOptions(path);
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  const FrameLocalizerOptions d;
  EXPECT_EQ(o->camera_index, 1);
  EXPECT_EQ(o->keypoints, KeypointSource::kDetected);
  EXPECT_EQ(o->max_keypoints, 300);
  EXPECT_EQ(o->min_keypoints, 40);
  EXPECT_EQ(o->detector.max_features, 400);
  EXPECT_EQ(o->detector.grid_cols, 5);
  EXPECT_EQ(o->detector.grid_rows, d.detector.grid_rows);
  EXPECT_EQ(o->detector.border_px, 16);
  EXPECT_EQ(o->brisk.pattern_scale, 1.5f);
  EXPECT_EQ(o->brisk.keypoint_size_px, 9.0f);
  EXPECT_EQ(o->localizer.retrieval.num_neighbors, 5);
  EXPECT_EQ(o->localizer.retrieval.ranking, CandidateRanking::kProjectedL2);
  EXPECT_EQ(o->localizer.retrieval.max_cells, d.localizer.retrieval.max_cells);
  EXPECT_EQ(o->localizer.covisibility.keyframe_fraction, 0.5);
  EXPECT_EQ(o->localizer.covisibility.min_keyframes, 2);
  EXPECT_EQ(o->localizer.ransac.pixel_sigma, 3.0);
  EXPECT_EQ(o->localizer.ransac.min_inliers, 15);
  EXPECT_FALSE(o->localizer.ransac.refine);
  EXPECT_EQ(o->localizer.ransac.seed, 7u);
  EXPECT_EQ(o->localizer.ransac.confidence, d.localizer.ransac.confidence);
}

TEST_F(FrameLocalizerOptionsIoTest, ReadsOnlyTheLocalizerSectionOfADaemonConfig) {
  const auto shipped =
      LoadFrameLocalizerOptions(std::string(LONGMAP_SOURCE_DIR) + "/config/daemon.yaml");
  ASSERT_TRUE(shipped.ok()) << shipped.status().ToString();
  // The shipped file names the defaults.
  const FrameLocalizerOptions d;
  EXPECT_EQ(shipped->keypoints, d.keypoints);
  EXPECT_EQ(shipped->max_keypoints, d.max_keypoints);
  EXPECT_EQ(shipped->min_keypoints, d.min_keypoints);
  EXPECT_EQ(shipped->detector.max_features, d.detector.max_features);
  EXPECT_EQ(shipped->detector.min_fast_threshold, d.detector.min_fast_threshold);
  EXPECT_EQ(shipped->brisk.keypoint_size_px, d.brisk.keypoint_size_px);
  EXPECT_EQ(shipped->localizer.retrieval.words_per_half, d.localizer.retrieval.words_per_half);
  EXPECT_EQ(shipped->localizer.retrieval.max_hamming_distance,
            d.localizer.retrieval.max_hamming_distance);
  EXPECT_EQ(shipped->localizer.covisibility.min_component_matches,
            d.localizer.covisibility.min_component_matches);
  EXPECT_EQ(shipped->localizer.ransac.min_inlier_ratio, d.localizer.ransac.min_inlier_ratio);
  EXPECT_EQ(shipped->localizer.ransac.seed, d.localizer.ransac.seed);

  // Other sections are another reader's, even keys no reader knows.
  const auto other = LoadFrameLocalizerOptions(
      Write("d.yaml", "fusion: {min_inliers: 20, anything: 1}\nlocalizer: {max_keypoints: 200}\n"));
  ASSERT_TRUE(other.ok()) << other.status().ToString();
  EXPECT_EQ(other->max_keypoints, 200);
}

TEST_F(FrameLocalizerOptionsIoTest, UnknownKeyIsAnErrorNamingFileLineAndKey) {
  const std::string path = Write("l.yaml", "localizer:\n  ransac:\n    min_inlier: 3\n");
  const auto o = LoadFrameLocalizerOptions(path);
  ASSERT_FALSE(o.ok());
  EXPECT_EQ(o.status().message(),
            path + ":3: key 'localizer.ransac.min_inlier' is not a known option");
}

TEST_F(FrameLocalizerOptionsIoTest, IllTypedValuesAndUnknownNamesAreErrors) {
  const std::string typed = Write("t.yaml", "localizer:\n  max_keypoints: many\n");
  EXPECT_EQ(LoadFrameLocalizerOptions(typed).status().message(),
            typed + ":2: key 'localizer.max_keypoints' must be an integer, got 'many'");
  const std::string flag = Write("f.yaml", "localizer:\n  ransac: {refine: perhaps}\n");
  EXPECT_EQ(LoadFrameLocalizerOptions(flag).status().message(),
            flag + ":2: key 'localizer.ransac.refine' must be a boolean, got 'perhaps'");
  const std::string source = Write("s.yaml", "localizer:\n  keypoints: both\n");
  EXPECT_EQ(LoadFrameLocalizerOptions(source).status().message(),
            source + ":2: key 'localizer.keypoints' must be 'tracked' or 'detected', got 'both'");
  const std::string ranking = Write("r.yaml", "localizer:\n  retrieval:\n    ranking: cosine\n");
  EXPECT_EQ(LoadFrameLocalizerOptions(ranking).status().message(),
            ranking +
                ":3: key 'localizer.retrieval.ranking' must be 'hamming' or 'projected_l2', got "
                "'cosine'");
  const std::string seed = Write("n.yaml", "localizer:\n  ransac: {seed: -1}\n");
  EXPECT_EQ(LoadFrameLocalizerOptions(seed).status().message(),
            seed + ":2: key 'localizer.ransac.seed' must be >= 0, got -1");
}

TEST_F(FrameLocalizerOptionsIoTest, AFileWithoutTheSectionOrWithBadValuesIsAnError) {
  const std::string none = Write("n.yaml", "fusion: {min_inliers: 20}\n");
  EXPECT_EQ(LoadFrameLocalizerOptions(none).status().message(),
            none + ": no 'localizer' section");
  const std::string bad = Write("b.yaml", "localizer: {min_keypoints: 2}\n");
  EXPECT_EQ(LoadFrameLocalizerOptions(bad).status().message(),
            bad + ": localizer: min_keypoints: must be in [3, max_keypoints = 500], got 2");
}

}  // namespace
}  // namespace longmap::loc

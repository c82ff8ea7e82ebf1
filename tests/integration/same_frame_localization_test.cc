// The contract for the localization engine: a frame gives the same result through
// longmapd's localization path (a KeyframeFeaturesMsg into daemon::LocalizeKeyframe, options from
// the daemon's config reader) and through `longmap localize` (the binary, --config on the same
// file, per-frame --results): identical status, inliers and T_G_I, bit for bit.
//   - keypoints: detected: the daemon ignores the message's tracks and detects as localize does;
//   - keypoints: tracked, with the detector's own corners as the message's tracks: the tracked
//     path describes and queries them exactly as localize's detection does.

#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "daemon/daemon_options.h"
#include "daemon/keyframe_localization.h"
#include "shared/features/grid_detector.h"
#include "shared/io/asl_dataset.h"
#include "shared/loc/frame_localizer.h"
#include "shared/loc/localization_map_handle.h"
#include "tests/testing/cli_test.h"

namespace longmap {
namespace {

class SameFrameLocalizationTest : public testing::CliTest {
 protected:
  // sim (2 sessions, one route) -> ingest session_00 -> export-loc, as localize_cli_test.
  void BuildMap() {
    sim_ = Path("sim");
    testing::RunResult r = Run("sim city --out '" + sim_ +
                               "' --sessions 2 --duration-s 4 --stereo --route shared --seed 2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = Run("ingest '" + sim_ + "/session_00' -o '" + Path("s0.lmap") + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    loc_ = Path("s0.loc");
    r = Run("export-loc '" + Path("s0.lmap") + "' -o '" + loc_ + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  // `longmap localize --config config --results`: one JSON object per frame.
  std::vector<nlohmann::json> CliResults(const std::string& config) {
    const std::string results = Path("results.jsonl");
    const testing::RunResult r = Run("localize '" + loc_ + "' '" + sim_ +
                                     "/session_01' --stride 5 --max-frames 8 --config '" + config +
                                     "' --results '" + results + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::vector<nlohmann::json> lines;
    std::ifstream in(results);
    for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
    return lines;
  }

  // Compares each CLI frame with the daemon's path on the same image; `tracks_from_detector`
  // fills the message's tracks with GridDetector's corners (equal track lengths), else with a
  // grid of points that a detected-mode localizer must ignore. Returns the frames localized.
  int CompareWithDaemonPath(const std::string& config, bool tracks_from_detector) {
    const auto options = daemon::LoadDaemonOptions(config);
    EXPECT_TRUE(options.ok()) << options.status().ToString();
    if (!options.ok()) return 0;
    const auto dataset = io::AslDataset::Open(sim_ + "/session_01");
    EXPECT_TRUE(dataset.ok()) << dataset.status().ToString();
    if (!dataset.ok()) return 0;
    auto localizer = loc::FrameLocalizer::Create(dataset->rig(), options->localizer, nullptr);
    EXPECT_TRUE(localizer.ok()) << localizer.status().ToString();
    if (!localizer.ok()) return 0;
    auto map = loc::LoadLocalizationMapHandle(loc_);
    EXPECT_TRUE(map.ok()) << map.status().ToString();
    if (!map.ok() || !(*localizer)->Install(std::move(map).value()).ok()) return 0;
    const features::GridDetector detector(options->localizer.detector);

    const std::vector<nlohmann::json> cli = CliResults(config);
    EXPECT_EQ(cli.size(), 8u);
    int localized = 0;
    auto msg = std::make_unique<daemon::KeyframeFeaturesMsg>();
    for (const nlohmann::json& expected : cli) {
      const size_t f = expected["frame"].get<size_t>();
      SCOPED_TRACE("frame " + std::to_string(f));
      const auto image = dataset->LoadImage(0, f);
      EXPECT_TRUE(image.ok()) << image.status().ToString();
      if (!image.ok()) continue;
      // As the VIO thread fills it (vio_worker.cc): the image copied row by row, the tracks.
      msg->sequence = f + 1;
      msg->image.width = image->cols;
      msg->image.height = image->rows;
      msg->image.stride = image->cols;
      for (int r = 0; r < image->rows; ++r) {
        std::memcpy(msg->image.pixels + static_cast<size_t>(r) * image->cols, image->ptr(r),
                    static_cast<size_t>(image->cols));
      }
      std::vector<cv::Point2f> tracks;
      if (tracks_from_detector) {
        const auto corners = detector.Detect(*image, {});
        EXPECT_TRUE(corners.ok());
        if (!corners.ok()) continue;
        for (const cv::KeyPoint& k : *corners) tracks.push_back(k.pt);
      } else {
        for (int i = 0; i < 100; ++i) tracks.emplace_back(40.0f + 5.0f * i, 60.0f + 3.0f * i);
      }
      EXPECT_LE(tracks.size(), static_cast<size_t>(daemon::kMaxKeypoints));
      if (tracks.size() > static_cast<size_t>(daemon::kMaxKeypoints)) continue;
      msg->count = static_cast<int32_t>(tracks.size());
      for (size_t i = 0; i < tracks.size(); ++i) {
        msg->u_px[i] = tracks[i].x;
        msg->v_px[i] = tracks[i].y;
        msg->track_lengths[i] = 3;
      }

      const auto daemon_path = daemon::LocalizeKeyframe(*msg, localizer->get());
      EXPECT_TRUE(daemon_path.ok()) << daemon_path.status().ToString();
      if (!daemon_path.ok()) continue;
      const loc::LocalizationResult& r = daemon_path->result;
      EXPECT_EQ(expected["queried"].get<bool>(), daemon_path->queried);
      EXPECT_EQ(expected["num_keypoints"].get<int>(), daemon_path->num_keypoints);
      EXPECT_EQ(expected["status"].get<std::string>(), loc::LocalizationStatusName(r.status));
      EXPECT_EQ(expected["num_matches"].get<int>(), r.num_matches);
      EXPECT_EQ(expected["num_inliers"].get<size_t>(), r.inliers.size());
      if (!r.localized()) continue;
      ++localized;
      EXPECT_TRUE(r.T_G_I.has_value() && expected.contains("p_G_I"));
      if (!r.T_G_I || !expected.contains("p_G_I")) continue;
      const core::SE3& T = *r.T_G_I;
      EXPECT_EQ(expected["p_G_I"], nlohmann::json({T.t().x(), T.t().y(), T.t().z()}));
      EXPECT_EQ(expected["q_G_I"], nlohmann::json({T.q().x(), T.q().y(), T.q().z(), T.q().w()}));
    }
    return localized;
  }

  std::string sim_;
  std::string loc_;
};

TEST_F(SameFrameLocalizationTest, TheDaemonsPathAndLocalizeGiveTheSameResult) {
  BuildMap();
  // Non-default tuning in both configs, so a reader that ignored the file would show.
  std::ofstream(Path("detected.yaml")) << "localizer:\n"
                                          "  keypoints: detected\n"
                                          "  detector: {max_features: 500}\n"
                                          "  ransac: {pixel_sigma: 1.5}\n";
  const int detected = CompareWithDaemonPath(Path("detected.yaml"), /*tracks_from_detector=*/false);
  EXPECT_GE(detected, 6) << "too few frames localized for the comparison to mean much";

  std::ofstream(Path("tracked.yaml")) << "localizer:\n"
                                         "  keypoints: tracked\n"
                                         "  max_keypoints: 450\n"
                                         "  detector: {max_features: 450}\n";
  const int tracked = CompareWithDaemonPath(Path("tracked.yaml"), /*tracks_from_detector=*/true);
  EXPECT_GE(tracked, 6);
}

}  // namespace
}  // namespace longmap

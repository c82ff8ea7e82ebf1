// longmap localize LOCMAP DATASET [--config FILE] [--calib FILE] [--results FILE] [--json]:
// localizes every frame of the localizer's camera in an ASL dataset independently (no VIO prior)
// against a localization map, and scores the results when both the dataset and the map's
// keyframes have ground truth.
//
// The query is loc::FrameLocalizer, longmapd's engine, with the `localizer:` section of --config
// (config/daemon.yaml runs the robot's tuning) or its defaults. With no tracks offline, its
// keypoints are GridDetector's (`keypoints: tracked` falls back to detection for a frame without
// tracks; `detected` is what a daemon configured so queries too).
//
// Scoring: G (the map's frame) is aligned to the ground-truth world W once, by Umeyama (rigid) on
// the keyframes' estimated positions p_G(T_G_I) vs their ground-truth p_W(T_W_I) (--align yaw:
// yaw and translation only, for gravity-aligned maps whose route is too straight to fix the roll
// about it; se3 leaves that roll to noise and inflates rotation errors): a map error
// stays in the score instead of being fitted away per frame. Each localized frame's T_G_I is
// mapped to W and compared with the dataset's ground truth interpolated at the frame's IMU time
// (t_cam + the rig's time offset). A localization more than 10 m off is a false positive.

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "shared/core/atomic_file.h"
#include "shared/core/log.h"
#include "shared/core/resource_usage.h"
#include "shared/eval/alignment.h"
#include "shared/eval/map_alignment.h"
#include "shared/io/asl_dataset.h"
#include "shared/io/calibration.h"
#include "shared/loc/frame_localizer.h"
#include "shared/loc/frame_localizer_options_io.h"
#include "shared/loc/localization_map.h"
#include "shared/loc/localization_map_handle.h"
#include "shared/loc/thread_cpu_clock.h"

namespace longmap::cli {
namespace {

constexpr double kFalsePositiveDistanceM = 10.0;

// One frame's outcome as a line of --results (doubles round-trip through the JSON text).
nlohmann::json FrameResultJson(size_t frame, core::TimeNs t_ns, const loc::FrameLocalization& l) {
  const loc::LocalizationResult& r = l.result;
  nlohmann::json j = {{"frame", frame},
                      {"t_ns", t_ns},
                      {"queried", l.queried},
                      {"keypoints", loc::KeypointSourceName(l.keypoints)},
                      {"num_keypoints", l.num_keypoints},
                      {"status", loc::LocalizationStatusName(r.status)},
                      {"num_matches", r.num_matches},
                      {"num_correspondences", r.num_correspondences},
                      {"num_inliers", r.inliers.size()}};
  if (r.localized() && r.T_G_I) {
    const core::SE3& T = *r.T_G_I;
    j["p_G_I"] = {T.t().x(), T.t().y(), T.t().z()};
    j["q_G_I"] = {T.q().x(), T.q().y(), T.q().z(), T.q().w()};  // x y z w
  }
  return j;
}

}  // namespace

int RunLocalize(int argc, char** argv) {
  CLI::App app{"Localizes every frame of an ASL dataset on its own (no prior) against a localization map "
               "(export-loc), with longmapd's localization engine. With ground truth in the dataset and on the "
               "map's keyframes, aligns the map to the ground-truth world once and scores recall, false "
               "positives (> 10 m) and position error.",
               "longmap localize"};
  std::string loc_path, dataset_path, calib_path, config_path, results_path;
  bool json = false;
  int max_frames = -1;
  int stride = 1;
  std::string align_name = "se3";
  app.add_option("locmap", loc_path, "localization map (export-loc)")->required();
  app.add_option("dataset", dataset_path, "ASL dataset folder (holding mav0/)")->required();
  app.add_option("--config", config_path,
                 "yaml whose 'localizer:' section tunes the engine (e.g. config/daemon.yaml); other sections "
                 "are not read (default: the engine's defaults)");
  app.add_option("--calib", calib_path, "rig calibration (default: the dataset's sensor.yaml files)");
  app.add_option("--max-frames", max_frames, "localize at most this many frames (-1: all)")->capture_default_str();
  app.add_option("--stride", stride, "localize every stride-th frame")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--align", align_name, "alignment of the map to the ground truth: se3 (Umeyama) or yaw")
      ->capture_default_str()
      ->check(CLI::IsMember({"se3", "yaw"}));
  app.add_option("--results", results_path,
                 "write each frame's outcome here, one JSON object per line (status, inliers, T_G_I)");
  app.add_flag("--json", json, "print one JSON object as the last line of stdout");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  loc::FrameLocalizerOptions options;
  if (!config_path.empty()) {
    auto read = loc::LoadFrameLocalizerOptions(config_path);
    if (!read.ok()) return Fail("localize", read.status().ToString());
    options = *read;
  }
  auto loaded = loc::LoadLocalizationMap(loc_path);
  if (!loaded.ok()) return Fail("localize", loaded.status().ToString());
  // On the heap and never moved again: the engine points into it (localization_map.h).
  const auto map = std::make_shared<const loc::LocalizationMap>(std::move(loaded).value());
  auto dataset = io::AslDataset::Open(dataset_path);
  if (!dataset.ok()) return Fail("localize", dataset.status().ToString());
  sensors::Rig rig = dataset->rig();
  if (!calib_path.empty()) {
    auto calib = io::ReadRigCalibration(calib_path);
    if (!calib.ok()) return Fail("localize", calib.status().ToString());
    rig = std::move(calib).value();
  }
  const size_t camera_index = static_cast<size_t>(options.camera_index);
  if (rig.cameras.size() <= camera_index || dataset->num_cameras() <= camera_index) {
    return Fail("localize", dataset_path + ": no camera " + std::to_string(camera_index));
  }

  std::optional<eval::Sim3Transform> T_W_G;
  const bool can_score = dataset->ground_truth().has_value() && map->num_keyframes_with_ground_truth() >= 3;
  if (can_score) {
    auto aligned = eval::AlignMapToGroundTruth(
        *map, align_name == "yaw" ? eval::AlignmentMethod::kYaw : eval::AlignmentMethod::kSe3);
    if (!aligned.ok()) {
      LONGMAP_LOG_WARN("localize: cannot align the map to the ground truth ({}); results are not scored",
                       aligned.status().ToString());
    } else {
      T_W_G = *aligned;
    }
  } else {
    LONGMAP_LOG_WARN("localize: {} ground truth: results are not scored",
                     dataset->ground_truth() ? "the map's keyframes have no" : "the dataset has no");
  }

  loc::ThreadCpuClock cpu_clock;
  auto localizer = loc::FrameLocalizer::Create(rig, options, &cpu_clock);
  if (!localizer.ok()) return Fail("localize", localizer.status().ToString());
  if (auto installed = (*localizer)->Install(loc::MakeLocalizationMapHandle(map, loc_path)); !installed.ok()) {
    return Fail("localize", installed.status().ToString());
  }

  const auto& frames = dataset->frames(camera_index);
  std::vector<double> localize_ms, feature_ms, position_errors, rotation_errors_deg;
  int num_frames = 0, num_localized = 0, num_scored = 0, num_scored_localized = 0, false_positives = 0;
  std::string results;
  for (size_t f = 0; f < frames.size(); f += static_cast<size_t>(stride)) {
    if (max_frames >= 0 && num_frames >= max_frames) break;
    auto image = dataset->LoadImage(camera_index, f);
    if (!image.ok()) return Fail("localize", image.status().ToString());
    auto localized = (*localizer)->Localize({.image = *image});
    if (!localized.ok()) return Fail("localize", dataset_path + ": frame " + std::to_string(f) + ": " +
                                                     localized.status().ToString());
    const loc::LocalizationResult& result = localized->result;
    if (!results_path.empty()) results += FrameResultJson(f, frames[f].t_ns, *localized).dump() + "\n";
    feature_ms.push_back(localized->detect_ms + localized->describe_ms);
    if (localized->queried) localize_ms.push_back(result.timings.total_ms);
    ++num_frames;
    num_localized += result.localized();
    if (!T_W_G) continue;
    const auto gt = io::InterpolatePose(*dataset->ground_truth(), frames[f].t_ns + rig.time_offset_ns,
                                  /*max_gap_ns=*/100 * core::kNsPerMillisecond);
    if (!gt) continue;
    ++num_scored;
    if (!result.localized()) continue;
    ++num_scored_localized;
    const core::SE3 T_W_I = T_W_G->Apply(*result.T_G_I);
    const double error_m = core::TranslationDistance(T_W_I, *gt);
    position_errors.push_back(error_m);
    rotation_errors_deg.push_back(core::RotationDistance(T_W_I, *gt) * 180.0 / M_PI);
    false_positives += error_m > kFalsePositiveDistanceM;
  }
  if (!results_path.empty()) {
    if (core::Status s = core::WriteFileAtomically(results_path, results); !s.ok()) {
      return Fail("localize", s.ToString());
    }
  }
  const double recall = num_frames > 0 ? static_cast<double>(num_localized) / num_frames : 0.0;
  std::printf("%s on %s: %d of %d frames localized (recall %.3f), p50 %.2f ms, p99 %.2f ms (CPU)\n", dataset_path.c_str(),
              loc_path.c_str(), num_localized, num_frames, recall, core::Percentile(localize_ms, 0.5),
              core::Percentile(localize_ms, 0.99));
  if (T_W_G) {
    std::printf("scored %d frames with ground truth: %d false positives (> %.0f m), median position error %.3f m\n",
                num_scored, false_positives, kFalsePositiveDistanceM, core::Percentile(position_errors, 0.5));
  }
  if (json) {
    nlohmann::json summary = {{"command", "localize"},
                              {"locmap", loc_path},
                              {"dataset", dataset_path},
                              {"frames", num_frames},
                              {"localized", num_localized},
                              {"recall", recall},
                              {"p50_ms", core::Percentile(localize_ms, 0.5)},
                              {"p99_ms", core::Percentile(localize_ms, 0.99)},
                              {"feature_p50_ms", core::Percentile(feature_ms, 0.5)},
                              {"scored", T_W_G.has_value()},
                              {"alignment", align_name}};
    if (T_W_G) {
      summary["scored_frames"] = num_scored;
      summary["false_positives"] = false_positives;
      summary["median_position_error_m"] = core::Percentile(position_errors, 0.5);
      summary["median_rotation_error_deg"] = core::Percentile(rotation_errors_deg, 0.5);
      summary["max_position_error_m"] = core::Percentile(position_errors, 1.0);
    } else {
      summary["false_positives"] = nullptr;
      summary["median_position_error_m"] = nullptr;
    }
    PrintJsonLine(summary);
  }
  return 0;
}

}  // namespace longmap::cli

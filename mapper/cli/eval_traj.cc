// longmap eval-traj: ATE and RPE of an estimated trajectory against ground truth. A thin shell over
// shared/eval/trajectory_evaluation.h (and, with --locmap, shared/eval/map_alignment.h); the
// definitions it prints in --help are those of the library. It scores the poses longmapd records
// (--record-poses): the map-frame file with --locmap, the odom file SE(3)-aligned.

#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/command_line.h"
#include "shared/core/so3.h"
#include "shared/eval/map_alignment.h"
#include "shared/eval/trajectory_evaluation.h"
#include "shared/io/trajectory.h"
#include "shared/loc/localization_map.h"

namespace longmap::cli {
namespace {

constexpr const char* kCommand = "eval-traj";

constexpr const char* kDefinitions = R"(Definitions:
  Formats     tum: "t tx ty tz qx qy qz qw", t in s.  kitti: 12 numbers a line, the row-major
              3x4 [R|t], poses by index.  euroc: "timestamp [ns], p_x, p_y, p_z, q_w, q_x, q_y,
              q_z[, v, b_w, b_a]" (state_groundtruth_estimate0/data.csv).  auto: comma separated
              -> euroc, 12 fields -> kitti, 8 -> tum.
  Association by timestamp (TUM associate.py): every (gt, est) pair with |dt| <= max-dt is a
              candidate; candidates are taken by increasing |dt| and kept if neither pose is
              paired yet, so each pose is used at most once. With a KITTI file: by index, and
              the pose counts must be equal.
  Alignment   S = (s, R, t) minimizing sum_i |p_gt_i - (s R p_est_i + t)|^2 over the associated
              positions (orientations unused). se3: Umeyama, s = 1. sim3: Umeyama with scale.
              yaw: R a rotation about z only (4 DoF, closed form), for gravity-aligned VIO: a
              roll/pitch error of the estimate stays in the errors. none: S = identity.
              'scale' is s, the factor from estimate lengths to ground-truth lengths: an estimate
              2.5 times too large has scale 0.4. The reported transform maps the estimate into
              the ground-truth frame: p_gt = s R p_est + t.
  --locmap    the estimate is in the frame G of this localization map (longmapd's map-frame
              poses): G is aligned to the ground-truth world W once, on the map's keyframes that
              carry ground truth (their estimated vs true positions, by --align: se3 or yaw), and
              the estimate is mapped through that T_W_G and scored with no further alignment, so
              the map's own error stays in the score (alignment "map_ground_truth").
  ATE         e_i = |p_gt_i - (s R p_est_i + t)| in m; rmse = sqrt(mean e_i^2), mean, median,
              std (population), min, max over the associated poses.
  RPE         with --rpe-delta-m D (evo_rpe --delta D --delta_unit m, all_pairs off): walk the
              associated ground-truth poses accumulating travelled distance; whenever it reaches
              D (>= D) mark the pose and restart the distance from it. Consecutive marks (i, j)
              are the pairs (as in evo, the stretch before the first mark is not a pair).
              E_ij = (G_i^-1 G_j)^-1 (A_i^-1 A_j) with G the ground truth and A the estimate
              mapped by S (so scaled by s with sim3); translation error |t(E_ij)| in m, rotation
              error the angle of R(E_ij) in degrees; rmse, mean, median, std, min, max over pairs.
Exit status 0 on success, 1 on any error (the message names the file).)";

core::Expected<io::Trajectory> Read(const std::string& path, const std::string& format_name) {
  if (format_name == "auto") return io::ReadTrajectoryDetectingFormat(path);
  LONGMAP_ASSIGN_OR_RETURN(const io::TrajectoryFormat format,
                           io::TrajectoryFormatFromName(format_name));
  return io::ReadTrajectory(path, format);
}

nlohmann::json StatisticsJson(const eval::ErrorStatistics& s) {
  return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
          {"std", s.std},     {"min", s.min},   {"max", s.max}};
}

nlohmann::json AlignmentJson(const eval::Sim3Transform& S, eval::AlignmentMethod method) {
  const Eigen::Matrix4d M = S.Matrix();
  const Eigen::Quaterniond& q = S.T_G_E.q();
  nlohmann::json matrix = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) matrix.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
  return {{"method", eval::AlignmentMethodName(method)},
          {"scale", S.scale},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"translation_m", {S.T_G_E.t().x(), S.T_G_E.t().y(), S.T_G_E.t().z()}},
          {"matrix", matrix}};  // [s R, t; 0 0 0 1], p_gt = matrix * [p_est; 1]
}

void PrintStatistics(const char* label, const eval::ErrorStatistics& s, const char* unit) {
  std::printf("%s rmse %.6f %s  mean %.6f  median %.6f  std %.6f  min %.6f  max %.6f  (%zu)\n",
              label, s.rmse, unit, s.mean, s.median, s.std, s.min, s.max, s.count);
}

}  // namespace

int RunEvalTraj(int argc, char** argv) {
  CLI::App app{"Absolute and relative trajectory error of an estimate against ground truth.",
               "longmap eval-traj"};
  std::string gt_path, est_path, locmap_path;
  std::string gt_format = "auto", est_format = "auto", align = "se3";
  double max_dt_ms = 10.0;
  double rpe_delta_m = 0.0;
  bool json = false;
  const std::vector<std::string> kFormats = {"auto", "tum", "kitti", "euroc"};
  app.add_option("--gt", gt_path, "ground-truth trajectory file")->required();
  app.add_option("--est", est_path, "estimated trajectory file")->required();
  app.add_option("--gt-format", gt_format, "auto|tum|kitti|euroc")
      ->check(CLI::IsMember(kFormats))
      ->capture_default_str();
  app.add_option("--est-format", est_format, "auto|tum|kitti|euroc")
      ->check(CLI::IsMember(kFormats))
      ->capture_default_str();
  app.add_option(
      "--locmap", locmap_path,
      "the estimate is in this localization map's frame: align the map's keyframes "
      "to the ground truth (--align se3|yaw) and score the poses through it as they are");
  app.add_option("--align", align, "se3|sim3|yaw|none")
      ->check(CLI::IsMember({"se3", "sim3", "yaw", "none"}))
      ->capture_default_str();
  app.add_option("--max-dt-ms", max_dt_ms, "largest |t_gt - t_est| associated, ms")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  CLI::Option* rpe_option =
      app.add_option("--rpe-delta-m", rpe_delta_m, "RPE path delta D in metres (no RPE if unset)")
          ->check(CLI::PositiveNumber);
  AddJsonFlag(&app, &json);
  app.footer(kDefinitions);
  if (const std::optional<int> exit_code = ParseCommandLine(&app, argc, argv)) return *exit_code;

  const core::Expected<io::Trajectory> gt = Read(gt_path, gt_format);
  if (!gt.ok()) return Fail(kCommand, "ground truth: " + gt.status().ToString());
  core::Expected<io::Trajectory> est = Read(est_path, est_format);
  if (!est.ok()) return Fail(kCommand, "estimate: " + est.status().ToString());

  eval::TrajectoryEvaluationOptions options;
  options.alignment = eval::AlignmentMethodFromName(align).value();  // checked by CLI11
  std::optional<eval::Sim3Transform> T_W_G;                          // with --locmap
  const eval::AlignmentMethod map_alignment = options.alignment;
  if (!locmap_path.empty()) {
    if (map_alignment != eval::AlignmentMethod::kSe3 &&
        map_alignment != eval::AlignmentMethod::kYaw) {
      return Fail(kCommand,
                  "--locmap aligns the map rigidly: --align must be se3 or yaw, got " + align);
    }
    const core::Expected<loc::LocalizationMap> map = loc::LoadLocalizationMap(locmap_path);
    if (!map.ok()) return Fail(kCommand, map.status().ToString());
    core::Expected<eval::Sim3Transform> aligned = eval::AlignMapToGroundTruth(*map, map_alignment);
    if (!aligned.ok()) return Fail(kCommand, locmap_path + ": " + aligned.status().ToString());
    T_W_G = *aligned;
    for (io::StampedPose& pose : est->poses) pose.T_W_B = T_W_G->Apply(pose.T_W_B);
    options.alignment = eval::AlignmentMethod::kNone;
  }
  options.timestamp_association.max_dt_ns = core::MillisecondsToNs(max_dt_ms);
  if (rpe_option->count() > 0) options.rpe_delta_m = rpe_delta_m;
  const core::Expected<eval::TrajectoryEvaluation> evaluation =
      eval::EvaluateTrajectory(*gt, *est, options);
  if (!evaluation.ok()) {
    return Fail(kCommand, gt_path + " vs " + est_path + ": " + evaluation.status().ToString());
  }
  const eval::TrajectoryEvaluation& r = *evaluation;
  const bool by_index = r.association == eval::AssociationMethod::kIndex;

  std::printf("ground truth %s (%s, %zu poses), estimate %s (%s, %zu poses)\n", gt_path.c_str(),
              io::TrajectoryFormatName(gt->source_format), r.gt_poses, est_path.c_str(),
              io::TrajectoryFormatName(est->source_format), r.est_poses);
  if (by_index) {
    std::printf("associated %zu poses by index\n", r.pairs.size());
  } else {
    std::printf("associated %zu poses by timestamp (max dt %g ms)\n", r.pairs.size(), max_dt_ms);
  }
  // The transform that took the estimate into the ground truth's frame.
  const eval::Sim3Transform& S = T_W_G ? *T_W_G : r.S_G_E;
  const Eigen::Vector3d& t = S.T_G_E.t();
  std::printf("alignment %s: scale %.9f, rotation %.6f deg, translation [%.6f %.6f %.6f] m\n",
              T_W_G
                  ? ("map_ground_truth (" + align + " on " + locmap_path + "'s keyframes)").c_str()
                  : align.c_str(),
              S.scale, core::LogSO3(S.T_G_E.q()).norm() * 180.0 / M_PI, t.x(), t.y(), t.z());
  PrintStatistics("ATE          ", r.ate.stats_m, "m");
  if (r.rpe) {
    std::printf("RPE over %g m path, %zu pairs:\n", rpe_delta_m, r.rpe->pairs.size());
    PrintStatistics("  translation", r.rpe->translation_m, "m");
    PrintStatistics("  rotation   ", r.rpe->rotation_deg, "deg");
  }

  if (json) {
    nlohmann::json summary = {
        {"command", kCommand},
        {"gt", gt_path},
        {"est", est_path},
        {"gt_format", io::TrajectoryFormatName(gt->source_format)},
        {"est_format", io::TrajectoryFormatName(est->source_format)},
        {"gt_poses", r.gt_poses},
        {"est_poses", r.est_poses},
        {"association", by_index ? "index" : "timestamp"},
        {"max_dt_ms", max_dt_ms},
        {"poses", r.pairs.size()},
        {"align", T_W_G ? "map_ground_truth" : align},
        {"scale", S.scale},
        {"alignment", AlignmentJson(S, T_W_G ? map_alignment : options.alignment)},
        {"ate_rmse_m", r.ate.stats_m.rmse},
        {"ate_mean_m", r.ate.stats_m.mean},
        {"ate_median_m", r.ate.stats_m.median},
        {"ate_std_m", r.ate.stats_m.std},
        {"ate_min_m", r.ate.stats_m.min},
        {"ate_max_m", r.ate.stats_m.max},
    };
    if (T_W_G) summary["locmap"] = locmap_path;
    if (r.rpe) {
      summary["rpe_delta_m"] = rpe_delta_m;
      summary["rpe_pairs"] = r.rpe->pairs.size();
      summary["rpe_trans_rmse_m"] = r.rpe->translation_m.rmse;
      summary["rpe_rot_rmse_deg"] = r.rpe->rotation_deg.rmse;
      summary["rpe_trans_m"] = StatisticsJson(r.rpe->translation_m);
      summary["rpe_rot_deg"] = StatisticsJson(r.rpe->rotation_deg);
    }
    PrintJsonLine(summary);
  }
  return 0;
}

}  // namespace longmap::cli

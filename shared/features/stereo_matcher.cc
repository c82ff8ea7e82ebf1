#include "shared/features/stereo_matcher.h"

#include <cmath>
#include <string>

#include "shared/features/epipolar.h"
#include "shared/features/feature_prediction.h"
#include "shared/core/text.h"

namespace longmap::features {
namespace {

constexpr double kMinBaselineM = 1e-3;

core::Status CheckImageSize(const ImagePyramid& pyramid, const sensors::Camera& camera,
                            const char* which) {
  if (pyramid.width() != camera.width() || pyramid.height() != camera.height()) {
    return core::InvalidArgument(
        std::string("StereoMatcher::Match: ") + which + " image is " +
        std::to_string(pyramid.width()) + "x" + std::to_string(pyramid.height()) + ", its camera " +
        std::to_string(camera.width()) + "x" + std::to_string(camera.height()));
  }
  return core::Status::Ok();
}

}  // namespace

core::Status StereoMatcherOptions::Validate() const {
  if (!(depth_prior_m > 0.0 && std::isfinite(depth_prior_m))) {
    return core::InvalidArgument(
        "StereoMatcherOptions.depth_prior_m: expected a positive depth in "
        "m, got " +
        core::FormatDouble(depth_prior_m));
  }
  if (!(max_epipolar_error_px > 0.0 && max_epipolar_error_px < 1e3)) {
    return core::InvalidArgument(
        "StereoMatcherOptions.max_epipolar_error_px: expected in (0, 1000) "
        "px, got " +
        core::FormatDouble(max_epipolar_error_px));
  }
  LONGMAP_RETURN_IF_ERROR(klt.Validate().WithContext("StereoMatcherOptions.klt"));
  return seeded_klt.Validate().WithContext("StereoMatcherOptions.seeded_klt");
}

core::Expected<StereoMatcher> StereoMatcher::Create(const sensors::Camera& left,
                                                    const sensors::Camera& right,
                                                    const core::SE3& T_C1_C0,
                                                    const StereoMatcherOptions& options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  const double baseline_m = T_C1_C0.t().norm();
  if (!(baseline_m >= kMinBaselineM)) {
    return core::InvalidArgument("StereoMatcher: baseline |t_C1_C0| = " +
                                 core::FormatDouble(baseline_m) + " m, expected >= 0.001 m");
  }
  return StereoMatcher(left, right, T_C1_C0, options);
}

core::Expected<StereoMatcher> StereoMatcher::FromRig(const sensors::Rig& rig, int left, int right,
                                                     const StereoMatcherOptions& options) {
  const int n = static_cast<int>(rig.cameras.size());
  if (left < 0 || left >= n || right < 0 || right >= n || left == right) {
    return core::InvalidArgument("StereoMatcher::FromRig: camera indices " + std::to_string(left) +
                                 ", " + std::to_string(right) + " for a rig of " +
                                 std::to_string(n) + " cameras");
  }
  const core::SE3 T_C1_C0 = rig.cameras[right].T_I_C.Inverse() * rig.cameras[left].T_I_C;
  return Create(rig.cameras[left].camera, rig.cameras[right].camera, T_C1_C0, options);
}

std::vector<size_t> StereoMatcher::Verify(const std::vector<int>& index,
                                          const std::vector<Eigen::Vector3d>& bearings,
                                          const KltResult& klt, StereoMatches* out) const {
  const Eigen::Matrix3d R = T_C1_C0_.R();
  const Eigen::Vector3d& t = T_C1_C0_.t();
  const double max_sine =
      std::sin(std::min(options_.max_epipolar_error_px / right_.MeanFocalLength(), 1.5));
  std::vector<size_t> failed;
  for (size_t j = 0; j < index.size(); ++j) {
    const int i = index[j];
    StereoOutcome& outcome = out->outcomes[i];
    Eigen::Vector3d f1;
    if (klt.outcomes[j] == KltOutcome::kForwardBackward) {
      outcome = StereoOutcome::kForwardBackward;
    } else if (!klt.tracked(j) ||
               !right_.Unproject(Eigen::Vector2d(klt.points[j].x, klt.points[j].y), &f1)) {
      outcome = StereoOutcome::kKltLost;
    } else {
      const Eigen::Vector3d u = R * bearings[j];
      // In the epipolar plane, f1 = normalize(d u + t) sweeps from the epipole t (d = 0) to u
      // (d = inf); w, the part of t orthogonal to u, points to that side: f1 . w >= 0 for d > 0.
      const Eigen::Vector3d w = t - t.dot(u) * u;
      const double w_norm = w.norm();
      if (EpipolarSine(t, u, f1) > max_sine) {
        outcome = StereoOutcome::kEpipolar;
      } else if (w_norm > 1e-9 && f1.dot(w) / w_norm < -max_sine) {
        outcome = StereoOutcome::kBehind;
      } else {
        outcome = StereoOutcome::kMatched;
        out->points_right[i] = klt.points[j];
        out->bearings_right[i] = f1;
      }
    }
    if (outcome != StereoOutcome::kMatched) failed.push_back(j);
  }
  return failed;
}

core::Expected<StereoMatches> StereoMatcher::Match(
    const ImagePyramid& left, const ImagePyramid& right,
    const std::vector<cv::Point2f>& points_left,
    const std::vector<Eigen::Vector3d>& bearings_left,
    const std::vector<cv::Point2f>* seeds_right) const {
  if (points_left.size() != bearings_left.size()) {
    return core::InvalidArgument("StereoMatcher::Match: " + std::to_string(bearings_left.size()) +
                                 " bearings for " + std::to_string(points_left.size()) + " points");
  }
  if (seeds_right != nullptr && seeds_right->size() != points_left.size()) {
    return core::InvalidArgument("StereoMatcher::Match: " + std::to_string(seeds_right->size()) +
                                 " seeds for " + std::to_string(points_left.size()) + " points");
  }
  LONGMAP_RETURN_IF_ERROR(CheckImageSize(left, left_, "left"));
  LONGMAP_RETURN_IF_ERROR(CheckImageSize(right, right_, "right"));
  const size_t n = points_left.size();
  StereoMatches out;
  out.points_right.assign(n, cv::Point2f(-1.0f, -1.0f));
  out.bearings_right.assign(n, Eigen::Vector3d::Zero());
  out.outcomes.assign(n, StereoOutcome::kNoBearing);

  // Only features with a bearing are tracked: from a seed when there is one, else from the depth
  // prior (and so are the seeded ones that fail).
  struct Batch {
    std::vector<int> index;
    std::vector<cv::Point2f> from;
    std::vector<Eigen::Vector3d> bearings;
    std::vector<cv::Point2f> guess;
    void Add(int i, const cv::Point2f& p, const Eigen::Vector3d& f) {
      index.push_back(i);
      from.push_back(p);
      bearings.push_back(f);
    }
  };
  Batch seeded, prior;
  prior.index.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    if (!bearings_left[i].allFinite()) continue;
    const bool has_seed = seeds_right != nullptr && std::isfinite((*seeds_right)[i].x) &&
                          std::isfinite((*seeds_right)[i].y);
    if (has_seed) {
      seeded.Add(static_cast<int>(i), points_left[i], bearings_left[i]);
      seeded.guess.push_back((*seeds_right)[i]);
    } else {
      prior.Add(static_cast<int>(i), points_left[i], bearings_left[i]);
    }
  }
  out.num_seeded = static_cast<int>(seeded.index.size());
  if (!seeded.index.empty()) {
    LONGMAP_ASSIGN_OR_RETURN(
        const KltResult klt,
        TrackKlt(left, right, seeded.from, &seeded.guess, options_.seeded_klt));
    for (size_t j : Verify(seeded.index, seeded.bearings, klt, &out)) {
      prior.Add(seeded.index[j], seeded.from[j], seeded.bearings[j]);
      ++out.num_seed_fallbacks;
    }
  }
  if (!prior.index.empty()) {
    PredictAtDepth(right_, T_C1_C0_, options_.depth_prior_m, prior.from, prior.bearings,
                   &prior.guess);
    LONGMAP_ASSIGN_OR_RETURN(const KltResult klt,
                             TrackKlt(left, right, prior.from, &prior.guess, options_.klt));
    Verify(prior.index, prior.bearings, klt, &out);
  }
  for (StereoOutcome o : out.outcomes) {
    out.num_matched += o == StereoOutcome::kMatched ? 1 : 0;
    out.num_epipolar_rejected += o == StereoOutcome::kEpipolar ? 1 : 0;
    out.num_behind_rejected += o == StereoOutcome::kBehind ? 1 : 0;
  }
  return out;
}

}  // namespace longmap::features

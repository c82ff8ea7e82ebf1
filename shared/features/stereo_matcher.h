#pragma once

// Stereo correspondences between two calibrated cameras of a rig (cam0 = left, cam1 = right, any
// camera models): each left feature is predicted in the right image at an assumed depth
// (feature_prediction.h), refined by pyramidal KLT with a forward-backward check, and kept only
// if the two bearings satisfy the epipolar constraint of the calibrated extrinsics T_C1_C0
// (epipolar.h) to within max_epipolar_error_px, and the rays meet in front of camera0 (the right
// bearing lies between the epipole and the point at infinity, not beyond infinity).
//
// The depth prior only seeds the search: KLT's pyramid covers disparities of about
// +-window * 2^max_level / 2 px around it (+-36 px with the defaults), e.g. depths 1 m to
// infinity for EuRoC's 11 cm baseline at f = 458 px and a 3 m prior (17 px). Both pyramids
// need max_level >= klt.max_level (FeatureTrackerOptions::pyramid's default is).
//
// A feature whose track was matched in the previous frame can be given a seed instead: its
// previous disparity applied to its new left pixel (vio::VisualFrontend does this). Between two frames
// at 20 Hz a disparity changes by a pixel or two, so the seeded search runs on seeded_klt's
// shallower pyramid (levels 0-1: half the KLT work of levels 0-3, since every level costs the
// same window of work; on a sim city session the front end went from 10.1 to 7.9 ms per frame); a seeded feature that fails any check is searched again from the depth
// prior with the full pyramid, so a wrong seed costs time, never a match.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/features/image_pyramid.h"
#include "shared/features/klt_tracker.h"
#include "shared/sensors/camera.h"
#include "shared/sensors/rig.h"

namespace longmap::features {

struct StereoMatcherOptions {
  double depth_prior_m = 3.0;          // depth along the left ray that seeds KLT (m)
  double max_epipolar_error_px = 1.0;  // limit on the right bearing's angle from the epipolar
                                       // plane (px, through the right camera's mean focal length)
  KltOptions klt = [] {                // left -> right tracking, forward-backward included;
    KltOptions o;                      // one level more than frame to frame: disparities
    o.max_level = 3;                   // vary more than IMU-predicted flow does
    return o;
  }();
  KltOptions seeded_klt = [] {  // the same from a seed (the track's previous disparity):
    KltOptions o;               // +-9 px around it
    o.max_level = 1;
    return o;
  }();

  core::Status Validate() const;
};

enum class StereoOutcome : uint8_t {
  kMatched = 0,
  kNoBearing,        // the left pixel does not unproject
  kKltLost,          // KLT lost it, or it converged outside the right image
  kForwardBackward,  // the right -> left track did not return
  kEpipolar,         // off the epipolar plane by more than the threshold
  kBehind,           // on the plane, but the rays diverge (negative depth)
};

struct StereoMatches {
  std::vector<cv::Point2f> points_right;        // px in the right image (where kMatched)
  std::vector<Eigen::Vector3d> bearings_right;  // unit, right camera frame (where kMatched)
  std::vector<StereoOutcome> outcomes;          // one per left feature
  int num_matched = 0;
  int num_seeded = 0;           // features searched from a seed
  int num_seed_fallbacks = 0;   // of those, searched again from the depth prior
  int num_epipolar_rejected = 0;
  int num_behind_rejected = 0;

  bool matched(size_t i) const { return outcomes[i] == StereoOutcome::kMatched; }
};

class StereoMatcher {
 public:
  // T_C1_C0 maps left-camera points into the right camera. Errors: invalid options, a baseline
  // under 1 mm.
  static core::Expected<StereoMatcher> Create(const sensors::Camera& left,
                                              const sensors::Camera& right,
                                              const core::SE3& T_C1_C0,
                                              const StereoMatcherOptions& options);
  // From rig cameras `left` and `right`: T_C1_C0 = T_I_C1^-1 * T_I_C0.
  static core::Expected<StereoMatcher> FromRig(const sensors::Rig& rig, int left, int right,
                                               const StereoMatcherOptions& options);

  // Matches left features (px, and their unit bearings in the left camera, as FeatureTracker
  // keeps them) into the right image. Pyramids must match their camera's image size.
  // seeds_right, when given (one per feature), is where to start the search in the right image
  // (px); a non-finite seed means none (the depth prior's prediction).
  core::Expected<StereoMatches> Match(const ImagePyramid& left, const ImagePyramid& right,
                                      const std::vector<cv::Point2f>& points_left,
                                      const std::vector<Eigen::Vector3d>& bearings_left,
                                      const std::vector<cv::Point2f>* seeds_right = nullptr) const;

  const core::SE3& T_C1_C0() const { return T_C1_C0_; }
  const StereoMatcherOptions& options() const { return options_; }

 private:
  StereoMatcher(const sensors::Camera& left, const sensors::Camera& right, const core::SE3& T_C1_C0,
                const StereoMatcherOptions& options)
      : left_(left), right_(right), T_C1_C0_(T_C1_C0), options_(options) {}

  sensors::Camera left_;
  sensors::Camera right_;
  core::SE3 T_C1_C0_;
  // The checks after KLT for features [index] of the left image; fills `out` for those that
  // pass and returns the positions j (into index) of those that fail.
  std::vector<size_t> Verify(const std::vector<int>& index,
                             const std::vector<Eigen::Vector3d>& bearings, const KltResult& klt,
                             StereoMatches* out) const;

  StereoMatcherOptions options_;
};

}  // namespace longmap::features

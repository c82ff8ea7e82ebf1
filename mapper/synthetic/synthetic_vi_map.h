#pragma once

// A synthetic visual-inertial map with known truth, for the optimizer's tests and for
// `longmap bench-ba` at the paper's scale (21k keyframes, 435k landmarks, 7.3M observations). It
// is its own library target (longmap::mapper_synthetic), not part of longmap_mapper.
//
// Every mission drives one lap of the same closed route (a smooth loop, different start phases and
// heights per mission), so missions overlap everywhere, as a merged multi-session map does after
// landmark merging. Landmarks stand beside the route (2-10 m to either side, -1..4 m high); a
// forward-looking pinhole-radtan camera (EuRoC cam0 intrinsics) sees those within max_range_m,
// and each visible one is observed with the probability that makes the total hit `observations`
// (a detector and matcher that do not find everything). This gives the paper's problem structure:
// ~350 observations per keyframe, ~17 observers per landmark, spread over a window of consecutive
// keyframes of several missions. A landmark belongs to the mission of its first observer.
//
// The IMU is synthesized from the route at imu_rate_hz as an integrating sensor reports it: sample
// k covers [t_k, t_k+1] with the mean specific force and the rotation increment,
//   accel_k = R_k^T ((v_k+1 - v_k) / dt - g_W) + b_a + n_a
//   gyro_k  = Log(R_k^T R_k+1) / dt + b_g + n_g
// so that preintegration, which holds each sample until the next, reproduces the true motion
// (point samples of the analytic a_W and omega_I would leave a first-order hold error of several
// noise sigmas on a tight loop). Noise: ImuNoise's discretization, with bias random walks. The
// stored estimate is the truth perturbed by the *_noise options (except each mission's first
// vertex, which stays true so a fixed gauge is at truth).

#include <cstdint>
#include <unordered_map>

#include <Eigen/Core>

#include "shared/core/status.h"
#include "shared/map/map.h"
#include "shared/vio/imu_preintegration.h"

namespace longmap::synthetic {

struct SyntheticViMapOptions {
  int num_missions = 1;
  int keyframes = 120;              // total over all missions
  int landmarks = 3000;             // placed; those seen fewer than twice are dropped
  int64_t observations = 0;         // target total; 0 observes every visible landmark
  double keyframe_spacing_m = 0.5;  // m between keyframes (on average along the route)
  double speed_mps = 1.0;           // mean speed along the route
  double imu_rate_hz = 200.0;
  double max_range_m = 20.0;    // farthest landmark a camera observes
  double pixel_noise_px = 0.5;  // standard deviation of keypoint noise (also uncertainty_px)
  bool imu_noise = true;        // white noise and bias random walk (EuRoC ADIS16448 levels)
  // Perturbations of the stored estimate (standard deviations per axis).
  double position_noise_m = 0.0;
  double rotation_noise_rad = 0.0;
  double velocity_noise_mps = 0.0;
  double landmark_noise_m = 0.0;
  bool zero_biases = false;  // store zero biases instead of the true ones
  bool descriptors = true;   // fill keypoint descriptors (the map's real memory footprint)
  bool keep_truth = true;    // fill SyntheticViMap's truth tables
  uint64_t seed = 1;

  core::Status Validate() const;
};

struct SyntheticViMap {
  map::Map map;
  // The truth, in each vertex's / landmark's mission frame.
  std::unordered_map<map::VertexId, vio::NavState> true_states;
  std::unordered_map<map::LandmarkId, Eigen::Vector3d> true_p_M;
};

// `ids` provides every id. Fails on invalid options.
core::Expected<SyntheticViMap> BuildSyntheticViMap(const SyntheticViMapOptions& options,
                                                   map::IdGenerator* ids);

}  // namespace longmap::synthetic

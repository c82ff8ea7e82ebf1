#pragma once

// Synthetic visual-inertial data with known truth for the estimator's tests and benchmark: an
// analytic trajectory (a figure-eight with a turning yaw and a rocking roll and pitch), random
// landmarks on the walls, floor and ceiling of a room, IMU samples at 200 Hz with EuRoC noise and
// bias random walk, and per-frame observations projected through real pinhole-radtan cameras
// (EuRoC's cam0 intrinsics, a 0.11 m stereo baseline) with Gaussian pixel noise. A front end is
// imitated: tracks continue while their point stays visible, a budget of features per frame is
// refilled with new tracks, a point that reappears gets a new track id.

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/core/time.h"
#include "shared/sensors/imu.h"
#include "shared/sensors/rig.h"
#include "shared/vio/imu_preintegration.h"
#include "shared/vio/vio_types.h"

namespace longmap::vio::testing {

struct SceneOptions {
  bool stereo = true;
  double duration_s = 30.0;
  double frame_rate_hz = 20.0;
  double imu_rate_hz = 200.0;
  double pixel_sigma = 0.7;  // px
  int max_features = 120;    // tracks per frame (cam0)
  int num_landmarks = 4000;
  bool still = false;        // the rig stands still at the trajectory's start pose
  double speed_scale = 1.0;  // time scaling of the figure-eight (1: up to ~2.5 m/s)
  Eigen::Vector3d gyro_bias0 = Eigen::Vector3d(0.01, -0.008, 0.012);  // rad/s
  Eigen::Vector3d accel_bias0 = Eigen::Vector3d(0.05, -0.04, 0.06);   // m/s^2
  bool bias_random_walk = true;
  // Frames in [blackout_begin_s, blackout_end_s) carry no observations (forced tracking loss).
  double blackout_begin_s = -1.0;
  double blackout_end_s = -1.0;
  uint32_t seed = 7;
};

struct SceneFrame {
  FrameObservations observations;
  NavState truth;  // body state at the frame time (biases: the true ones)
};

struct Scene {
  sensors::Rig rig;
  std::vector<sensors::ImuSample> imu;  // time-ordered, covering [t0, t_end]
  std::vector<SceneFrame> frames;
  core::TimeNs t0_ns = 0;
};

// The trajectory's truth at t seconds from the start.
NavState TrajectoryState(const SceneOptions& options, double t_s);

Scene MakeScene(const SceneOptions& options);

// Distance travelled over the frames (m).
double PathLength(const Scene& scene);

// What the imitated front ends deliver: the pixel `uv_px` of track `track_id` with Gaussian noise
// of `sigma_px` (px), appended to `camera`.
void AddNoisyObservation(uint64_t track_id, const Eigen::Vector2d& uv_px, double sigma_px,
                         std::normal_distribution<double>* normal, std::mt19937* rng,
                         std::vector<FeatureObservation>* camera);
// rows x cols of independent standard normal entries (row-major draw order).
Eigen::MatrixXd RandomGaussianMatrix(int rows, int cols, std::mt19937* rng);

// A deterministic order: by track id (unordered_map iteration is not portable across libraries).
void SortByTrack(FrameObservations* frame);

}  // namespace longmap::vio::testing

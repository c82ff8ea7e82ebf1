#include "tests/unit/vio/corridor_scene.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>

#include "shared/core/so3.h"
#include "shared/sim/imu_synth.h"
#include "shared/sim/sim_rig.h"

namespace longmap::vio::testing {
namespace {

// The loop's shape: x = A (cos th - k cos 3th), y = B (sin th + k sin 3th). k = 0.12 flattens
// the ellipse's sides into a rounded square (k = 1/6 would be nearly square, with corners taken
// at a third of the straights' speed); its curvature stays positive, so the heading turns one
// way only.
constexpr double kSquareness = 0.12;
// Central-difference step for the trajectory's derivatives (s): the error ~h^2 p''' / 6 is
// orders below the IMU noise.
constexpr double kDiffStepS = 1e-3;

int RandomCount(double expected, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double whole = std::floor(expected);
  return static_cast<int>(whole) + (u(*rng) < expected - whole ? 1 : 0);
}

}  // namespace

CorridorTrajectory::CorridorTrajectory(const CorridorOptions& options) : options_(options) {
  if (options_.shape == CorridorShape::kLoop) {
    // The lap length numerically, for the angle rate that gives the mean speed.
    double lap_m = 0.0;
    const int n = 4000;
    Eigen::Vector3d prev;
    for (int i = 0; i <= n; ++i) {
      const double th = 2.0 * M_PI * i / n;
      const Eigen::Vector3d p(
          options_.loop_half_x_m * (std::cos(th) - kSquareness * std::cos(3.0 * th)),
          options_.loop_half_y_m * (std::sin(th) + kSquareness * std::sin(3.0 * th)), 0.0);
      if (i > 0) lap_m += (p - prev).norm();
      prev = p;
    }
    loop_rate_radps_ = 2.0 * M_PI * options_.speed_mps / lap_m;
  }
}

Eigen::Vector3d CorridorTrajectory::Position(double t_s) const {
  const double z = 1.4 + 0.1 * std::sin(0.9 * t_s);
  if (options_.shape == CorridorShape::kStraight) {
    return {options_.speed_mps * t_s, 0.3 * std::sin(0.4 * t_s), z};
  }
  const double th = loop_rate_radps_ * t_s;
  const double sway = 0.2 * std::sin(0.5 * t_s);  // radial, inside the corridor
  const double a = options_.loop_half_x_m + sway, b = options_.loop_half_y_m + sway;
  return {a * (std::cos(th) - kSquareness * std::cos(3.0 * th)),
          b * (std::sin(th) + kSquareness * std::sin(3.0 * th)), z};
}

Eigen::Matrix3d CorridorTrajectory::Rotation(double t_s) const {
  const Eigen::Vector3d v = (Position(t_s + kDiffStepS) - Position(t_s - kDiffStepS));
  const double yaw = std::atan2(v.y(), v.x());
  const double pitch = 0.03 * std::sin(0.8 * t_s);
  const double roll = 0.04 * std::sin(1.1 * t_s);
  return core::RotationZ(yaw) *
         Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix() *
         Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

sim::TrajectoryState CorridorTrajectory::Evaluate(double t_s) const {
  const double h = kDiffStepS;
  sim::TrajectoryState s;
  const Eigen::Vector3d p0 = Position(t_s - h), p1 = Position(t_s), p2 = Position(t_s + h);
  s.T_W_I = core::SE3(Rotation(t_s), p1);
  s.v_W = (p2 - p0) / (2.0 * h);
  s.a_W = (p2 - 2.0 * p1 + p0) / (h * h);
  s.omega_I = core::LogSO3(Eigen::Quaterniond(Rotation(t_s - h).transpose() * Rotation(t_s + h))) /
              (2.0 * h);
  return s;
}

std::vector<Eigen::Vector3d> CorridorTrajectory::CentreLine(double step_m) const {
  std::vector<Eigen::Vector3d> line;
  if (options_.shape == CorridorShape::kStraight) {
    // From behind the start to past the end by the detection range: what the camera can see.
    const double end_m = options_.speed_mps * options_.duration_s + options_.max_range_m;
    for (double x = -5.0; x <= end_m; x += step_m) line.emplace_back(x, 0.0, 0.0);
    return line;
  }
  const double lap_s = 2.0 * M_PI / loop_rate_radps_;
  const double dt_s = step_m / options_.speed_mps / 4.0;  // fine enough; resampled below
  Eigen::Vector3d last(1e9, 0.0, 0.0);
  for (double t = 0.0; t < lap_s; t += dt_s) {
    // The lap without the sway (the sway's period is not the lap's).
    const double th = loop_rate_radps_ * t;
    const Eigen::Vector3d p(
        options_.loop_half_x_m * (std::cos(th) - kSquareness * std::cos(3.0 * th)),
        options_.loop_half_y_m * (std::sin(th) + kSquareness * std::sin(3.0 * th)), 0.0);
    if ((p - last).norm() < step_m) continue;
    line.push_back(p);
    last = p;
  }
  return line;
}

Scene MakeCorridorScene(const CorridorOptions& o) {
  Scene scene;
  std::mt19937 rng(static_cast<uint32_t>(o.seed));
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  scene.rig = sim::DefaultSimRig(o.stereo);
  scene.t0_ns = 1'000'000'000'000;
  const CorridorTrajectory trajectory(o);

  // Landmarks: per step of the centre line, walls at +-half_width, floor and ceiling between.
  const double step_m = 0.5;
  const std::vector<Eigen::Vector3d> line = trajectory.CentreLine(step_m);
  std::vector<Eigen::Vector3d> landmarks;
  for (size_t i = 0; i < line.size(); ++i) {
    const Eigen::Vector3d& next = line[(i + 1) % line.size()];
    const Eigen::Vector3d& prev = line[(i + line.size() - 1) % line.size()];
    Eigen::Vector3d tangent = (i + 1 < line.size() || o.shape == CorridorShape::kLoop)
                                  ? Eigen::Vector3d(next - line[i])
                                  : Eigen::Vector3d(line[i] - prev);
    tangent = tangent.normalized();
    const Eigen::Vector3d normal_h = Eigen::Vector3d::UnitZ().cross(tangent);
    const auto along = [&]() { return line[i] + tangent * step_m * unit(rng); };
    for (const double side : {-1.0, 1.0}) {
      const int n = RandomCount(o.points_per_m2 * step_m * o.height_m, &rng);
      for (int k = 0; k < n; ++k) {
        landmarks.push_back(along() + side * o.half_width_m * normal_h +
                            Eigen::Vector3d(0, 0, o.height_m * unit(rng)));
      }
    }
    for (const double z : {0.0, o.height_m}) {
      const int n = RandomCount(o.points_per_m2 * step_m * 2.0 * o.half_width_m, &rng);
      for (int k = 0; k < n; ++k) {
        landmarks.push_back(along() + o.half_width_m * (2.0 * unit(rng) - 1.0) * normal_h +
                            Eigen::Vector3d(0, 0, z));
      }
    }
  }

  const sim::ImuData imu =
      sim::SynthesizeImu(trajectory, scene.rig.imu, scene.t0_ns, sim::ImuSynthOptions{}, o.seed);
  scene.imu = imu.samples;

  // Frames: cam0 tracks continue while their point stays in view, new ones fill the budget;
  // cam1 sees the same tracks where the point projects into it.
  const int n_frames = static_cast<int>(std::floor(o.duration_s * o.frame_rate_hz));
  const int num_cams = static_cast<int>(scene.rig.cameras.size());
  std::unordered_map<int, uint64_t> track_of;  // landmark -> its track while tracked
  uint64_t next_track = 1;
  for (int f = 1; f < n_frames; ++f) {
    const double t = f / o.frame_rate_hz;
    SceneFrame frame;
    const sim::TrajectoryState truth = trajectory.Evaluate(t);
    frame.truth.T_M_I = truth.T_W_I;
    frame.truth.v_M = truth.v_W;
    const size_t k_imu = std::min(imu.ground_truth.size() - 1,
                                  static_cast<size_t>(std::lround(t * scene.rig.imu.rate_hz)));
    frame.truth.gyro_bias = imu.ground_truth[k_imu].gyro_bias;
    frame.truth.accel_bias = imu.ground_truth[k_imu].accel_bias;
    frame.observations.t_ns = scene.t0_ns + core::SecondsToNs(t);
    frame.observations.cameras.resize(num_cams);
    int budget = o.max_features;
    for (const FeatureDropout& d : o.dropouts) {
      if (t >= d.begin_s && t < d.end_s) budget = std::min(budget, d.max_features);
    }

    std::vector<std::vector<Eigen::Vector2d>> uv(num_cams);
    std::vector<std::vector<bool>> seen(num_cams, std::vector<bool>(landmarks.size(), false));
    for (int c = 0; c < num_cams; ++c) {
      uv[c].resize(landmarks.size());
      const core::SE3 T_C_W = (truth.T_W_I * scene.rig.cameras[c].T_I_C).Inverse();
      for (size_t i = 0; i < landmarks.size(); ++i) {
        if (c > 0 && !seen[0][i]) continue;
        const Eigen::Vector3d p_C = T_C_W * landmarks[i];
        if (p_C.z() < 0.3 || p_C.norm() > o.max_range_m) continue;
        if (!scene.rig.cameras[c].camera.Project(p_C, &uv[c][i]) ||
            !scene.rig.cameras[c].camera.IsInImage(uv[c][i], 5.0)) {
          continue;
        }
        seen[c][i] = true;
      }
    }
    std::vector<int> continuing, fresh;
    for (size_t i = 0; i < landmarks.size(); ++i) {
      if (!seen[0][i]) continue;
      (track_of.count(static_cast<int>(i)) ? continuing : fresh).push_back(static_cast<int>(i));
    }
    std::shuffle(fresh.begin(), fresh.end(), rng);
    std::unordered_map<int, uint64_t> next_track_of;
    std::vector<int> kept;  // in a deterministic order for the noise draws
    for (int i : continuing) {
      if (static_cast<int>(kept.size()) >= budget) break;
      next_track_of[i] = track_of[i];
      kept.push_back(i);
    }
    for (int i : fresh) {
      if (static_cast<int>(kept.size()) >= budget) break;
      next_track_of[i] = next_track++;
      kept.push_back(i);
    }
    track_of = std::move(next_track_of);
    for (int i : kept) {
      const uint64_t track = track_of[i];
      for (int c = 0; c < num_cams; ++c) {
        if (!seen[c][i]) continue;
        AddNoisyObservation(track, uv[c][i], o.pixel_sigma, &normal, &rng, &frame.observations.cameras[c]);
      }
    }
    SortByTrack(&frame.observations);
    scene.frames.push_back(std::move(frame));
  }
  return scene;
}

}  // namespace longmap::vio::testing

#include "tests/unit/vio/synthetic_vio_scene.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "shared/core/check.h"
#include "shared/core/so3.h"

namespace longmap::vio::testing {
namespace {

const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);

// Position and its first two derivatives of the figure-eight (time already scaled).
struct Kinematics {
  Eigen::Vector3d p, v, a;
};
Kinematics Position(double t) {
  Kinematics k;
  k.p = {6.0 * std::sin(0.25 * t), 4.0 * std::sin(0.5 * t), 1.5 + 0.5 * std::sin(0.35 * t)};
  k.v = {1.5 * std::cos(0.25 * t), 2.0 * std::cos(0.5 * t), 0.175 * std::cos(0.35 * t)};
  k.a = {-0.375 * std::sin(0.25 * t), -1.0 * std::sin(0.5 * t), -0.06125 * std::sin(0.35 * t)};
  return k;
}
Eigen::Matrix3d Rotation(double t) {
  const double yaw = 0.3 * t + 0.5 * std::sin(0.2 * t);
  const double pitch = 0.1 * std::sin(0.5 * t + 1.0);
  const double roll = 0.1 * std::sin(0.7 * t);
  return core::RotationZ(yaw) *
         Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix() *
         Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

struct Truth {
  NavState state;
  Eigen::Vector3d a_M;      // kinematic acceleration
  Eigen::Vector3d omega_I;  // body rate
};

Truth Evaluate(const SceneOptions& o, double t_s) {
  Truth out;
  const double s = o.still ? 0.0 : o.speed_scale;
  const double t = s * t_s;
  const Kinematics k = Position(t);
  const Eigen::Matrix3d R = Rotation(t);
  out.state.T_M_I = core::SE3(R, k.p);
  out.state.v_M = s * k.v;
  out.a_M = s * s * k.a;
  // The body rate by central differences of the analytic rotation (error ~h^2, far below noise).
  const double h = 1e-4;
  out.omega_I = s *
                core::LogSO3(Eigen::Quaterniond(Rotation(t - h).transpose() * Rotation(t + h))) /
                (2.0 * h);
  return out;
}

sensors::Rig MakeRig(bool stereo) {
  sensors::Rig rig;
  rig.label = "synthetic";
  const std::vector<double> params = {458.654,     457.296,    367.215,    248.375,
                                      -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  auto camera = sensors::Camera::Create(sensors::CameraModelType::kPinholeRadtan, 752, 480, params);
  LONGMAP_CHECK(camera.ok(), camera.status().ToString());
  // Looking forward along body x: z_C = x_I, x_C = -y_I, y_C = -z_I.
  Eigen::Matrix3d R_I_C;
  R_I_C << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  sensors::RigCamera cam0{"cam0", camera.value(), core::SE3(R_I_C, Eigen::Vector3d(0.05, 0.0, 0.0)),
                          20.0};
  rig.cameras.push_back(cam0);
  if (stereo) {
    sensors::RigCamera cam1 = cam0;
    cam1.label = "cam1";
    cam1.T_I_C = core::SE3(R_I_C, Eigen::Vector3d(0.05, -0.11, 0.0));
    rig.cameras.push_back(cam1);
  }
  return rig;
}

std::vector<Eigen::Vector3d> MakeLandmarks(int n, std::mt19937* rng) {
  // Walls of the box [-15, 15] x [-12, 12] x [-1, 6], each face drawn by its area.
  const double X = 15.0, Y = 12.0, z0 = -1.0, z1 = 6.0, H = z1 - z0;
  const double areas[6] = {2 * Y * H, 2 * Y * H, 2 * X * H, 2 * X * H, 4 * X * Y, 4 * X * Y};
  std::discrete_distribution<int> face(std::begin(areas), std::end(areas));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) {
    const double a = u(*rng), b = u(*rng);
    switch (face(*rng)) {
      case 0:
        points.emplace_back(-X, -Y + 2 * Y * a, z0 + H * b);
        break;
      case 1:
        points.emplace_back(X, -Y + 2 * Y * a, z0 + H * b);
        break;
      case 2:
        points.emplace_back(-X + 2 * X * a, -Y, z0 + H * b);
        break;
      case 3:
        points.emplace_back(-X + 2 * X * a, Y, z0 + H * b);
        break;
      case 4:
        points.emplace_back(-X + 2 * X * a, -Y + 2 * Y * b, z0);
        break;
      default:
        points.emplace_back(-X + 2 * X * a, -Y + 2 * Y * b, z1);
        break;
    }
  }
  return points;
}

}  // namespace

NavState TrajectoryState(const SceneOptions& options, double t_s) {
  return Evaluate(options, t_s).state;
}

Scene MakeScene(const SceneOptions& o) {
  Scene scene;
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  scene.rig = MakeRig(o.stereo);
  scene.t0_ns = 1'000'000'000'000;
  const std::vector<Eigen::Vector3d> landmarks = MakeLandmarks(o.num_landmarks, &rng);

  // IMU: the measurement at t_k, with the biases' random walk sampled per step.
  const sensors::ImuNoise noise = scene.rig.imu.noise;
  const double dt = 1.0 / o.imu_rate_hz;
  const double sigma_a = noise.accel_noise_density / std::sqrt(dt);
  const double sigma_g = noise.gyro_noise_density / std::sqrt(dt);
  const double step_ba = noise.accel_random_walk * std::sqrt(dt);
  const double step_bg = noise.gyro_random_walk * std::sqrt(dt);
  Eigen::Vector3d bg = o.gyro_bias0, ba = o.accel_bias0;
  std::vector<Eigen::Vector3d> bg_at, ba_at;
  const int n_imu = static_cast<int>(std::round(o.duration_s * o.imu_rate_hz)) + 1;
  for (int k = 0; k < n_imu; ++k) {
    const double t = k * dt;
    const Truth truth = Evaluate(o, t);
    sensors::ImuSample s;
    s.t_ns = scene.t0_ns + core::SecondsToNs(t);
    const Eigen::Matrix3d R = truth.state.T_M_I.R();
    s.accel_mps2 = R.transpose() * (truth.a_M - kGravity) + ba;
    s.gyro_radps = truth.omega_I + bg;
    for (int i = 0; i < 3; ++i) {
      s.accel_mps2[i] += sigma_a * normal(rng);
      s.gyro_radps[i] += sigma_g * normal(rng);
    }
    scene.imu.push_back(s);
    bg_at.push_back(bg);
    ba_at.push_back(ba);
    if (o.bias_random_walk) {
      for (int i = 0; i < 3; ++i) {
        bg[i] += step_bg * normal(rng);
        ba[i] += step_ba * normal(rng);
      }
    }
  }

  // Frames, with the tracking imitation on cam0 and stereo matches in cam1.
  const int n_frames = static_cast<int>(std::floor(o.duration_s * o.frame_rate_hz));
  std::unordered_map<int, uint64_t> track_of;  // landmark -> its track while visible in cam0
  uint64_t next_track = 1;
  const int num_cams = static_cast<int>(scene.rig.cameras.size());
  for (int f = 1; f < n_frames; ++f) {
    const double t = f / o.frame_rate_hz;
    SceneFrame frame;
    frame.truth = Evaluate(o, t).state;
    const int k_imu = std::min(n_imu - 1, static_cast<int>(std::round(t * o.imu_rate_hz)));
    frame.truth.gyro_bias = bg_at[k_imu];
    frame.truth.accel_bias = ba_at[k_imu];
    frame.observations.t_ns = scene.t0_ns + core::SecondsToNs(t);
    frame.observations.cameras.resize(num_cams);
    const bool blackout = t >= o.blackout_begin_s && t < o.blackout_end_s;
    std::vector<Eigen::Vector2d> uv0(landmarks.size());
    std::vector<int> visible;
    const core::SE3 T_C0_M = (frame.truth.T_M_I * scene.rig.cameras[0].T_I_C).Inverse();
    for (size_t i = 0; i < landmarks.size() && !blackout; ++i) {
      const Eigen::Vector3d p_C = T_C0_M * landmarks[i];
      if (p_C.z() < 0.3 || p_C.norm() > 40.0) continue;
      Eigen::Vector2d uv;
      if (!scene.rig.cameras[0].camera.Project(p_C, &uv) ||
          !scene.rig.cameras[0].camera.IsInImage(uv, 5.0)) {
        continue;
      }
      uv0[i] = uv;
      visible.push_back(static_cast<int>(i));
    }
    // Continuing tracks first, then new ones in random order up to the budget.
    std::unordered_map<int, uint64_t> next_track_of;
    std::vector<int> fresh;
    for (int i : visible) {
      const auto it = track_of.find(i);
      if (it != track_of.end()) {
        next_track_of[i] = it->second;
      } else {
        fresh.push_back(i);
      }
    }
    std::shuffle(fresh.begin(), fresh.end(), rng);
    for (int i : fresh) {
      if (static_cast<int>(next_track_of.size()) >= o.max_features) break;
      next_track_of[i] = next_track++;
    }
    track_of = next_track_of;
    for (int i : visible) {
      const auto tracked = track_of.find(i);
      if (tracked == track_of.end()) continue;
      const uint64_t track = tracked->second;
      for (int c = 0; c < num_cams; ++c) {
        Eigen::Vector2d uv = uv0[i];
        if (c > 0) {
          const core::SE3 T_C_M = (frame.truth.T_M_I * scene.rig.cameras[c].T_I_C).Inverse();
          const Eigen::Vector3d p_C = T_C_M * landmarks[i];
          if (p_C.z() < 0.3 || !scene.rig.cameras[c].camera.Project(p_C, &uv) ||
              !scene.rig.cameras[c].camera.IsInImage(uv, 5.0)) {
            continue;
          }
        }
        AddNoisyObservation(track, uv, o.pixel_sigma, &normal, &rng, &frame.observations.cameras[c]);
      }
    }
    SortByTrack(&frame.observations);
    scene.frames.push_back(std::move(frame));
  }
  return scene;
}

void AddNoisyObservation(uint64_t track_id, const Eigen::Vector2d& uv_px, double sigma_px,
                         std::normal_distribution<double>* normal, std::mt19937* rng,
                         std::vector<FeatureObservation>* camera) {
  FeatureObservation obs;
  obs.track_id = track_id;
  obs.uv_px = uv_px + sigma_px * Eigen::Vector2d((*normal)(*rng), (*normal)(*rng));
  obs.sigma_px = sigma_px;
  camera->push_back(obs);
}

Eigen::MatrixXd RandomGaussianMatrix(int rows, int cols, std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) m(r, c) = n(*rng);
  }
  return m;
}

void SortByTrack(FrameObservations* frame) {
  for (auto& camera : frame->cameras) {
    std::sort(camera.begin(), camera.end(),
              [](const FeatureObservation& a, const FeatureObservation& b) { return a.track_id < b.track_id; });
  }
}

double PathLength(const Scene& scene) {
  double d = 0.0;
  for (size_t k = 1; k < scene.frames.size(); ++k) {
    d += (scene.frames[k].truth.T_M_I.t() - scene.frames[k - 1].truth.T_M_I.t()).norm();
  }
  return d;
}

}  // namespace longmap::vio::testing

#include "mapper/synthetic/synthetic_vi_map.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "mapper/landmark_quality/landmark_quality.h"
#include "shared/core/so3.h"
#include "shared/sensors/imu.h"
#include "shared/sensors/rig.h"

namespace longmap::synthetic {
namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr double kGravityMps2 = 9.81;

// The route's shape at unit scale, c(u) = (cos u + 0.15 cos 2u, 0.7 sin u + 0.1 sin 3u): a
// smooth, non-self-intersecting loop whose tangent never vanishes, with bends of varying radius.
Eigen::Vector2d Shape(double u) {
  return {std::cos(u) + 0.15 * std::cos(2 * u), 0.7 * std::sin(u) + 0.1 * std::sin(3 * u)};
}
Eigen::Vector2d ShapeD1(double u) {
  return {-std::sin(u) - 0.3 * std::sin(2 * u), 0.7 * std::cos(u) + 0.3 * std::cos(3 * u)};
}

double ShapePerimeter() {
  constexpr int kSteps = 20000;
  double length = 0.0;
  for (int i = 0; i < kSteps; ++i) length += ShapeD1((i + 0.5) * kTwoPi / kSteps).norm();
  return length * kTwoPi / kSteps;
}

struct RouteState {
  core::SE3 T_W_I;
  Eigen::Vector3d v_W;
};

// One mission's lap: u = phase + omega t on the shape scaled by scale_m, a gentle height and
// roll/pitch sway (which also excites the IMU), heading along the velocity. The IMU needs only the
// pose and velocity (the samples are increments, see the header).
class LoopRoute {
 public:
  LoopRoute(double scale_m, double omega_radps, double phase_rad, double height_m,
            double sway_phase)
      : scale_(scale_m),
        omega_(omega_radps),
        phase_(phase_rad),
        height_(height_m),
        sway_(sway_phase) {}

  RouteState At(double t) const {
    const double u = phase_ + omega_ * t;
    const Eigen::Vector2d c = scale_ * Shape(u);
    const Eigen::Vector2d v = scale_ * omega_ * ShapeD1(u);
    const double yaw = std::atan2(v.y(), v.x());
    const double roll = 0.05 * std::sin(1.3 * t + sway_);
    const double pitch = 0.04 * std::sin(0.9 * t + 0.5 * sway_);
    const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
    RouteState s;
    s.T_W_I =
        core::SE3(q, Eigen::Vector3d(c.x(), c.y(), height_ + 0.2 * std::sin(0.5 * t + sway_)));
    s.v_W = {v.x(), v.y(), 0.1 * std::cos(0.5 * t + sway_)};
    return s;
  }

 private:
  double scale_, omega_, phase_, height_, sway_;
};

sensors::Rig ForwardLookingRig() {
  sensors::Rig rig;
  rig.label = "synthetic_forward";
  auto camera = sensors::Camera::Create(
      sensors::CameraModelType::kPinholeRadtan, 752, 480,
      {458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
  LONGMAP_CHECK(camera.ok(), camera.status().ToString());
  // Camera z along the body's x (forward), camera x to the body's right (-y), camera y down (-z).
  Eigen::Matrix3d R_I_C;
  R_I_C.col(0) = Eigen::Vector3d(0, -1, 0);
  R_I_C.col(1) = Eigen::Vector3d(0, 0, -1);
  R_I_C.col(2) = Eigen::Vector3d(1, 0, 0);
  rig.cameras.push_back(
      {"cam0", std::move(camera).value(), core::SE3(R_I_C, Eigen::Vector3d(0.05, 0, 0)), 20.0});
  rig.imu.rate_hz = 200.0;
  rig.imu.gravity_mps2 = kGravityMps2;
  return rig;
}

uint64_t SplitMix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Landmarks bucketed in an xy grid of max_range_m cells, for the per-keyframe visibility query.
class LandmarkGrid {
 public:
  LandmarkGrid(const std::vector<Eigen::Vector3d>& points, double cell_m) : cell_m_(cell_m) {
    for (size_t i = 0; i < points.size(); ++i) {
      cells_[Key(Cell(points[i].x()), Cell(points[i].y()))].push_back(static_cast<int>(i));
    }
  }
  template <typename Visit>
  void ForEachNear(const Eigen::Vector3d& p, const Visit& visit) const {
    const int64_t cx = Cell(p.x()), cy = Cell(p.y());
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find(Key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (const int i : it->second) visit(i);
      }
    }
  }

 private:
  int64_t Cell(double v) const { return static_cast<int64_t>(std::floor(v / cell_m_)); }
  static int64_t Key(int64_t x, int64_t y) { return (x << 32) ^ (y & 0xffffffffLL); }
  double cell_m_;
  std::unordered_map<int64_t, std::vector<int>> cells_;
};

struct KeyframeTruth {
  int mission = 0;
  core::TimeNs t_ns = 0;
  size_t imu_index = 0;  // index of the keyframe's sample in its mission's IMU stream
  RouteState route;
};

struct PendingObservation {
  int landmark = 0;
  Eigen::Vector2d uv_px;
};

}  // namespace

core::Status SyntheticViMapOptions::Validate() const {
  auto fail = [](const std::string& field, const std::string& what) {
    return core::InvalidArgument("synthetic VI map option " + field + ": " + what);
  };
  if (num_missions < 1)
    return fail("num_missions", "expected >= 1, got " + std::to_string(num_missions));
  if (keyframes < 3 * num_missions) {
    return fail("keyframes", "expected >= 3 per mission, got " + std::to_string(keyframes));
  }
  if (landmarks < 1) return fail("landmarks", "expected >= 1, got " + std::to_string(landmarks));
  if (observations < 0) return fail("observations", "expected >= 0");
  if (!(keyframe_spacing_m > 0.0) || !(speed_mps > 0.0) || !(imu_rate_hz > 0.0) ||
      !(max_range_m > 1.0)) {
    return fail("keyframe_spacing_m/speed_mps/imu_rate_hz/max_range_m",
                "expected > 0 (range > 1 m)");
  }
  if (keyframe_spacing_m / speed_mps * imu_rate_hz < 2.0) {
    return fail("imu_rate_hz", "expected at least 2 IMU samples between keyframes");
  }
  if (pixel_noise_px < 0.0 || position_noise_m < 0.0 || rotation_noise_rad < 0.0 ||
      velocity_noise_mps < 0.0 || landmark_noise_m < 0.0) {
    return fail("*_noise", "expected >= 0");
  }
  return core::Status::Ok();
}

core::Expected<SyntheticViMap> BuildSyntheticViMap(const SyntheticViMapOptions& options,
                                                   map::IdGenerator* ids) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto gauss3 = [&]() { return Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)); };

  const int missions = options.num_missions;
  const int per_mission = options.keyframes / missions;
  const double route_length_m = per_mission * options.keyframe_spacing_m;
  const double base_scale_m = route_length_m / ShapePerimeter();
  const double lap_s = route_length_m / options.speed_mps;
  const double omega = kTwoPi / lap_s;
  std::vector<LoopRoute> routes;
  for (int m = 0; m < missions; ++m) {
    routes.emplace_back(base_scale_m + 0.5 * m, omega, kTwoPi * m / missions, 0.3 * m, 1.0 * m);
  }
  const sensors::Rig rig = ForwardLookingRig();
  const sensors::RigCamera& rig_camera = rig.cameras[0];
  const core::SE3 T_C_I = rig_camera.T_I_C.Inverse();

  // Landmarks beside the base route.
  std::vector<Eigen::Vector3d> points(options.landmarks);
  for (Eigen::Vector3d& p : points) {
    const double u = unit(rng) * kTwoPi;
    const Eigen::Vector2d tangent = ShapeD1(u).normalized();
    const Eigen::Vector2d normal(-tangent.y(), tangent.x());
    const double side = unit(rng) < 0.5 ? -1.0 : 1.0;
    const Eigen::Vector2d xy = base_scale_m * Shape(u) + side * (2.0 + 8.0 * unit(rng)) * normal;
    p = {xy.x(), xy.y(), -1.0 + 5.0 * unit(rng)};
  }
  const LandmarkGrid grid(points, options.max_range_m);

  // Keyframes on the IMU sample grid (k / rate from the mission's start).
  std::vector<KeyframeTruth> keyframes;
  std::vector<core::TimeNs> mission_t0(missions);
  for (int m = 0; m < missions; ++m) {
    mission_t0[m] = 1'500'000'000'000'000'000LL + m * 10'000'000'000'000LL;
    const int count = per_mission + (m == 0 ? options.keyframes % missions : 0);
    const double period_s = lap_s / per_mission;
    for (int i = 0; i < count; ++i) {
      KeyframeTruth k;
      k.mission = m;
      k.imu_index = static_cast<size_t>(std::llround(i * period_s * options.imu_rate_hz));
      const double t_s = k.imu_index / options.imu_rate_hz;
      k.t_ns = mission_t0[m] + core::SecondsToNs(t_s);
      k.route = routes[m].At(t_s);
      keyframes.push_back(k);
    }
  }

  // Visibility, twice: first count what is visible to set the detection probability, then draw.
  auto for_each_visible = [&](const KeyframeTruth& k, const auto& visit) {
    const core::SE3 T_C_W = T_C_I * k.route.T_W_I.Inverse();
    grid.ForEachNear(k.route.T_W_I.t(), [&](int i) {
      const Eigen::Vector3d p_C = T_C_W * points[i];
      if (p_C.z() < 0.5 || p_C.norm() > options.max_range_m) return;
      Eigen::Vector2d uv;
      if (!rig_camera.camera.Project(p_C, &uv) || !rig_camera.camera.IsInImage(uv, 2.0)) return;
      visit(i, uv);
    });
  };
  int64_t visible = 0;
  for (const KeyframeTruth& k : keyframes)
    for_each_visible(k, [&](int, const Eigen::Vector2d&) { ++visible; });
  const double p_detect =
      options.observations > 0 && visible > 0
          ? std::min(1.0, static_cast<double>(options.observations) / static_cast<double>(visible))
          : 1.0;
  std::vector<std::vector<PendingObservation>> pending(keyframes.size());
  std::vector<int> observers(points.size(), 0);
  std::vector<int> first_mission(points.size(), -1);
  for (size_t f = 0; f < keyframes.size(); ++f) {
    std::mt19937_64 frame_rng(SplitMix(options.seed ^ SplitMix(f + 1)));
    std::uniform_real_distribution<double> draw(0.0, 1.0);
    std::normal_distribution<double> noise(0.0, options.pixel_noise_px);
    for_each_visible(keyframes[f], [&](int i, const Eigen::Vector2d& uv) {
      if (draw(frame_rng) >= p_detect) return;
      pending[f].push_back({i, uv + Eigen::Vector2d(noise(frame_rng), noise(frame_rng))});
      ++observers[i];
      if (first_mission[i] < 0) first_mission[i] = keyframes[f].mission;
    });
  }

  SyntheticViMap result;
  map::Map& map = result.map;
  std::vector<map::MissionId> mission_ids(missions);
  std::vector<core::SE3> T_G_M(missions);
  for (int m = 0; m < missions; ++m) {
    // VIO starts a mission's frame at its first pose, gravity aligned: yaw and position only.
    const core::SE3& first = routes[m].At(0.0).T_W_I;
    T_G_M[m] = core::SE3(core::RotationZ(core::YawOf(first.R())), first.t());
    map::Mission mission;
    mission.id = mission_ids[m] = ids->Next<map::MissionId>();
    mission.name = "synthetic_vi_" + std::to_string(m);
    mission.rig = rig;
    mission.T_G_M = T_G_M[m];
    mission.base_frame_known = true;
    LONGMAP_RETURN_IF_ERROR(map.AddMission(std::move(mission)));
  }
  map.Reserve(keyframes.size(), points.size(), keyframes.size());

  std::vector<map::LandmarkId> landmark_ids(points.size());
  std::vector<std::array<uint8_t, map::kDescriptorBytes>> descriptors(
      options.descriptors ? points.size() : 0);
  for (size_t i = 0; i < points.size(); ++i) {
    if (observers[i] < 2) continue;  // a single ray fixes no position
    map::Landmark l;
    l.id = landmark_ids[i] = ids->Next<map::LandmarkId>();
    l.mission_id = mission_ids[first_mission[i]];
    const Eigen::Vector3d p_M = T_G_M[first_mission[i]].Inverse() * points[i];
    l.p_M = p_M + options.landmark_noise_m * gauss3();
    // Room for the backlinks AddVertex appends (move keeps the capacity): ~17 observers would
    // otherwise grow to room for 32.
    l.observations.reserve(static_cast<size_t>(observers[i]));
    if (options.keep_truth) result.true_p_M[l.id] = p_M;
    if (options.descriptors) {
      for (int w = 0; w < map::kDescriptorBytes / 8; ++w) {
        const uint64_t bits = SplitMix(i * 8 + w + options.seed);
        std::copy_n(reinterpret_cast<const uint8_t*>(&bits), 8, descriptors[i].data() + 8 * w);
      }
    }
    LONGMAP_RETURN_IF_ERROR(map.AddLandmark(std::move(l)));
  }

  // IMU streams per mission, with the true biases at each sample.
  const sensors::ImuDiscreteNoise imu_noise =
      sensors::DiscretizeImuNoise(rig.imu.noise, options.imu_rate_hz);
  const Eigen::Vector3d g_W(0.0, 0.0, -kGravityMps2);
  std::vector<std::vector<sensors::ImuSample>> imu(missions);
  std::vector<std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>> biases(
      missions);  // (bg, ba)
  for (int m = 0; m < missions; ++m) {
    size_t last = 0;
    for (const KeyframeTruth& k : keyframes) {
      if (k.mission == m) last = std::max(last, k.imu_index);
    }
    Eigen::Vector3d bg = 0.003 * gauss3(), ba = 0.05 * gauss3();
    const double dt_s = 1.0 / options.imu_rate_hz;
    for (size_t s = 0; s <= last; ++s) {
      const double t_s = s * dt_s;
      const RouteState state = routes[m].At(t_s);
      const RouteState next = routes[m].At(t_s + dt_s);
      sensors::ImuSample sample;
      sample.t_ns = mission_t0[m] + core::SecondsToNs(t_s);
      // What an integrating IMU reports for [t, t + dt] (see the header): the mean specific force
      // and the rotation increment, so that holding the sample reproduces the motion.
      sample.accel_mps2 = state.T_W_I.q().conjugate() * ((next.v_W - state.v_W) / dt_s - g_W) + ba;
      sample.gyro_radps = core::LogSO3(state.T_W_I.q().conjugate() * next.T_W_I.q()) / dt_s + bg;
      if (options.imu_noise) {
        sample.accel_mps2 += imu_noise.accel_sigma_mps2 * gauss3();
        sample.gyro_radps += imu_noise.gyro_sigma_radps * gauss3();
      }
      imu[m].push_back(sample);
      biases[m].emplace_back(bg, ba);
      if (options.imu_noise) {
        bg += imu_noise.gyro_bias_step_sigma_radps * gauss3();
        ba += imu_noise.accel_bias_step_sigma_mps2 * gauss3();
      }
    }
  }

  map::VertexId previous;
  for (size_t f = 0; f < keyframes.size(); ++f) {
    const KeyframeTruth& k = keyframes[f];
    const core::SE3 T_M_W = T_G_M[k.mission].Inverse();
    vio::NavState truth;
    truth.T_M_I = T_M_W * k.route.T_W_I;
    truth.v_M = T_M_W.q() * k.route.v_W;
    truth.gyro_bias = biases[k.mission][k.imu_index].first;
    truth.accel_bias = biases[k.mission][k.imu_index].second;
    const bool first_of_mission = f == 0 || keyframes[f - 1].mission != k.mission;

    map::Vertex v;
    v.id = ids->Next<map::VertexId>();
    v.mission_id = mission_ids[k.mission];
    v.t_ns = k.t_ns;
    v.T_W_I_ground_truth = k.route.T_W_I;
    v.T_M_I = truth.T_M_I;
    v.v_M = truth.v_M;
    if (!first_of_mission) {
      core::Vector6d xi;
      xi << options.position_noise_m * gauss3(), options.rotation_noise_rad * gauss3();
      v.T_M_I = v.T_M_I * core::SE3::Exp(xi);
      v.v_M += options.velocity_noise_mps * gauss3();
    }
    v.gyro_bias = options.zero_biases ? Eigen::Vector3d::Zero() : truth.gyro_bias;
    v.accel_bias = options.zero_biases ? Eigen::Vector3d::Zero() : truth.accel_bias;
    map::VisualFrame frame;
    // Exact capacities: push_back's doubling would leave each frame's vectors ~30% empty on
    // average (350 descriptors grow to room for 512), ~250 MB of slack at the paper's scale that
    // a map read from disk would not have.
    const size_t kept = static_cast<size_t>(std::count_if(
        pending[f].begin(), pending[f].end(),
        [&](const PendingObservation& o) { return landmark_ids[o.landmark].valid(); }));
    frame.keypoints.reserve(kept);
    frame.descriptors.reserve(kept * map::kDescriptorBytes);
    frame.track_ids.reserve(kept);
    frame.landmark_ids.reserve(kept);
    static const std::array<uint8_t, map::kDescriptorBytes> kZeros{};
    for (const PendingObservation& o : pending[f]) {
      if (!landmark_ids[o.landmark].valid()) continue;
      map::Keypoint kp;
      kp.uv_px = o.uv_px;
      kp.scale_px = 12.0;
      kp.uncertainty_px = options.pixel_noise_px > 0.0 ? options.pixel_noise_px : 1.0;
      frame.AddKeypoint(kp, options.descriptors ? descriptors[o.landmark].data() : kZeros.data(),
                        o.landmark);
      frame.landmark_ids.back() = landmark_ids[o.landmark];
    }
    std::vector<PendingObservation>().swap(pending[f]);  // release as we go: this is the big one
    v.frames.push_back(std::move(frame));
    const map::VertexId id = v.id;
    LONGMAP_RETURN_IF_ERROR(map.AddVertex(std::move(v)));
    if (options.keep_truth) result.true_states[id] = truth;

    if (!first_of_mission) {
      const KeyframeTruth& prev = keyframes[f - 1];
      map::ImuEdge edge;
      edge.samples.assign(imu[k.mission].begin() + static_cast<std::ptrdiff_t>(prev.imu_index),
                          imu[k.mission].begin() + static_cast<std::ptrdiff_t>(k.imu_index) + 1);
      LONGMAP_RETURN_IF_ERROR(
          map.AddEdge({ids->Next<map::EdgeId>(), previous, id, std::move(edge)}));
    }
    previous = id;
  }
  // Quality with maplab's rules, as filter-landmarks would set it: the optimizer uses good ones.
  const core::Expected<landmark_quality::LandmarkQualityResult> quality =
      landmark_quality::UpdateLandmarkQuality(&map, landmark_quality::LandmarkQualityOptions{});
  if (!quality.ok()) return quality.status();
  return result;
}

}  // namespace longmap::synthetic

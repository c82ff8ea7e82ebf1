#include "mapper/synthetic/synthetic_sessions.h"

#include <array>
#include <cmath>
#include <random>
#include <string>

#include "shared/core/so3.h"
#include "shared/core/text.h"
#include "shared/sensors/rig.h"

namespace longmap::synthetic {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// Camera looking out of the ring, to the right of the direction of travel:
// z_C = -y_I, x_C = -x_I, y_C = -z_I.
core::SE3 T_I_C_RightLooking() {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(-1, 0, 0);
  R.col(1) = Eigen::Vector3d(0, 0, -1);
  R.col(2) = Eigen::Vector3d(0, -1, 0);
  return core::SE3(R, Eigen::Vector3d(0.0, -0.05, 0.0));
}

core::Expected<sensors::Rig> MakeRig() {
  sensors::Rig rig;
  rig.label = "synthetic_ring";
  LONGMAP_ASSIGN_OR_RETURN(
      sensors::Camera camera,
      sensors::Camera::Create(sensors::CameraModelType::kPinholeRadtan, 752, 480,
                              {458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907,
                               0.00019359, 1.76187114e-05}));
  rig.cameras.push_back(sensors::RigCamera{"cam0", std::move(camera), T_I_C_RightLooking(), 10.0});
  return rig;
}

// The true body pose at ring angle theta (rad): on the circle, heading along the tangent
// (counter-clockwise), with a gentle height, roll and pitch sway.
core::SE3 RoutePose(double theta, double radius_m) {
  const Eigen::Vector3d p(radius_m * std::cos(theta), radius_m * std::sin(theta), 0.1 * std::sin(3 * theta));
  const Eigen::Quaterniond q = Eigen::AngleAxisd(theta + kTwoPi / 4, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(0.02 * std::sin(2 * theta), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(0.02 * std::cos(5 * theta), Eigen::Vector3d::UnitX());
  return core::SE3(q, p);
}

}  // namespace

core::Status SyntheticSessionsOptions::Validate() const {
  auto fail = [](const std::string& what) { return core::InvalidArgument("synthetic sessions: " + what); };
  if (sessions.empty()) return fail("no session");
  for (const SyntheticSessionSpec& s : sessions) {
    if (!(s.length_turns > 0.0)) return fail("length_turns must be > 0, got " + core::FormatDouble(s.length_turns));
  }
  if (!(route_radius_m > 0.0 && wall_radius_m > route_radius_m + 1.0)) {
    return fail("need 0 < route_radius_m and wall_radius_m > route_radius_m + 1");
  }
  if (!(landmarks_per_m2 > 0.0 && vertex_spacing_m > 0.0 && vertex_period_s > 0.0 && max_range_m > 0.0)) {
    return fail("densities, spacing, period and range must be > 0");
  }
  if (descriptor_bit_flips < 0 || max_track_gap < 0 || min_observers < 1) {
    return fail("bit flips and track gap must be >= 0, min_observers >= 1");
  }
  if (!(pixel_noise_px >= 0.0 && clutter_fraction >= 0.0 && step_translation_sigma_m >= 0.0 &&
        step_rotation_sigma_rad >= 0.0)) {
    return fail("noise levels must be >= 0");
  }
  return core::Status::Ok();
}

core::Expected<SyntheticSessions> BuildSyntheticSessions(const SyntheticSessionsOptions& options,
                                                         map::IdGenerator* ids) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  LONGMAP_ASSIGN_OR_RETURN(const sensors::Rig rig, MakeRig());
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);

  // The world: points on the wall with one base descriptor each.
  const double wall_area_m2 = kTwoPi * options.wall_radius_m * 3.0;
  const int num_points = static_cast<int>(std::lround(options.landmarks_per_m2 * wall_area_m2));
  std::vector<Eigen::Vector3d> points(num_points);
  std::vector<std::array<uint8_t, map::kDescriptorBytes>> descriptors(num_points);
  for (int i = 0; i < num_points; ++i) {
    const double angle = kTwoPi * unit(rng);
    const double r = options.wall_radius_m + unit(rng) - 0.5;
    points[i] = Eigen::Vector3d(r * std::cos(angle), r * std::sin(angle), 3.0 * unit(rng) - 1.5);
    for (uint8_t& b : descriptors[i]) b = static_cast<uint8_t>(rng() & 0xff);
  }

  SyntheticSessions out;
  const sensors::Camera& camera = rig.cameras[0].camera;
  const core::SE3& T_I_C = rig.cameras[0].T_I_C;
  const double step_rad = options.vertex_spacing_m / options.route_radius_m;
  core::Vector6d sigmas;
  sigmas << Eigen::Vector3d::Constant(std::max(options.step_translation_sigma_m, 1e-4)),
      Eigen::Vector3d::Constant(std::max(options.step_rotation_sigma_rad, 1e-4));
  const core::Matrix6d step_covariance = sigmas.cwiseAbs2().asDiagonal();

  for (size_t s = 0; s < options.sessions.size(); ++s) {
    const SyntheticSessionSpec& spec = options.sessions[s];
    map::Mission mission;
    mission.id = ids->Next<map::MissionId>();
    mission.name = "synthetic_session_" + std::to_string(s);
    mission.rig = rig;
    const map::MissionId mission_id = mission.id;
    LONGMAP_RETURN_IF_ERROR(out.map.AddMission(std::move(mission)));
    out.missions.push_back(mission_id);
    const core::SE3 T_W_M(core::RotationZ(spec.yaw_rad), spec.offset_m);
    out.true_T_W_M[mission_id] = T_W_M;

    const int num_vertices = 1 + static_cast<int>(spec.length_turns * kTwoPi / step_rad);
    const double theta0 = kTwoPi * spec.start_turns;
    std::vector<int> last_seen(num_points, -1000000);
    std::vector<map::LandmarkId> current(num_points);
    std::vector<map::LandmarkId> session_landmarks;
    core::SE3 T_M_I_estimate = T_W_M.Inverse() * RoutePose(theta0, options.route_radius_m);
    core::SE3 T_W_I_previous;
    map::VertexId previous;
    for (int k = 0; k < num_vertices; ++k) {
      const core::SE3 T_W_I = RoutePose(theta0 + k * step_rad, options.route_radius_m);
      core::SE3 measured;
      if (k > 0) {
        core::Vector6d noise;
        for (int j = 0; j < 3; ++j) noise[j] = options.step_translation_sigma_m * gauss(rng);
        for (int j = 3; j < 6; ++j) noise[j] = options.step_rotation_sigma_rad * gauss(rng);
        noise[5] += options.step_yaw_bias_rad;
        measured = T_W_I_previous.Inverse() * T_W_I * core::SE3::Exp(noise);
        T_M_I_estimate = T_M_I_estimate * measured;
      }
      map::Vertex v;
      v.id = ids->Next<map::VertexId>();
      v.mission_id = mission_id;
      v.t_ns = 1'000'000'000'000'000'000LL + static_cast<int64_t>(s) * 1'000'000'000'000LL +
               k * core::SecondsToNs(options.vertex_period_s);
      v.T_M_I = T_M_I_estimate;
      v.T_W_I_ground_truth = T_W_I;
      const core::SE3 T_C_W = (T_W_I * T_I_C).Inverse();
      // The landmark's p_M places the point through this vertex's estimate: T_M_I_est T_W_I^-1.
      const core::SE3 T_M_W_local = T_M_I_estimate * T_W_I.Inverse();
      map::VisualFrame frame;
      for (int i = 0; i < num_points; ++i) {
        const Eigen::Vector3d p_C = T_C_W * points[i];
        Eigen::Vector2d uv;
        if (p_C.z() < 0.5 || p_C.norm() > options.max_range_m || !camera.Project(p_C, &uv) ||
            !camera.IsInImage(uv, 2.0)) {
          continue;
        }
        if (k - last_seen[i] > options.max_track_gap + 1) {
          map::Landmark landmark;
          landmark.id = ids->Next<map::LandmarkId>();
          landmark.mission_id = mission_id;
          landmark.p_M = T_M_W_local * points[i];
          current[i] = landmark.id;
          out.p_W[landmark.id] = points[i];
          out.world_point[landmark.id] = i;
          session_landmarks.push_back(landmark.id);
          LONGMAP_RETURN_IF_ERROR(out.map.AddLandmark(std::move(landmark)));
        }
        last_seen[i] = k;
        map::Keypoint keypoint;
        keypoint.uv_px = uv + options.pixel_noise_px * Eigen::Vector2d(gauss(rng), gauss(rng));
        keypoint.scale_px = 12.0;
        keypoint.uncertainty_px = options.pixel_noise_px > 0.0 ? options.pixel_noise_px : 1.0;
        std::array<uint8_t, map::kDescriptorBytes> d = descriptors[i];
        for (int f = 0; f < options.descriptor_bit_flips; ++f) {
          d[rng() % map::kDescriptorBytes] ^= static_cast<uint8_t>(1u << (rng() % 8));
        }
        frame.AddKeypoint(keypoint, d.data(), i);
        frame.landmark_ids.back() = current[i];
      }
      const int clutter = static_cast<int>(options.clutter_fraction * static_cast<double>(frame.size()));
      for (int c = 0; c < clutter; ++c) {
        map::Keypoint keypoint;
        keypoint.uv_px = {unit(rng) * 751.0, unit(rng) * 479.0};
        keypoint.scale_px = 12.0;
        std::array<uint8_t, map::kDescriptorBytes> d;
        for (uint8_t& b : d) b = static_cast<uint8_t>(rng() & 0xff);
        frame.AddKeypoint(keypoint, d.data());
      }
      v.frames.push_back(std::move(frame));
      const map::VertexId id = v.id;
      LONGMAP_RETURN_IF_ERROR(out.map.AddVertex(std::move(v)));
      if (previous.valid()) {
        map::RelativePoseEdge relative;
        relative.T_A_B = measured;
        relative.covariance = step_covariance;
        LONGMAP_RETURN_IF_ERROR(out.map.AddEdge(map::Edge{ids->Next<map::EdgeId>(), previous, id, relative}));
      }
      previous = id;
      T_W_I_previous = T_W_I;
    }
    for (const map::LandmarkId& id : session_landmarks) {
      map::Landmark& l = out.map.MutableLandmark(id);
      l.quality = static_cast<int>(l.observations.size()) >= options.min_observers ? map::LandmarkQuality::kGood
                                                                                   : map::LandmarkQuality::kBad;
    }
  }
  return out;
}

}  // namespace longmap::synthetic

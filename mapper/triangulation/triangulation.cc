#include "mapper/triangulation/triangulation.h"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace longmap::triangulation {
namespace {

struct Ray {
  core::SE3 T_C_M;  // landmark mission frame into the observing camera
  const sensors::Camera* camera;
  Eigen::Vector2d uv_px;
  double sigma_px;
};

// Sum of squared normalized reprojection errors; +inf if the point is behind a camera.
double Cost(const std::vector<Ray>& rays, const Eigen::Vector3d& X, Eigen::Matrix3d* H,
            Eigen::Vector3d* g) {
  double cost = 0.0;
  if (H != nullptr) {
    H->setZero();
    g->setZero();
  }
  for (const Ray& r : rays) {
    const Eigen::Vector3d p_C = r.T_C_M * X;
    Eigen::Vector2d uv;
    sensors::ProjectionJacobianPoint J;
    if (!r.camera->Project(p_C, &uv, H != nullptr ? &J : nullptr)) {
      return std::numeric_limits<double>::infinity();
    }
    const Eigen::Vector2d e = (uv - r.uv_px) / r.sigma_px;
    cost += e.squaredNorm();
    if (H != nullptr) {
      const Eigen::Matrix<double, 2, 3> Jx = J * r.T_C_M.R() / r.sigma_px;
      *H += Jx.transpose() * Jx;
      *g += Jx.transpose() * e;
    }
  }
  return cost;
}

Eigen::Vector3d Refine(const std::vector<Ray>& rays, Eigen::Vector3d X, int max_iterations) {
  double lambda = 1e-3;
  Eigen::Matrix3d H;
  Eigen::Vector3d g;
  double cost = Cost(rays, X, &H, &g);
  for (int it = 0; it < max_iterations && std::isfinite(cost); ++it) {
    Eigen::Matrix3d A = H;
    A.diagonal() *= 1.0 + lambda;
    const Eigen::Vector3d dx = A.ldlt().solve(-g);
    if (!dx.allFinite()) break;
    const Eigen::Vector3d candidate = X + dx;
    const double new_cost = Cost(rays, candidate, nullptr, nullptr);
    if (new_cost < cost) {
      X = candidate;
      lambda = std::max(lambda * 0.1, 1e-9);
      if (cost - new_cost < 1e-12 * cost) break;
      cost = Cost(rays, X, &H, &g);
    } else {
      lambda *= 10.0;
      if (lambda > 1e8) break;
    }
  }
  return X;
}

}  // namespace

core::Status TriangulationOptions::Validate() const {
  if (min_observations < 2) {
    return core::InvalidArgument("min_observations: expected >= 2, got " +
                                 std::to_string(min_observations));
  }
  if (max_iterations < 0) {
    return core::InvalidArgument("max_iterations: expected >= 0, got " +
                                 std::to_string(max_iterations));
  }
  if (!(min_ray_angle_deg > 0.0 && min_ray_angle_deg < 90.0)) {
    return core::InvalidArgument("min_ray_angle_deg: expected in (0, 90), got " +
                                 std::to_string(min_ray_angle_deg));
  }
  return quality.Validate();
}

std::optional<Eigen::Vector3d> TriangulateRays(const std::vector<Eigen::Vector3d>& centres,
                                               const std::vector<Eigen::Vector3d>& bearings,
                                               double min_ray_angle_deg) {
  if (centres.size() < 2 || centres.size() != bearings.size()) return std::nullopt;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < centres.size(); ++i) {
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - bearings[i] * bearings[i].transpose();
    A += P;
    rhs += P * centres[i];
  }
  // Two rays at angle theta give a smallest eigenvalue of 1 - cos(theta) along their mean
  // direction; more rays only add to it.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(A);
  const double min_eigenvalue = 1.0 - std::cos(min_ray_angle_deg * M_PI / 180.0);
  if (eigen.eigenvalues()(0) < min_eigenvalue) return std::nullopt;
  return Eigen::Vector3d(A.ldlt().solve(rhs));
}

core::Expected<RetriangulationResult> RetriangulateLandmarks(map::Map* map,
                                                             const TriangulationOptions& options,
                                                             core::ProgressReporter* progress) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  RetriangulationResult result;
  double error_sum_px = 0.0;
  int64_t error_count = 0;
  std::vector<Ray> rays;
  std::vector<Eigen::Vector3d> centres;
  std::vector<Eigen::Vector3d> bearings;
  for (const auto& [id, landmark] : map->landmarks()) {
    if (progress != nullptr) progress->Add();
    rays.clear();
    centres.clear();
    bearings.clear();
    const core::SE3 T_M_G = map->mission(landmark.mission_id).T_G_M.Inverse();
    for (const map::Observation& o : landmark.observations) {
      const map::Vertex& v = map->vertex(o.vertex_id);
      const sensors::Camera& camera = map->mission(v.mission_id).rig.cameras[o.camera_index].camera;
      const map::Keypoint& kp = v.frames[o.camera_index].keypoints[o.keypoint_index];
      const core::SE3 T_M_C = T_M_G * map->T_G_C(o.vertex_id, o.camera_index);
      Eigen::Vector3d bearing_C;
      if (!camera.Unproject(kp.uv_px, &bearing_C)) continue;
      rays.push_back({T_M_C.Inverse(), &camera, kp.uv_px, kp.uncertainty_px});
      centres.push_back(T_M_C.t());
      bearings.push_back(T_M_C.q() * bearing_C.normalized());
    }
    std::optional<Eigen::Vector3d> X;
    if (static_cast<int>(rays.size()) >= options.min_observations) {
      X = TriangulateRays(centres, bearings, options.min_ray_angle_deg);
    }
    if (!X || !std::isfinite(Cost(rays, *X, nullptr, nullptr))) {
      ++result.failed;
      continue;
    }
    const Eigen::Vector3d refined = Refine(rays, *X, options.max_iterations);
    map->MutableLandmark(id).p_M = refined;
    ++result.triangulated;
    for (const Ray& r : rays) {
      Eigen::Vector2d uv;
      if (r.camera->Project(r.T_C_M * refined, &uv)) {
        error_sum_px += (uv - r.uv_px).norm();
        ++error_count;
      }
    }
  }
  if (error_count > 0) result.mean_reprojection_error_px = error_sum_px / error_count;
  LONGMAP_ASSIGN_OR_RETURN(const landmark_quality::LandmarkQualityResult quality,
                           landmark_quality::UpdateLandmarkQuality(map, options.quality));
  result.good = quality.good;
  result.bad = quality.bad;
  return result;
}

}  // namespace longmap::triangulation

#include "shared/eval/alignment.h"

#include <cmath>

#include <Eigen/SVD>

#include "shared/core/so3.h"

namespace longmap::eval {
namespace {

// Below this ratio of singular values the cross-covariance is treated as rank-deficient: the
// positions then lie on a line (or a point) and the rotation is not determined by them.
constexpr double kDegenerateRatio = 1e-12;

Eigen::Vector3d Mean(const std::vector<Eigen::Vector3d>& p) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : p) sum += v;
  return sum / static_cast<double>(p.size());
}

core::Status CheckSizes(const std::vector<Eigen::Vector3d>& p_E,
                        const std::vector<Eigen::Vector3d>& p_G, size_t minimum,
                        const char* method) {
  LONGMAP_CHECK(p_E.size() == p_G.size(), "alignment needs one estimate per ground-truth position");
  if (p_E.size() < minimum) {
    return core::InvalidArgument(std::string(method) + " alignment needs at least " +
                                 std::to_string(minimum) + " associated poses, got " +
                                 std::to_string(p_E.size()));
  }
  return core::Status::Ok();
}

}  // namespace

const char* AlignmentMethodName(AlignmentMethod method) {
  switch (method) {
    case AlignmentMethod::kNone:
      return "none";
    case AlignmentMethod::kSe3:
      return "se3";
    case AlignmentMethod::kSim3:
      return "sim3";
    case AlignmentMethod::kYaw:
      return "yaw";
  }
  return "unknown";
}

core::Expected<AlignmentMethod> AlignmentMethodFromName(const std::string& name) {
  for (AlignmentMethod method : {AlignmentMethod::kNone, AlignmentMethod::kSe3,
                                 AlignmentMethod::kSim3, AlignmentMethod::kYaw}) {
    if (name == AlignmentMethodName(method)) return method;
  }
  return core::InvalidArgument("unknown alignment '" + name + "', expected se3, sim3, yaw or none");
}

Eigen::Matrix4d Sim3Transform::Matrix() const {
  Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
  S.topLeftCorner<3, 3>() = scale * T_G_E.R();
  S.topRightCorner<3, 1>() = T_G_E.t();
  return S;
}

core::Expected<Sim3Transform> AlignUmeyama(const std::vector<Eigen::Vector3d>& p_E,
                                           const std::vector<Eigen::Vector3d>& p_G,
                                           bool with_scale) {
  LONGMAP_RETURN_IF_ERROR(CheckSizes(p_E, p_G, 3, with_scale ? "sim3" : "se3"));
  // Umeyama's Lemma with x = p_E, y = p_G, n points:
  //   mu_x, mu_y the means, sigma_x^2 = 1/n sum |x_i - mu_x|^2,
  //   Sigma_xy = 1/n sum (y_i - mu_y)(x_i - mu_x)^T = U D V^T,
  //   S = diag(1, 1, det(U) det(V)),  R = U S V^T,  s = tr(D S) / sigma_x^2,  t = mu_y - s R mu_x.
  // det(U) det(V) rather than det(Sigma_xy) keeps a planar trajectory (rank 2) a rotation.
  const Eigen::Vector3d mu_x = Mean(p_E);
  const Eigen::Vector3d mu_y = Mean(p_G);
  const double n = static_cast<double>(p_E.size());
  Eigen::Matrix3d sigma_xy = Eigen::Matrix3d::Zero();
  double sigma_x2 = 0.0;
  for (size_t i = 0; i < p_E.size(); ++i) {
    const Eigen::Vector3d x = p_E[i] - mu_x;
    sigma_xy += (p_G[i] - mu_y) * x.transpose();
    sigma_x2 += x.squaredNorm();
  }
  sigma_xy /= n;
  sigma_x2 /= n;

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma_xy, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  if (!(d[0] > 0.0) || d[1] <= kDegenerateRatio * d[0]) {
    return core::InvalidArgument(std::string(with_scale ? "sim3" : "se3") +
                                 " alignment needs positions that are not all on one line (the "
                                 "rotation about it is undetermined)");
  }
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) S(2, 2) = -1.0;
  const Eigen::Matrix3d R = svd.matrixU() * S * svd.matrixV().transpose();
  const double s = with_scale ? (d.asDiagonal() * S).trace() / sigma_x2 : 1.0;

  Sim3Transform result;
  result.scale = s;
  result.T_G_E = core::SE3(R, mu_y - s * R * mu_x);
  return result;
}

core::Expected<Sim3Transform> AlignYaw(const std::vector<Eigen::Vector3d>& p_E,
                                       const std::vector<Eigen::Vector3d>& p_G) {
  LONGMAP_RETURN_IF_ERROR(CheckSizes(p_E, p_G, 2, "yaw"));
  // With x_i = p_E_i - mu_x, y_i = p_G_i - mu_y, the cost sum |y_i - Rz(theta) x_i|^2 is
  // constant - 2 sum y_i^T Rz(theta) x_i, and
  //   y^T Rz(theta) x = cos(theta) (x_x y_x + x_y y_y) + sin(theta) (x_x y_y - x_y y_x) + x_z y_z,
  // so with A = sum (x_x y_x + x_y y_y), B = sum (x_x y_y - x_y y_x) the optimum is
  //   theta = atan2(B, A),   t = mu_y - Rz(theta) mu_x.
  const Eigen::Vector3d mu_x = Mean(p_E);
  const Eigen::Vector3d mu_y = Mean(p_G);
  double a = 0.0;
  double b = 0.0;
  double spread = 0.0;
  for (size_t i = 0; i < p_E.size(); ++i) {
    const Eigen::Vector3d x = p_E[i] - mu_x;
    const Eigen::Vector3d y = p_G[i] - mu_y;
    a += x.x() * y.x() + x.y() * y.y();
    b += x.x() * y.y() - x.y() * y.x();
    spread += x.head<2>().squaredNorm();
  }
  if (!(spread > 0.0) || (a == 0.0 && b == 0.0)) {
    return core::InvalidArgument(
        "yaw alignment needs positions spread in the horizontal (x, y) plane");
  }
  const Eigen::Matrix3d Rz = core::RotationZ(std::atan2(b, a));
  Sim3Transform result;
  result.T_G_E = core::SE3(Rz, mu_y - Rz * mu_x);
  return result;
}

core::Expected<Sim3Transform> Align(const std::vector<Eigen::Vector3d>& p_E,
                                    const std::vector<Eigen::Vector3d>& p_G,
                                    AlignmentMethod method) {
  switch (method) {
    case AlignmentMethod::kNone:
      LONGMAP_RETURN_IF_ERROR(CheckSizes(p_E, p_G, 1, "no"));
      return Sim3Transform{};
    case AlignmentMethod::kSe3:
      return AlignUmeyama(p_E, p_G, /*with_scale=*/false);
    case AlignmentMethod::kSim3:
      return AlignUmeyama(p_E, p_G, /*with_scale=*/true);
    case AlignmentMethod::kYaw:
      return AlignYaw(p_E, p_G);
  }
  return core::InvalidArgument("unknown alignment method");
}

}  // namespace longmap::eval

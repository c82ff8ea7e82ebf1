#include "shared/sensors/pinhole_radtan.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "shared/core/check.h"

namespace longmap::sensors {
namespace {

// Smallest positive root u of 5 k2 u^2 + 3 k1 u + 1 = 0, i.e. of d(r rad) / dr with u = r^2;
// +inf when there is none (the polynomial is 1 at u = 0, so then it stays positive).
double FirstFoldRadiusSquared(double k1, double k2) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double a = 5.0 * k2;
  const double b = 3.0 * k1;
  if (a == 0.0) return b < 0.0 ? -1.0 / b : kInf;
  const double disc = b * b - 4.0 * a;
  if (disc < 0.0) return kInf;
  // Numerically stable roots: q = -(b + sign(b) sqrt(disc)) / 2, roots q / a and 1 / q.
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  double best = kInf;
  for (const double root : {q / a, 1.0 / q}) {
    if (root > 0.0 && root < best) best = root;
  }
  return best;
}

constexpr int kMaxNewtonIterations = 50;
constexpr int kMaxStepHalvings = 40;
// Convergence in the normalized image plane; 1e-12 is ~1e-9 px at f = 500 px.
constexpr double kUnprojectTolerance = 1e-12;

}  // namespace

PinholeRadtanModel::PinholeRadtanModel(std::span<const double> params) : pinhole_(params) {
  LONGMAP_CHECK(params.size() == kNumParams, "pinhole-radtan needs 8 parameters");
  k1_ = params[4];
  k2_ = params[5];
  p1_ = params[6];
  p2_ = params[7];
  max_r2_ = FirstFoldRadiusSquared(k1_, k2_);
}

Eigen::Vector2d PinholeRadtanModel::Distort(const Eigen::Vector2d& m, Eigen::Matrix2d* J_m) const {
  const double mx = m.x();
  const double my = m.y();
  const double mx2 = mx * mx;
  const double my2 = my * my;
  const double mxy = mx * my;
  const double r2 = mx2 + my2;
  const double rad = 1.0 + r2 * (k1_ + k2_ * r2);
  const Eigen::Vector2d md(mx * rad + 2.0 * p1_ * mxy + p2_ * (r2 + 2.0 * mx2),
                           my * rad + p1_ * (r2 + 2.0 * my2) + 2.0 * p2_ * mxy);
  if (J_m != nullptr) {
    const double q = k1_ + 2.0 * k2_ * r2;  // d rad / d (r^2)
    const double off = 2.0 * mxy * q + 2.0 * p1_ * mx + 2.0 * p2_ * my;
    *J_m << rad + 2.0 * mx2 * q + 2.0 * p1_ * my + 6.0 * p2_ * mx, off,  //
        off, rad + 2.0 * my2 * q + 6.0 * p1_ * my + 2.0 * p2_ * mx;
  }
  return md;
}

bool PinholeRadtanModel::Project(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
                                 Eigen::Matrix<double, 2, 3>* J_point,
                                 Eigen::Matrix<double, 2, Eigen::Dynamic>* J_params) const {
  Eigen::Vector2d m;
  double inv_z = 0.0;
  if (!PerspectiveDivide(p_C, &m, &inv_z)) return false;
  const double r2 = m.squaredNorm();
  if (!(r2 < max_r2_)) return false;

  Eigen::Matrix2d J_m;
  const Eigen::Vector2d md = Distort(m, J_point != nullptr ? &J_m : nullptr);
  *uv = pinhole_.ToPixel(md);
  if (!uv->allFinite()) return false;

  if (J_point != nullptr) *J_point = pinhole_.ToPixelJacobian(J_m * PerspectiveJacobian(m, inv_z));
  if (J_params != nullptr) {
    const double fx = pinhole_.fx;
    const double fy = pinhole_.fy;
    const double mx = m.x();
    const double my = m.y();
    const double r4 = r2 * r2;
    J_params->resize(2, kNumParams);
    J_params->leftCols<PinholeIntrinsics::kNumParams>() = PinholeIntrinsics::ParamsJacobian(md);
    J_params->rightCols<4>() << fx * mx * r2, fx * mx * r4, fx * 2.0 * mx * my,
        fx * (r2 + 2.0 * mx * mx),  //
        fy * my * r2, fy * my * r4, fy * (r2 + 2.0 * my * my), fy * 2.0 * mx * my;
  }
  return true;
}

bool PinholeRadtanModel::Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* bearing_C) const {
  const Eigen::Vector2d md_obs = pinhole_.ToNormalized(uv);
  if (!md_obs.allFinite()) return false;
  const double tolerance = kUnprojectTolerance * std::max(1.0, md_obs.norm());

  // Start from the radial-only inverse series r = r_d (1 + b1 r_d^2 + b2 r_d^4 + b3 r_d^6) with
  // b1 = -k1, b2 = 3 k1^2 - k2, b3 = -12 k1^3 + 8 k1 k2 (Drap and Lefevre 2016), which saves
  // about two Newton iterations; pulled inside the fold radius if it lands beyond it.
  const double rd2 = md_obs.squaredNorm();
  const double b1 = -k1_;
  const double b2 = 3.0 * k1_ * k1_ - k2_;
  const double b3 = -12.0 * k1_ * k1_ * k1_ + 8.0 * k1_ * k2_;
  Eigen::Vector2d m = (1.0 + rd2 * (b1 + rd2 * (b2 + rd2 * b3))) * md_obs;
  if (!m.allFinite() || m.dot(md_obs) <= 0.0) m = md_obs;
  if (!(m.squaredNorm() < max_r2_)) m *= std::sqrt(0.5 * max_r2_ / m.squaredNorm());

  Eigen::Matrix2d J;
  Eigen::Vector2d e = Distort(m, &J) - md_obs;
  double cost = e.squaredNorm();
  for (int it = 0; it < kMaxNewtonIterations && cost > tolerance * tolerance; ++it) {
    // The 2x2 Newton system J step = e, by Cramer's rule.
    const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
    if (!(std::abs(det) > 1e-300)) return false;
    const Eigen::Vector2d step((J(1, 1) * e.x() - J(0, 1) * e.y()) / det,
                               (J(0, 0) * e.y() - J(1, 0) * e.x()) / det);
    // Halve the Newton step until it lowers the residual and stays inside the valid domain:
    // plain Newton can overshoot past the fold radius for strong barrel distortion.
    bool improved = false;
    double alpha = 1.0;
    for (int h = 0; h < kMaxStepHalvings; ++h, alpha *= 0.5) {
      const Eigen::Vector2d m_new = m - alpha * step;
      if (!(m_new.squaredNorm() < max_r2_)) continue;
      Eigen::Matrix2d J_new;
      const Eigen::Vector2d e_new = Distort(m_new, &J_new) - md_obs;
      const double cost_new = e_new.squaredNorm();
      if (cost_new < cost) {
        m = m_new;
        e = e_new;
        J = J_new;
        cost = cost_new;
        improved = true;
        break;
      }
    }
    if (!improved) break;  // at the floating-point floor, or stuck: judged below
  }
  if (!(cost <= tolerance * tolerance)) return false;
  *bearing_C = Eigen::Vector3d(m.x(), m.y(), 1.0).normalized();
  return true;
}

}  // namespace longmap::sensors

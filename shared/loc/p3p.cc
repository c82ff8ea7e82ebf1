#include "shared/loc/p3p.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace longmap::loc {
namespace {

// Real roots of c3 x^3 + c2 x^2 + c1 x + c0, polished by Newton's method. Falls back to the
// quadratic when the cubic term vanishes (D2 singular).
int SolveCubic(double c3, double c2, double c1, double c0, double roots[3]) {
  const double scale = std::max({std::abs(c3), std::abs(c2), std::abs(c1), std::abs(c0)});
  if (scale == 0.0) return 0;
  int n = 0;
  if (std::abs(c3) < 1e-12 * scale) {
    if (std::abs(c2) < 1e-12 * scale) {
      if (c1 == 0.0) return 0;
      roots[0] = -c0 / c1;
      return 1;
    }
    const double disc = c1 * c1 - 4.0 * c2 * c0;
    if (disc < 0.0) return 0;
    const double q = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
    roots[n++] = q / c2;
    if (q != 0.0) roots[n++] = c0 / q;
    return n;
  }
  // Depressed cubic t^3 + p t + q with x = t - a / 3.
  const double a = c2 / c3;
  const double b = c1 / c3;
  const double c = c0 / c3;
  const double p = b - a * a / 3.0;
  const double q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
  const double disc = q * q / 4.0 + p * p * p / 27.0;
  if (disc > 0.0) {
    const double s = std::sqrt(disc);
    roots[n++] = std::cbrt(-q / 2.0 + s) + std::cbrt(-q / 2.0 - s) - a / 3.0;
  } else {
    // Three real roots (trigonometric form); p <= 0 here.
    const double r = std::sqrt(std::max(0.0, -p / 3.0));
    const double arg = r > 0.0 ? std::clamp(-q / (2.0 * r * r * r), -1.0, 1.0) : 0.0;
    const double phi = std::acos(arg);
    for (int k = 0; k < 3; ++k) roots[n++] = 2.0 * r * std::cos((phi + 2.0 * M_PI * k) / 3.0) - a / 3.0;
  }
  for (int i = 0; i < n; ++i) {
    for (int it = 0; it < 3; ++it) {
      const double x = roots[i];
      const double f = ((x + a) * x + b) * x + c;
      const double df = (3.0 * x + 2.0 * a) * x + b;
      if (df == 0.0) break;
      roots[i] = x - f / df;
    }
  }
  return n;
}

// Coefficients of det(A + g B) = det A + g tr(adj(A) B) + g^2 tr(A adj(B)) + g^3 det B.
Eigen::Matrix3d Adjugate(const Eigen::Matrix3d& m) {
  Eigen::Matrix3d adj;
  adj(0, 0) = m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1);
  adj(0, 1) = m(0, 2) * m(2, 1) - m(0, 1) * m(2, 2);
  adj(0, 2) = m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1);
  adj(1, 0) = m(1, 2) * m(2, 0) - m(1, 0) * m(2, 2);
  adj(1, 1) = m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0);
  adj(1, 2) = m(0, 2) * m(1, 0) - m(0, 0) * m(1, 2);
  adj(2, 0) = m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0);
  adj(2, 1) = m(0, 1) * m(2, 0) - m(0, 0) * m(2, 1);
  adj(2, 2) = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
  return adj;
}

// An orthonormal frame from a triangle: x along p1 - p0, z normal to the triangle.
bool TriangleFrame(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                   Eigen::Matrix3d* frame) {
  const Eigen::Vector3d e1 = p1 - p0;
  const Eigen::Vector3d n = e1.cross(p2 - p0);
  const double e1_norm = e1.norm();
  const double n_norm = n.norm();
  if (e1_norm == 0.0 || n_norm <= 1e-12 * e1_norm * (p2 - p0).norm()) return false;
  frame->col(0) = e1 / e1_norm;
  frame->col(2) = n / n_norm;
  frame->col(1) = frame->col(2).cross(frame->col(0));
  return true;
}

}  // namespace

P3PSolutions SolveP3P(const std::array<Eigen::Vector3d, 3>& y,
                      const std::array<Eigen::Vector3d, 3>& x) {
  P3PSolutions out;
  const double b12 = y[0].dot(y[1]);
  const double b13 = y[0].dot(y[2]);
  const double b23 = y[1].dot(y[2]);
  const double a12 = (x[0] - x[1]).squaredNorm();
  const double a13 = (x[0] - x[2]).squaredNorm();
  const double a23 = (x[1] - x[2]).squaredNorm();
  Eigen::Matrix3d world_frame;
  if (!TriangleFrame(x[0], x[1], x[2], &world_frame)) return out;
  if (std::max({b12, b13, b23}) > 1.0 - 1e-12) return out;  // coincident bearings

  Eigen::Matrix3d m12, m13, m23;
  m12 << 1, -b12, 0, -b12, 1, 0, 0, 0, 0;
  m13 << 1, 0, -b13, 0, 0, 0, -b13, 0, 1;
  m23 << 0, 0, 0, 0, 1, -b23, 0, -b23, 1;
  const Eigen::Matrix3d d1 = a23 * m12 - a12 * m23;
  const Eigen::Matrix3d d2 = a23 * m13 - a13 * m23;

  double gammas[3];
  const int num_gammas =
      SolveCubic(d2.determinant(), (d1 * Adjugate(d2)).trace(), (Adjugate(d1) * d2).trace(),
                 d1.determinant(), gammas);
  // The cubic's real roots, largest first; the first degenerate conic that is a pair of real lines
  // carries all solutions. With no real cubic term, D2 itself is the degenerate member.
  // (Three compare-swaps: std::sort on a 3-array trips a false -Warray-bounds in g++ 12.)
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i + 1 < num_gammas; ++i) {
      if (gammas[i] < gammas[i + 1]) std::swap(gammas[i], gammas[i + 1]);
    }
  }
  const Eigen::Matrix3d m_sum = m12 + m13 + m23;
  const double a_sum = a12 + a13 + a23;
  for (int g = 0; g <= num_gammas && out.count == 0; ++g) {
    Eigen::Matrix3d d0;
    if (g < num_gammas) {
      d0 = d1 + gammas[g] * d2;
    } else {
      if (std::abs(d2.determinant()) > 1e-9 * d2.squaredNorm() * d2.norm()) break;
      d0 = d2;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(d0);
    const Eigen::Vector3d& ev = eig.eigenvalues();  // ascending
    // Null eigenvalue = smallest magnitude; the other two must differ in sign.
    int null_i = 0;
    for (int i = 1; i < 3; ++i) {
      if (std::abs(ev[i]) < std::abs(ev[null_i])) null_i = i;
    }
    const int pos_i = 2;
    const int neg_i = 0;
    if (null_i == pos_i || null_i == neg_i || !(ev[pos_i] > 0.0 && ev[neg_i] < 0.0)) continue;
    const double s = std::sqrt(-ev[neg_i] / ev[pos_i]);
    const Eigen::Vector3d ep = eig.eigenvectors().col(pos_i);
    const Eigen::Vector3d en = eig.eigenvectors().col(neg_i);
    for (int sign = -1; sign <= 1; sign += 2) {
      const Eigen::Vector3d w = ep + sign * s * en;
      // Orthonormal basis (u1, u2) of the plane w . Lambda = 0.
      const Eigen::Vector3d wn = w.normalized();
      const Eigen::Vector3d helper =
          std::abs(wn.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
      const Eigen::Vector3d u1 = wn.cross(helper).normalized();
      const Eigen::Vector3d u2 = wn.cross(u1);
      Eigen::Matrix<double, 3, 2> u;
      u << u1, u2;
      // On the line D1 and D2 agree up to the factor -gamma; use the better-conditioned one.
      const Eigen::Matrix2d q1 = u.transpose() * d1 * u;
      const Eigen::Matrix2d q2 = u.transpose() * d2 * u;
      const Eigen::Matrix2d q = q1.norm() >= q2.norm() ? q1 : q2;
      const double disc = q(0, 1) * q(0, 1) - q(0, 0) * q(1, 1);
      if (disc < 0.0) continue;
      const double root = std::sqrt(disc);
      for (int r = -1; r <= 1; r += 2) {
        Eigen::Vector2d ab;
        if (std::abs(q(0, 0)) >= std::abs(q(1, 1))) {
          if (q(0, 0) == 0.0) continue;
          ab << (-q(0, 1) + r * root) / q(0, 0), 1.0;
        } else {
          ab << 1.0, (-q(0, 1) + r * root) / q(1, 1);
        }
        Eigen::Vector3d lambda = u * ab;
        if (lambda.minCoeff() <= 0.0) lambda = -lambda;
        if (lambda.minCoeff() <= 0.0) continue;  // mixed signs: a point behind the camera
        const double norm2 = lambda.dot(m_sum * lambda);
        if (!(norm2 > 0.0)) continue;
        lambda *= std::sqrt(a_sum / norm2);
        // Gauss-Newton on r_ij = Lambda^T M_ij Lambda - a_ij, dr/dLambda = 2 Lambda^T M_ij.
        for (int it = 0; it < 5; ++it) {
          Eigen::Vector3d res(lambda.dot(m12 * lambda) - a12, lambda.dot(m13 * lambda) - a13,
                              lambda.dot(m23 * lambda) - a23);
          Eigen::Matrix3d jac;
          jac.row(0) = 2.0 * (m12 * lambda).transpose();
          jac.row(1) = 2.0 * (m13 * lambda).transpose();
          jac.row(2) = 2.0 * (m23 * lambda).transpose();
          const Eigen::FullPivLU<Eigen::Matrix3d> lu(jac);
          if (!lu.isInvertible()) break;
          const Eigen::Vector3d step = lu.solve(res);
          lambda -= step;
          if (step.norm() < 1e-14 * lambda.norm()) break;
        }
        if (lambda.minCoeff() <= 0.0) continue;
        const Eigen::Vector3d residual(lambda.dot(m12 * lambda) - a12, lambda.dot(m13 * lambda) - a13,
                                       lambda.dot(m23 * lambda) - a23);
        if (residual.cwiseAbs().maxCoeff() > 1e-6 * a_sum) continue;  // a spurious root

        const std::array<Eigen::Vector3d, 3> p_C = {lambda[0] * y[0], lambda[1] * y[1],
                                                    lambda[2] * y[2]};
        Eigen::Matrix3d camera_frame;
        if (!TriangleFrame(p_C[0], p_C[1], p_C[2], &camera_frame)) continue;
        CameraPose pose;
        pose.R_C_W = camera_frame * world_frame.transpose();
        pose.t_C_W = p_C[0] - pose.R_C_W * x[0];
        bool duplicate = false;
        for (int k = 0; k < out.count; ++k) {
          duplicate |= (out.poses[k].t_C_W - pose.t_C_W).norm() < 1e-9 * (1.0 + pose.t_C_W.norm()) &&
                       (out.poses[k].R_C_W - pose.R_C_W).norm() < 1e-9;
        }
        if (!duplicate && out.count < 4) out.poses[out.count++] = pose;
      }
    }
  }
  return out;
}

}  // namespace longmap::loc

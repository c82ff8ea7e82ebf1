#include "mapper/alignment/transform_ransac.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Cholesky>

#include "shared/core/random.h"
#include "shared/core/so3.h"
#include "shared/core/text.h"

namespace longmap::alignment {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::vector<uint32_t> Inliers(std::span<const TransformEstimate> estimates, const core::SE3& T,
                              const TransformRansacOptions& options, double* total_error) {
  std::vector<uint32_t> inliers;
  *total_error = 0.0;
  const double max_rotation_rad = options.max_rotation_deg * kDegToRad;
  for (uint32_t i = 0; i < estimates.size(); ++i) {
    const double dt = core::TranslationDistance(T, estimates[i].T);
    const double dr = core::RotationDistance(T, estimates[i].T);
    if (dt <= options.max_translation_m && dr <= max_rotation_rad) {
      inliers.push_back(i);
      // Normalized so that position and angle weigh alike in the tie break.
      *total_error += dt / options.max_translation_m + dr / max_rotation_rad;
    }
  }
  return inliers;
}

// Gauss-Newton on the free directions S (see the header), from T; *covariance as the header says.
core::SE3 Refine(std::span<const TransformEstimate> estimates, const std::vector<uint32_t>& inliers,
                 core::SE3 T, const TransformRansacOptions& options, core::Matrix6d* covariance) {
  const int free = options.yaw_only ? 4 : 6;
  Eigen::Matrix<double, 6, Eigen::Dynamic> S = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, free);
  if (options.yaw_only) {
    S(0, 0) = S(1, 1) = S(2, 2) = S(5, 3) = 1.0;
  } else {
    S.setIdentity();
  }
  core::Vector6d floor_sigmas;
  floor_sigmas << Eigen::Vector3d::Constant(options.floor_translation_sigma_m),
      Eigen::Vector3d::Constant(options.floor_rotation_sigma_deg * kDegToRad);
  const core::Matrix6d floor = floor_sigmas.cwiseAbs2().asDiagonal();
  std::vector<core::Matrix6d> weights(inliers.size());
  core::Matrix6d W_sum = core::Matrix6d::Zero();
  for (size_t k = 0; k < inliers.size(); ++k) {
    const core::Matrix6d c = estimates[inliers[k]].covariance + floor;
    weights[k] = c.ldlt().solve(core::Matrix6d::Identity());
    weights[k] = 0.5 * (weights[k] + weights[k].transpose()).eval();
    W_sum += weights[k];
  }
  const Eigen::MatrixXd H = S.transpose() * W_sum * S;
  const Eigen::LDLT<Eigen::MatrixXd> H_ldlt(H);
  for (int iteration = 0; iteration < options.refinement_iterations; ++iteration) {
    core::Vector6d g = core::Vector6d::Zero();
    for (size_t k = 0; k < inliers.size(); ++k) {
      g += weights[k] * (T.Inverse() * estimates[inliers[k]].T).Log();
    }
    const Eigen::VectorXd x = H_ldlt.solve(S.transpose() * g);
    T = T * core::SE3::Exp(S * x);
    if (x.norm() < 1e-12) break;
  }
  double chi2 = 0.0;
  for (size_t k = 0; k < inliers.size(); ++k) {
    const core::Vector6d r = (T.Inverse() * estimates[inliers[k]].T).Log();
    chi2 += r.dot(weights[k] * r);
  }
  const double dof = 6.0 * static_cast<double>(inliers.size()) - free;
  const double birge = dof > 0.0 ? std::max(1.0, chi2 / dof) : 1.0;
  const Eigen::MatrixXd H_inv = H_ldlt.solve(Eigen::MatrixXd::Identity(free, free));
  *covariance = birge * S * H_inv * S.transpose();
  return T;
}

}  // namespace

core::Status TransformRansacOptions::Validate() const {
  auto fail = [](const std::string& key, const std::string& value, const std::string& expected) {
    return core::InvalidArgument("transform RANSAC: " + key + " " + value + ": expected " + expected);
  };
  if (max_iterations < 1) return fail("max_iterations", std::to_string(max_iterations), ">= 1");
  if (!(max_translation_m > 0.0)) {
    return fail("max_translation_m", core::FormatDouble(max_translation_m), "> 0");
  }
  if (!(max_rotation_deg > 0.0 && max_rotation_deg <= 180.0)) {
    return fail("max_rotation_deg", core::FormatDouble(max_rotation_deg), "in (0, 180]");
  }
  if (!(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0)) {
    return fail("min_inlier_ratio", core::FormatDouble(min_inlier_ratio), "in [0, 1]");
  }
  if (min_inliers < 1) return fail("min_inliers", std::to_string(min_inliers), ">= 1");
  if (!(floor_translation_sigma_m > 0.0)) {
    return fail("floor_translation_sigma_m", core::FormatDouble(floor_translation_sigma_m), "> 0");
  }
  if (!(floor_rotation_sigma_deg > 0.0)) {
    return fail("floor_rotation_sigma_deg", core::FormatDouble(floor_rotation_sigma_deg), "> 0");
  }
  if (refinement_iterations < 0) {
    return fail("refinement_iterations", std::to_string(refinement_iterations), ">= 0");
  }
  return core::Status::Ok();
}

core::SE3 ProjectToYaw(const core::SE3& T) {
  return core::SE3(core::RotationZ(core::YawOf(T.R())), T.t());
}

core::Expected<TransformRansacResult> EstimateTransformRansac(
    std::span<const TransformEstimate> estimates, const TransformRansacOptions& options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  TransformRansacResult result;
  if (estimates.empty()) return result;
  auto hypothesis = [&](size_t i) {
    return options.yaw_only ? ProjectToYaw(estimates[i].T) : estimates[i].T;
  };

  std::vector<size_t> candidates(estimates.size());
  std::iota(candidates.begin(), candidates.end(), size_t{0});
  if (estimates.size() > static_cast<size_t>(options.max_iterations)) {
    core::Random random(options.seed);
    candidates.resize(static_cast<size_t>(options.max_iterations));
    for (size_t& c : candidates) c = random.UniformInt<size_t>(0, estimates.size() - 1);
  }
  std::vector<uint32_t> best;
  double best_error = 0.0;
  core::SE3 best_T;
  for (size_t c : candidates) {
    const core::SE3 T = hypothesis(c);
    double error = 0.0;
    std::vector<uint32_t> inliers = Inliers(estimates, T, options, &error);
    if (inliers.size() > best.size() || (inliers.size() == best.size() && error < best_error)) {
      best = std::move(inliers);
      best_error = error;
      best_T = T;
    }
  }
  result.hypotheses = static_cast<int>(candidates.size());
  result.T = best_T;
  // Refine, re-collect the inliers around the refined transform, refine once more.
  for (int pass = 0; pass < 2 && !best.empty(); ++pass) {
    result.T = Refine(estimates, best, best_T, options, &result.covariance);
    double error = 0.0;
    std::vector<uint32_t> inliers = Inliers(estimates, result.T, options, &error);
    if (inliers.empty()) break;
    best = std::move(inliers);
    best_T = result.T;
  }
  result.inliers = best;
  result.inlier_ratio = static_cast<double>(best.size()) / static_cast<double>(estimates.size());
  result.accepted = static_cast<int>(best.size()) >= options.min_inliers &&
                    result.inlier_ratio >= options.min_inlier_ratio;
  return result;
}

}  // namespace longmap::alignment

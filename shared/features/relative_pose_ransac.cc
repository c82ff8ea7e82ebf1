#include "shared/features/relative_pose_ransac.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Eigenvalues>
#include <opencv2/calib3d.hpp>

#include "shared/core/random.h"
#include "shared/core/text.h"
#include "shared/features/epipolar.h"

namespace longmap::features {
namespace {

// Samples needed so that one of them is all-inlier with probability `confidence`:
//   k = log(1 - p) / log(1 - w^s),  w = inlier ratio, s = sample size.
int RequiredIterations(double inlier_ratio, int sample_size, double confidence, int cap) {
  const double w_s = std::pow(inlier_ratio, sample_size);
  if (w_s >= 1.0 - 1e-12) return 1;
  if (w_s <= 1e-12) return cap;
  const double k = std::log(1.0 - confidence) / std::log(1.0 - w_s);
  return static_cast<int>(std::min<double>(cap, std::ceil(k)));
}

// Inliers of translation direction t (t = 0: pure rotation) given u_k = R f0_k.
int Classify(const Eigen::Vector3d& t, const std::vector<Eigen::Vector3d>& u,
             const std::vector<Eigen::Vector3d>& f1, const std::vector<uint8_t>& valid,
             double max_sine, std::vector<uint8_t>* inliers) {
  inliers->assign(u.size(), 0);
  const bool rotation_only = t.squaredNorm() == 0.0;
  int count = 0;
  for (size_t k = 0; k < u.size(); ++k) {
    if (!valid[k]) continue;
    const double s = rotation_only ? u[k].cross(f1[k]).norm() : EpipolarSine(t, u[k], f1[k]);
    if (s <= max_sine) {
      (*inliers)[k] = 1;
      ++count;
    }
  }
  return count;
}

std::vector<uint8_t> ValidMask(const std::vector<Eigen::Vector3d>& a,
                               const std::vector<Eigen::Vector3d>& b, int* num_valid) {
  std::vector<uint8_t> valid(a.size(), 0);
  *num_valid = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    valid[k] = a[k].allFinite() && b[k].allFinite();
    *num_valid += valid[k];
  }
  return valid;
}

// Epipolar inliers of an essential matrix: sin(e) = |f1 . n| / |n|, n = E f0.
int ClassifyEssential(const Eigen::Matrix3d& E, const std::vector<Eigen::Vector3d>& f0,
                      const std::vector<Eigen::Vector3d>& f1, const std::vector<uint8_t>& valid,
                      double max_sine, std::vector<uint8_t>* inliers) {
  inliers->assign(f0.size(), 0);
  int count = 0;
  for (size_t k = 0; k < f0.size(); ++k) {
    if (!valid[k]) continue;
    const Eigen::Vector3d normal = E * f0[k];
    const double norm = normal.norm();
    const double s = norm > 1e-12 ? std::abs(f1[k].dot(normal)) / norm : 0.0;
    if (s <= max_sine) {
      (*inliers)[k] = 1;
      ++count;
    }
  }
  return count;
}

// Linear 8-point fit on bearings: f1^T E f0 = sum_ij f1_i f0_j E_ij = 0 for each inlier, so
// vec(E) (row-major) is the eigenvector of sum_k a_k a_k^T, a_k = f1_k (x) f0_k, with the
// smallest eigenvalue; then projected onto the essential matrices (singular values 1, 1, 0).
bool RefineEssential(const std::vector<Eigen::Vector3d>& f0, const std::vector<Eigen::Vector3d>& f1,
                     const std::vector<uint8_t>& inliers, Eigen::Matrix3d* E) {
  Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
  int count = 0;
  for (size_t k = 0; k < f0.size(); ++k) {
    if (!inliers[k]) continue;
    Eigen::Matrix<double, 9, 1> a;
    for (int i = 0; i < 3; ++i) a.segment<3>(3 * i) = f1[k][i] * f0[k];
    AtA.noalias() += a * a.transpose();
    ++count;
  }
  if (count < 8) return false;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(AtA);
  const Eigen::Matrix<double, 9, 1> e = eig.eigenvectors().col(0);
  Eigen::Matrix3d E_raw;
  E_raw << e(0), e(1), e(2), e(3), e(4), e(5), e(6), e(7), e(8);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(E_raw, Eigen::ComputeFullU | Eigen::ComputeFullV);
  *E = svd.matrixU() * Eigen::Vector3d(1.0, 1.0, 0.0).asDiagonal() * svd.matrixV().transpose();
  return true;
}

}  // namespace

core::Status RelativePoseRansacOptions::Validate() const {
  if (!(threshold_px > 0.0 && threshold_px < 1e3)) {
    return core::InvalidArgument(
        "RelativePoseRansacOptions.threshold_px: expected in (0, 1000) px, "
        "got " +
        core::FormatDouble(threshold_px));
  }
  if (!(confidence > 0.0 && confidence < 1.0)) {
    return core::InvalidArgument("RelativePoseRansacOptions.confidence: expected in (0, 1), got " +
                                 core::FormatDouble(confidence));
  }
  if (!(min_translation_support >= 0.0 && min_translation_support <= 1.0)) {
    return core::InvalidArgument(
        "RelativePoseRansacOptions.min_translation_support: expected a fraction in [0, 1], got " +
        core::FormatDouble(min_translation_support));
  }
  if (max_iterations < 1) {
    return core::InvalidArgument("RelativePoseRansacOptions.max_iterations: expected >= 1, got " +
                                 std::to_string(max_iterations));
  }
  return core::Status::Ok();
}

RelativePoseRansacResult TwoPointRansac(const std::vector<Eigen::Vector3d>& bearings_C0,
                                        const std::vector<Eigen::Vector3d>& bearings_C1,
                                        const Eigen::Matrix3d& R_C1_C0, double focal_px,
                                        const RelativePoseRansacOptions& options) {
  LONGMAP_CHECK(bearings_C0.size() == bearings_C1.size(), "one C1 bearing per C0 bearing");
  LONGMAP_CHECK(options.Validate().ok(), options.Validate().ToString());
  LONGMAP_CHECK(focal_px > 0.0, "focal length must be positive");
  const size_t n = bearings_C0.size();
  RelativePoseRansacResult result;
  int num_valid = 0;
  const std::vector<uint8_t> valid = ValidMask(bearings_C0, bearings_C1, &num_valid);
  if (num_valid < 3) {
    result.inliers = valid;
    result.num_inliers = num_valid;
    return result;
  }
  const double max_sine = std::sin(std::min(options.threshold_px / focal_px, std::numbers::pi / 2));

  std::vector<Eigen::Vector3d> u(n), m(n);
  std::vector<int> valid_index;
  valid_index.reserve(n);
  for (size_t k = 0; k < n; ++k) {
    if (!valid[k]) continue;
    u[k] = R_C1_C0 * bearings_C0[k];
    m[k] = u[k].cross(bearings_C1[k]);
    valid_index.push_back(static_cast<int>(k));
  }

  std::vector<uint8_t> rotation_inliers, inliers, best_inliers;
  const int rotation_count =
      Classify(Eigen::Vector3d::Zero(), u, bearings_C1, valid, max_sine, &rotation_inliers);
  Eigen::Vector3d best_t = Eigen::Vector3d::Zero();
  int best_count = 0;
  int required = options.max_iterations;

  core::Random random(options.seed);
  int iteration = 0;
  for (; iteration < std::min(required, options.max_iterations); ++iteration) {
    const int a = random.UniformInt(0, num_valid - 1);
    int b = random.UniformInt(0, num_valid - 1);
    if (b == a) b = (a + 1) % num_valid;
    const int i = valid_index[a], j = valid_index[b];
    Eigen::Vector3d t = m[i].cross(m[j]);
    const double t_norm = t.norm();
    // Both constraints (nearly) parallel, or a rotation-only pair: no translation from them.
    if (t_norm < 1e-12 * std::max(1e-300, m[i].norm() * m[j].norm()) || t_norm == 0.0) continue;
    t /= t_norm;
    const int count = Classify(t, u, bearings_C1, valid, max_sine, &inliers);
    if (count > best_count) {
      best_count = count;
      best_t = t;
      best_inliers.swap(inliers);
      required = RequiredIterations(static_cast<double>(best_count) / num_valid, 2,
                                    options.confidence, options.max_iterations);
    }
  }

  if (best_count > 0) {
    // t minimizing sum_k (t . m_k)^2 over the inliers, |t| = 1.
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    for (size_t k = 0; k < n; ++k) {
      if (best_inliers[k]) M += m[k] * m[k].transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M);
    const Eigen::Vector3d t_refined = eig.eigenvectors().col(0);
    const int count = Classify(t_refined, u, bearings_C1, valid, max_sine, &inliers);
    if (count >= best_count) {
      best_count = count;
      best_t = t_refined;
      best_inliers.swap(inliers);
    }
  }

  constexpr int kMinTranslationSupport = 8;
  const int support =
      std::max(kMinTranslationSupport,
               static_cast<int>(std::ceil(options.min_translation_support * num_valid)));
  if (best_count < rotation_count + support) {
    best_t.setZero();
    best_count = rotation_count;
    best_inliers.swap(rotation_inliers);
  }
  result.estimated = true;
  result.inliers = std::move(best_inliers);
  result.num_inliers = best_count;
  result.iterations = iteration;
  result.pure_rotation = best_t.squaredNorm() == 0.0;
  result.t_dir_C1 = best_t;
  return result;
}

core::Expected<RelativePoseRansacResult> FivePointRansac(
    const std::vector<Eigen::Vector3d>& bearings_C0,
    const std::vector<Eigen::Vector3d>& bearings_C1, double focal_px,
    const RelativePoseRansacOptions& options) {
  LONGMAP_CHECK(bearings_C0.size() == bearings_C1.size(), "one C1 bearing per C0 bearing");
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  LONGMAP_CHECK(focal_px > 0.0, "focal length must be positive");
  constexpr double kMinZ = 0.1;  // cos(84 deg)
  const size_t n = bearings_C0.size();
  RelativePoseRansacResult result;
  int num_valid = 0;
  const std::vector<uint8_t> valid = ValidMask(bearings_C0, bearings_C1, &num_valid);

  std::vector<cv::Point2d> x0, x1;
  x0.reserve(n);
  x1.reserve(n);
  for (size_t k = 0; k < n; ++k) {
    if (!valid[k] || bearings_C0[k].z() <= kMinZ || bearings_C1[k].z() <= kMinZ) continue;
    x0.emplace_back(bearings_C0[k].x() / bearings_C0[k].z(),
                    bearings_C0[k].y() / bearings_C0[k].z());
    x1.emplace_back(bearings_C1[k].x() / bearings_C1[k].z(),
                    bearings_C1[k].y() / bearings_C1[k].z());
  }
  if (x0.size() < 6) {
    result.inliers = valid;
    result.num_inliers = num_valid;
    return result;
  }
  const double threshold_rad = std::min(options.threshold_px / focal_px, std::numbers::pi / 2);
  cv::Mat E;
  try {
    E = cv::findEssentialMat(x0, x1, cv::Mat::eye(3, 3, CV_64F), cv::RANSAC, options.confidence,
                             threshold_rad, options.max_iterations);
  } catch (const cv::Exception& e) {
    return core::InvalidArgument(std::string("FivePointRansac: OpenCV failed: ") + e.what());
  }
  if (E.rows < 3 || E.cols != 3) {  // no model (degenerate input): reject nothing
    result.inliers = valid;
    result.num_inliers = num_valid;
    return result;
  }
  Eigen::Matrix3d E_eigen;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) E_eigen(r, c) = E.at<double>(r, c);  // first solution
  }
  const double max_sine = std::sin(threshold_rad);
  result.num_inliers =
      ClassifyEssential(E_eigen, bearings_C0, bearings_C1, valid, max_sine, &result.inliers);
  for (int round = 0; round < 2; ++round) {
    Eigen::Matrix3d E_refined;
    std::vector<uint8_t> inliers;
    if (!RefineEssential(bearings_C0, bearings_C1, result.inliers, &E_refined)) break;
    const int count =
        ClassifyEssential(E_refined, bearings_C0, bearings_C1, valid, max_sine, &inliers);
    if (count < result.num_inliers) break;
    E_eigen = E_refined;
    result.num_inliers = count;
    result.inliers.swap(inliers);
  }
  // E = [t]x R: t spans the left null space of E.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(E_eigen, Eigen::ComputeFullU);
  result.t_dir_C1 = svd.matrixU().col(2);
  result.estimated = true;
  return result;
}

}  // namespace longmap::features

#include "shared/sensors/rig.h"

#include <cmath>

#include "shared/core/text.h"

namespace longmap::sensors {
namespace {

// How far |q|, R^T R and det R may be from 1, I and 1. SE3 normalizes its quaternion, so anything
// above rounding is a zero or non-finite quaternion (a zero one still yields R = I in Eigen's
// toRotationMatrix, hence the norm test).
constexpr double kRotationTolerance = 1e-9;

std::string VectorText(const Eigen::Vector3d& v) {
  return "(" + core::FormatDouble(v.x()) + ", " + core::FormatDouble(v.y()) + ", " +
         core::FormatDouble(v.z()) + ")";
}

core::Status CheckExtrinsics(const std::string& context, const core::SE3& T_I_C) {
  if (!T_I_C.t().allFinite()) {
    return core::InvalidArgument(context + "T_I_C translation " + VectorText(T_I_C.t()) +
                                 " is not finite");
  }
  const Eigen::Matrix3d R = T_I_C.R();
  const double orthogonality_error = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  const double det = R.determinant();
  if (!R.allFinite() || !(std::abs(T_I_C.q().norm() - 1.0) <= kRotationTolerance) ||
      !(orthogonality_error <= kRotationTolerance) ||
      !(std::abs(det - 1.0) <= kRotationTolerance)) {
    const Eigen::Quaterniond& q = T_I_C.q();
    return core::InvalidArgument(
        context + "T_I_C rotation (quaternion w x y z = " + core::FormatDouble(q.w()) + " " +
        core::FormatDouble(q.x()) + " " + core::FormatDouble(q.y()) + " " +
        core::FormatDouble(q.z()) + ") is not a proper rotation");
  }
  return core::Status::Ok();
}

}  // namespace

core::Status Rig::Validate() const {
  if (label.empty()) return core::InvalidArgument("rig: label is empty");
  const std::string context = "rig '" + label + "': ";
  if (cameras.empty()) return core::InvalidArgument(context + "no cameras: expected at least one");
  for (size_t i = 0; i < cameras.size(); ++i) {
    const RigCamera& cam = cameras[i];
    if (cam.label.empty()) {
      return core::InvalidArgument(context + "camera " + std::to_string(i) + ": label is empty");
    }
    for (size_t j = 0; j < i; ++j) {
      if (cameras[j].label == cam.label) {
        return core::InvalidArgument(context + "camera " + std::to_string(i) + ": label '" +
                                     cam.label + "' is already used by camera " +
                                     std::to_string(j));
      }
    }
    const std::string cam_context = context + "camera '" + cam.label + "': ";
    if (!(std::isfinite(cam.rate_hz) && cam.rate_hz > 0.0)) {
      return core::InvalidArgument(cam_context + "rate_hz = " + core::FormatDouble(cam.rate_hz) +
                                   ": expected a finite number > 0");
    }
    LONGMAP_RETURN_IF_ERROR(CheckExtrinsics(cam_context, cam.T_I_C));
  }
  const core::Status imu_status = imu.Validate();
  if (!imu_status.ok()) return imu_status.WithContext("rig '" + label + "'");
  return core::Status::Ok();
}

int Rig::CameraIndex(const std::string& camera_label) const {
  for (size_t i = 0; i < cameras.size(); ++i) {
    if (cameras[i].label == camera_label) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace longmap::sensors

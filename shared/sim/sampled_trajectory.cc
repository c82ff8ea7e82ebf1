#include "shared/sim/sampled_trajectory.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "shared/core/so3.h"

namespace longmap::sim {
namespace {

core::Status CheckSamples(const io::Trajectory& trajectory) {
  if (trajectory.poses.size() < 2)
    return core::InvalidArgument("the trajectory needs at least 2 poses");
  for (size_t k = 1; k < trajectory.poses.size(); ++k) {
    if (trajectory.poses[k].t_ns <= trajectory.poses[k - 1].t_ns) {
      return core::InvalidArgument("trajectory timestamps must increase (pose " +
                                   std::to_string(k) + ")");
    }
  }
  return core::Status::Ok();
}

}  // namespace

core::Expected<InterpolatedTrajectory> InterpolatedTrajectory::Create(
    const io::Trajectory& trajectory) {
  LONGMAP_RETURN_IF_ERROR(CheckSamples(trajectory));
  InterpolatedTrajectory t;
  const core::TimeNs t0 = trajectory.poses.front().t_ns;
  for (const io::StampedPose& p : trajectory.poses) {
    t.t_s_.push_back(core::NsToSeconds(p.t_ns - t0));
    t.poses_.push_back(p.T_W_B);
  }
  return t;
}

double InterpolatedTrajectory::duration_s() const { return t_s_.back(); }

TrajectoryState InterpolatedTrajectory::Evaluate(double t_s) const {
  TrajectoryState s;
  const double t = std::clamp(t_s, 0.0, t_s_.back());
  const size_t k =
      static_cast<size_t>(std::upper_bound(t_s_.begin(), t_s_.end(), t) - t_s_.begin());
  const size_t i = std::clamp<size_t>(k, 1, t_s_.size() - 1);
  const double alpha = (t - t_s_[i - 1]) / (t_s_[i] - t_s_[i - 1]);
  s.T_W_I = core::Interpolate(poses_[i - 1], poses_[i], alpha);
  return s;
}

core::Expected<PoseSplineTrajectory> PoseSplineTrajectory::Create(const io::Trajectory& trajectory,
                                                                  double knot_s) {
  LONGMAP_RETURN_IF_ERROR(CheckSamples(trajectory));
  if (!(knot_s > 0.0)) return core::InvalidArgument("spline knot spacing must be > 0");
  LONGMAP_ASSIGN_OR_RETURN(const InterpolatedTrajectory samples,
                           InterpolatedTrajectory::Create(trajectory));
  PoseSplineTrajectory s;
  s.knot_s_ = knot_s;
  s.duration_s_ = samples.duration_s();
  // Control pose k sits at time (k - 1) * knot_s: the curve at knot u = i is close to control
  // point i + 1, so one control point before t = 0 and two after the end cover [0, duration].
  const int n = static_cast<int>(std::ceil(s.duration_s_ / knot_s)) + 3;
  for (int k = 0; k < n; ++k) {
    const core::SE3 T = samples.Evaluate((k - 1) * knot_s).T_W_I;
    s.p_.push_back(T.t());
    Eigen::Quaterniond q = T.q();
    // Keep consecutive quaternions in one hemisphere so Log takes the short way.
    if (!s.q_.empty() && s.q_.back().dot(q) < 0.0) q.coeffs() = -q.coeffs();
    s.q_.push_back(q);
  }
  for (int k = 0; k + 1 < n; ++k)
    s.omega_.push_back(core::LogSO3(s.q_[k].conjugate() * s.q_[k + 1]));
  return s;
}

TrajectoryState PoseSplineTrajectory::Evaluate(double t_s) const {
  const double u_max = static_cast<double>(p_.size()) - 3.0 - 1e-9;
  const double u = std::clamp(t_s / knot_s_, 0.0, u_max);
  const auto i = static_cast<size_t>(u);
  const double s = u - static_cast<double>(i), s2 = s * s, s3 = s2 * s, m = 1.0 - s;
  // Position: the uniform cubic basis (walk_trajectory.cc) and its derivatives, per knot.
  const double b[4] = {m * m * m / 6.0, (3.0 * s3 - 6.0 * s2 + 4.0) / 6.0,
                       (-3.0 * s3 + 3.0 * s2 + 3.0 * s + 1.0) / 6.0, s3 / 6.0};
  const double db[4] = {-0.5 * m * m, 0.5 * (3.0 * s2 - 4.0 * s), 0.5 * (-3.0 * s2 + 2.0 * s + 1.0),
                        0.5 * s2};
  const double ddb[4] = {m, 3.0 * s - 2.0, -3.0 * s + 1.0, s};
  TrajectoryState state;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int k = 0; k < 4; ++k) {
    p += b[k] * p_[i + static_cast<size_t>(k)];
    state.v_W += db[k] / knot_s_ * p_[i + static_cast<size_t>(k)];
    state.a_W += ddb[k] / (knot_s_ * knot_s_) * p_[i + static_cast<size_t>(k)];
  }
  // Rotation: cumulative basis.
  const double l[3] = {(5.0 + 3.0 * s - 3.0 * s2 + s3) / 6.0,
                       (1.0 + 3.0 * s + 3.0 * s2 - 2.0 * s3) / 6.0, s3 / 6.0};
  const double dl[3] = {(3.0 - 6.0 * s + 3.0 * s2) / 6.0, (3.0 + 6.0 * s - 6.0 * s2) / 6.0,
                        0.5 * s2};
  Eigen::Quaterniond q = q_[i];
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d& omega = omega_[i + static_cast<size_t>(j)];
    const Eigen::Quaterniond A = core::ExpSO3(l[j] * omega);
    q = q * A;
    w = A.conjugate() * w + dl[j] * omega;
  }
  state.T_W_I = core::SE3(q, p);
  state.omega_I = w / knot_s_;
  return state;
}

}  // namespace longmap::sim

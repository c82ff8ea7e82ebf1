#pragma once

// The map-from-mission transform T_G_M that turns VIO poses into map poses:
//     T_G_I(t) = T_G_M * T_M_I(t).
// VIO drifts slowly, so T_G_M is a nearly constant state, estimated from the localization
// results: each result at time t gives a candidate Z = T_G_I(t) * T_M_I(t)^-1, with the VIO pose
// of the same frame. An error-state Kalman filter on SE(3) fuses them:
//   state     T_G_M, covariance P of delta in T_G_M_true = T_G_M * Exp(delta), delta = [rho; phi]
//   predict   P += Q * dt, Q = diag(sigma_p^2, sigma_r^2) per second (VIO drift as a random walk)
//   measure   Z = T_G_I * Exp(xi) * T_I_M, xi ~ N(0, Sigma_I)  =>  Z = T_G_I T_I_M Exp(Ad(T_M_I)
//   xi),
//             so R = Ad(T_M_I) * Sigma_I * Ad(T_M_I)^T (Sigma_I floored: RANSAC ignores map error)
//   innovate  r = Log(T_G_M^-1 * Z), S = P + R
//   update    K = P S^-1, T_G_M <- T_G_M * Exp(K r), P <- (I - K) P
// A result goes in only past every gate (the paper's and the issue's: inliers, gravity,
// consistency):
//   - inliers >= min_inliers;
//   - gravity: the map and the mission are both gravity aligned, so T_G_M must be a pure yaw;
//     the tilt of R_G_M * z from z must stay under max_tilt_deg;
//   - consistency: |r| under hard jump limits and r^T S^-1 r <= gate_chi2.
// Before the first estimate, bootstrap_results consecutive candidates must agree with each other;
// after it, max_consecutive_rejections rejected candidates that agree with each other replace it
// (the estimate, not they, was wrong: a VIO reset or a wrong bootstrap).
//
// Single-threaded (the output thread owns it); time comes in with each call.

#include <cstdint>
#include <optional>
#include <vector>

#include "daemon/daemon_options.h"
#include "shared/core/se3.h"
#include "shared/core/time.h"

namespace longmap::daemon {

enum class FusionDecision : uint8_t {
  kAccepted,          // fused into the estimate
  kBootstrapped,      // started (or restarted) the estimate
  kPendingBootstrap,  // kept as a bootstrap candidate
  kRejectedInliers,
  kRejectedTilt,
  kRejectedJump,  // beyond the hard translation/rotation limits
  kRejectedGate,  // beyond the Mahalanobis gate
};
const char* FusionDecisionName(FusionDecision decision);
inline bool IsRejection(FusionDecision d) {
  return d == FusionDecision::kRejectedInliers || d == FusionDecision::kRejectedTilt ||
         d == FusionDecision::kRejectedJump || d == FusionDecision::kRejectedGate;
}

struct LocalizationMeasurement {
  core::TimeNs t_ns = 0;                                 // the queried frame
  core::SE3 T_G_I;                                       // the localization result
  core::SE3 T_M_I;                                       // VIO at the same frame
  core::Matrix6d covariance_I = core::Matrix6d::Zero();  // of xi in T_G_I * Exp(xi); may be 0
  int num_inliers = 0;
};

enum class LocalizationState : uint8_t { kNotLocalized, kLocalized, kStale };
const char* LocalizationStateName(LocalizationState state);

struct FusionCounters {
  uint64_t results = 0;
  uint64_t accepted = 0;
  uint64_t bootstraps = 0;  // first estimate and every replacement
  uint64_t rejected_inliers = 0;
  uint64_t rejected_tilt = 0;
  uint64_t rejected_jump = 0;
  uint64_t rejected_gate = 0;
};

class TGmFusion {
 public:
  // Options must be valid (LONGMAP_CHECK).
  explicit TGmFusion(const FusionOptions& options);

  FusionDecision Add(const LocalizationMeasurement& measurement);

  bool has_estimate() const { return has_estimate_; }
  // The estimate; after Reset() the last one, until a new one is bootstrapped (identity before
  // any).
  const core::SE3& T_G_M() const { return T_G_M_; }
  const core::Matrix6d& covariance() const { return P_; }
  // kLocalized while the last accepted result is at most localized_timeout_s older than now.
  LocalizationState State(core::TimeNs now_ns) const;
  // Time since the last accepted result (s); infinity without an estimate.
  double AgeS(core::TimeNs now_ns) const;
  const FusionCounters& counters() const { return counters_; }
  // Starts over (e.g. after a map reload, which may live in another G): the next results must
  // bootstrap again. T_G_M() keeps the last estimate meanwhile.
  void Reset();

 private:
  struct Candidate {
    core::TimeNs t_ns;
    core::SE3 Z;
    core::Matrix6d R;
  };

  core::Matrix6d MeasurementCovariance(const LocalizationMeasurement& m) const;
  bool Agree(const core::SE3& a, const core::SE3& b) const;
  // Candidates all agree pairwise with the newest one: start from the newest.
  FusionDecision Bootstrap(std::vector<Candidate>* candidates, size_t needed);

  FusionOptions options_;
  bool has_estimate_ = false;
  core::SE3 T_G_M_;
  core::Matrix6d P_ = core::Matrix6d::Zero();
  core::TimeNs last_update_ns_ = 0;  // time of the state (the last predict)
  core::TimeNs last_accepted_ns_ = 0;
  std::vector<Candidate> bootstrap_;  // before the first estimate
  std::vector<Candidate> rejected_;   // consecutive rejections since the last acceptance
  FusionCounters counters_;
};

// Angle (rad) between R * z and z: how far a rotation tilts the gravity axis.
double TiltRad(const Eigen::Quaterniond& q);

}  // namespace longmap::daemon

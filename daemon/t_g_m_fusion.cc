#include "daemon/t_g_m_fusion.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "shared/core/check.h"

namespace longmap::daemon {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

}  // namespace

const char* FusionDecisionName(FusionDecision d) {
  switch (d) {
    case FusionDecision::kAccepted:
      return "accepted";
    case FusionDecision::kBootstrapped:
      return "bootstrapped";
    case FusionDecision::kPendingBootstrap:
      return "pending_bootstrap";
    case FusionDecision::kRejectedInliers:
      return "rejected_inliers";
    case FusionDecision::kRejectedTilt:
      return "rejected_tilt";
    case FusionDecision::kRejectedJump:
      return "rejected_jump";
    case FusionDecision::kRejectedGate:
      return "rejected_gate";
  }
  return "unknown";
}

const char* LocalizationStateName(LocalizationState s) {
  switch (s) {
    case LocalizationState::kNotLocalized:
      return "not_localized";
    case LocalizationState::kLocalized:
      return "localized";
    case LocalizationState::kStale:
      return "stale";
  }
  return "unknown";
}

double TiltRad(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  return std::acos(std::clamp((q * z).dot(z), -1.0, 1.0));
}

TGmFusion::TGmFusion(const FusionOptions& options) : options_(options) {
  LONGMAP_CHECK(options.Validate().ok(), "invalid FusionOptions: " + options.Validate().ToString());
}

void TGmFusion::Reset() {
  has_estimate_ = false;
  P_.setZero();
  bootstrap_.clear();
  rejected_.clear();
}

LocalizationState TGmFusion::State(core::TimeNs now_ns) const {
  if (!has_estimate_) return LocalizationState::kNotLocalized;
  return AgeS(now_ns) <= options_.localized_timeout_s ? LocalizationState::kLocalized
                                                      : LocalizationState::kStale;
}

double TGmFusion::AgeS(core::TimeNs now_ns) const {
  if (!has_estimate_) return std::numeric_limits<double>::infinity();
  return std::max(0.0, core::NsToSeconds(now_ns - last_accepted_ns_));
}

core::Matrix6d TGmFusion::MeasurementCovariance(const LocalizationMeasurement& m) const {
  // Floor the result's own covariance: a RANSAC covariance reflects pixel noise only, not the
  // map's error, and would make the filter overconfident after a few results.
  core::Matrix6d sigma_I = m.covariance_I;
  if (!sigma_I.allFinite()) sigma_I.setZero();
  const double p2 = options_.min_position_sigma_m * options_.min_position_sigma_m;
  const double r_rad = options_.min_rotation_sigma_deg * kDegToRad;
  for (int i = 0; i < 3; ++i) {
    sigma_I(i, i) = std::max(sigma_I(i, i), p2);
    sigma_I(i + 3, i + 3) = std::max(sigma_I(i + 3, i + 3), r_rad * r_rad);
  }
  // Z = T_G_I Exp(xi) T_I_M = (T_G_I T_I_M) Exp(Ad(T_M_I) xi).
  const core::Matrix6d Ad = m.T_M_I.Adjoint();
  const core::Matrix6d R = Ad * sigma_I * Ad.transpose();
  return 0.5 * (R + R.transpose());
}

bool TGmFusion::Agree(const core::SE3& a, const core::SE3& b) const {
  return core::TranslationDistance(a, b) <= options_.bootstrap_agreement_m &&
         core::RotationDistance(a, b) <= options_.bootstrap_agreement_deg * kDegToRad;
}

FusionDecision TGmFusion::Bootstrap(std::vector<Candidate>* candidates, size_t needed) {
  const Candidate& newest = candidates->back();
  std::vector<Candidate> agreeing;
  for (const Candidate& c : *candidates) {
    if (Agree(c.Z, newest.Z)) agreeing.push_back(c);
  }
  *candidates = std::move(agreeing);
  if (candidates->size() < needed) return FusionDecision::kPendingBootstrap;
  const Candidate chosen = candidates->back();
  T_G_M_ = chosen.Z;
  P_ = chosen.R;
  has_estimate_ = true;
  last_update_ns_ = chosen.t_ns;
  last_accepted_ns_ = chosen.t_ns;
  bootstrap_.clear();
  rejected_.clear();
  ++counters_.bootstraps;
  return FusionDecision::kBootstrapped;
}

FusionDecision TGmFusion::Add(const LocalizationMeasurement& m) {
  ++counters_.results;
  if (m.num_inliers < options_.min_inliers) {
    ++counters_.rejected_inliers;
    return FusionDecision::kRejectedInliers;
  }
  const core::SE3 Z = m.T_G_I * m.T_M_I.Inverse();
  if (TiltRad(Z.q()) > options_.max_tilt_deg * kDegToRad) {
    ++counters_.rejected_tilt;
    return FusionDecision::kRejectedTilt;
  }
  const Candidate candidate{m.t_ns, Z, MeasurementCovariance(m)};

  if (!has_estimate_) {
    bootstrap_.push_back(candidate);
    return Bootstrap(&bootstrap_, static_cast<size_t>(options_.bootstrap_results));
  }

  // Predict: T_G_M is constant up to the VIO drift, a random walk.
  const double dt_s = std::max(0.0, core::NsToSeconds(m.t_ns - last_update_ns_));
  core::Matrix6d P = P_;
  const double qp = options_.drift_position_sigma_m_per_sqrt_s;
  const double qr = options_.drift_rotation_sigma_deg_per_sqrt_s * kDegToRad;
  P.diagonal().head<3>().array() += qp * qp * dt_s;
  P.diagonal().tail<3>().array() += qr * qr * dt_s;

  // Consistency with the estimate, first as the pose it predicts for this very frame (what a
  // user of the pose stream would see jump), then statistically.
  const core::SE3 T_G_I_predicted = T_G_M_ * m.T_M_I;
  const bool jump =
      core::TranslationDistance(T_G_I_predicted, m.T_G_I) > options_.max_translation_jump_m ||
      core::RotationDistance(T_G_I_predicted, m.T_G_I) > options_.max_rotation_jump_deg * kDegToRad;
  const core::Vector6d r = (T_G_M_.Inverse() * Z).Log();
  const core::Matrix6d S = P + candidate.R;
  const Eigen::LDLT<core::Matrix6d> S_ldlt(S);
  const double chi2 = r.dot(S_ldlt.solve(r));
  const bool gated = !std::isfinite(chi2) || chi2 > options_.gate_chi2;

  if (jump || gated) {
    FusionDecision decision;
    if (jump) {
      ++counters_.rejected_jump;
      decision = FusionDecision::kRejectedJump;
    } else {
      ++counters_.rejected_gate;
      decision = FusionDecision::kRejectedGate;
    }
    // Consistent evidence against the estimate replaces it.
    rejected_.push_back(candidate);
    if (Bootstrap(&rejected_, static_cast<size_t>(options_.max_consecutive_rejections)) ==
        FusionDecision::kBootstrapped) {
      return FusionDecision::kBootstrapped;
    }
    return decision;
  }

  // Update.
  const core::Matrix6d K = S_ldlt.solve(P.transpose()).transpose();  // P S^-1 (S symmetric)
  T_G_M_ = T_G_M_ * core::SE3::Exp(K * r);
  P_ = (core::Matrix6d::Identity() - K) * P;
  P_ = 0.5 * (P_ + P_.transpose());
  last_update_ns_ = std::max(last_update_ns_, m.t_ns);
  last_accepted_ns_ = std::max(last_accepted_ns_, m.t_ns);
  rejected_.clear();
  ++counters_.accepted;
  return FusionDecision::kAccepted;
}

}  // namespace longmap::daemon

#include "shared/vio/state_covariance.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "shared/core/check.h"
#include "shared/vio/imu_factor.h"
#include "shared/vio/window_observations.h"

namespace longmap::vio {
namespace {

// The Marginalizer's threshold for the covariance: eigenvalues of H* below this fraction of the
// largest are taken as no information. The window's own 1e-8 drops the position and yaw of a
// run whose position sigma passed ~0.3 m (rotation information ~1e9 against 1 / sigma^2), which
// would leave no covariance at all after ~15 s; 1e-12 stays well above the round-off of a
// ~150-dimensional elimination (~n eps = 3e-14) and holds position sigmas up to ~30 m.
constexpr double kMinRelativeEigenvalue = 1e-12;

}  // namespace

void StackedReprojection::Reset() {
  factors_.clear();
  losses_.clear();
  set_num_residuals(0);
  if (parameter_block_sizes().empty()) *mutable_parameter_block_sizes() = {7, 7, 1};
}

void StackedReprojection::Add(const ReprojectionFactor* factor, const ceres::LossFunction* loss) {
  factors_.push_back(factor);
  losses_.push_back(loss);
  set_num_residuals(2 * static_cast<int>(factors_.size()));
}

bool StackedReprojection::Evaluate(double const* const* parameters, double* residuals,
                                   double** jacobians) const {
  constexpr std::array<int, 3> kSizes = {7, 7, 1};
  for (size_t k = 0; k < factors_.size(); ++k) {
    double* r = residuals + 2 * k;
    // Row-major blocks: the rows of observation k start 2 k rows in.
    std::array<double*, 3> J{};
    for (int i = 0; i < 3; ++i) {
      J[i] = jacobians != nullptr && jacobians[i] != nullptr ? jacobians[i] + 2 * k * kSizes[i]
                                                             : nullptr;
    }
    if (!factors_[k]->Evaluate(parameters, r, jacobians != nullptr ? J.data() : nullptr)) {
      return false;
    }
    if (losses_[k] == nullptr) continue;
    // As Ceres and the Marginalizer weight a robust term whose rho'' <= 0 (Huber).
    double rho[3];
    losses_[k]->Evaluate(r[0] * r[0] + r[1] * r[1], rho);
    const double scale = std::sqrt(std::max(rho[1], 0.0));
    r[0] *= scale;
    r[1] *= scale;
    for (int i = 0; i < 3; ++i) {
      if (J[i] == nullptr) continue;
      for (int e = 0; e < 2 * kSizes[i]; ++e) J[i][e] *= scale;
    }
  }
  return true;
}

std::optional<Eigen::MatrixXd> MarginalCovariance(const Marginalizer& marginalizer,
                                                  const std::vector<double*>& to_marginalize,
                                                  const std::vector<StateBlock>& keep) {
  const std::unique_ptr<LinearPrior> prior = marginalizer.Marginalize(to_marginalize);
  if (prior == nullptr) return std::nullopt;
  // The prior orders its blocks as the terms first named them; map them to keep's order.
  std::map<const double*, int> prior_offset;
  int n = 0;
  for (const StateBlock& b : prior->blocks()) {
    prior_offset[b.data] = n;
    n += b.tangent_size();
  }
  int n_keep = 0;
  for (const StateBlock& b : keep) n_keep += b.tangent_size();
  // The Marginalizer drops the directions of H* without information (its eigenvalue threshold):
  // fewer rows than columns means some kept direction has no finite variance.
  if (n != n_keep || prior->sqrt_information().rows() < n) return std::nullopt;
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);  // permutation: prior order -> keep order
  int row = 0;
  for (const StateBlock& b : keep) {
    const auto it = prior_offset.find(b.data);
    if (it == prior_offset.end()) return std::nullopt;
    P.block(row, it->second, b.tangent_size(), b.tangent_size()).setIdentity();
    row += b.tangent_size();
  }
  const Eigen::MatrixXd H = P * prior->Hessian() * P.transpose();
  const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (H + H.transpose()));
  if (llt.info() != Eigen::Success) return std::nullopt;
  Eigen::MatrixXd covariance = llt.solve(Eigen::MatrixXd::Identity(n, n));
  return Eigen::MatrixXd(0.5 * (covariance + covariance.transpose()));
}

Matrix15d PropagateStateCovariance(const Matrix15d& P_i, const ImuPreintegration& preintegration,
                                   const NavState& i, const NavState& j,
                                   const Eigen::Vector3d& g_M) {
  Matrix15d J_i, J_j;
  preintegration.Residual(i, j, g_M, &J_i, &J_j);
  const Matrix15d information = preintegration.Information();
  const Matrix15d noise = Eigen::LLT<Matrix15d>(0.5 * (information + information.transpose()))
                              .solve(Matrix15d::Identity());
  // J_j is block triangular with Jr^-1(r_R) and R_i^T on its diagonal: always invertible.
  const Matrix15d J_j_inv = J_j.inverse();
  const Matrix15d P_j = J_j_inv * (J_i * P_i * J_i.transpose() + noise) * J_j_inv.transpose();
  return 0.5 * (P_j + P_j.transpose());
}

StateCovarianceTracker::StateCovarianceTracker(const sensors::Rig& rig,
                                               const WindowOptimizerOptions& options)
    : rig_(rig), options_(options), losses_(options.huber_px) {
  options_.marginalization.min_eigenvalue = kMinRelativeEigenvalue;
}

std::optional<Matrix15d> StateCovarianceTracker::OnKeyframe(WindowState* state) {
  keyframe_covariance_.reset();
  if (state->frames.empty()) return std::nullopt;
  WindowFrame* newest = state->frames.back().get();
  const Eigen::Vector3d g_M(0.0, 0.0, -rig_.imu.gravity_mps2);

  Marginalizer marginalizer(options_.marginalization);
  std::vector<double*> to_marginalize;
  if (state->prior) marginalizer.AddTerm(state->prior.get(), nullptr, state->prior->blocks());
  std::vector<std::unique_ptr<ImuFactor>> imu_factors;  // a handful; owned for the call
  for (size_t k = 0; k < state->frames.size(); ++k) {
    WindowFrame* f = state->frames[k].get();
    if (f != newest) {
      to_marginalize.push_back(f->pose.data());
      to_marginalize.push_back(f->speed_bias.data());
    }
    if (k == 0 || !f->imu.has_value()) continue;
    WindowFrame* from = state->frames[k - 1].get();
    imu_factors.push_back(std::make_unique<ImuFactor>(*f->imu, g_M));
    marginalizer.AddTerm(imu_factors.back().get(), nullptr,
                         {from->PoseStateBlock(), from->SpeedBiasStateBlock(), f->PoseStateBlock(),
                          f->SpeedBiasStateBlock()});
  }

  // The reprojection terms of the window solve (WindowOptimizer::AddVisualTerms): every
  // observation of an initialized landmark in a frame at or after its anchor, the anchor
  // camera's own excepted, that projects at the current estimate. A landmark's terms touch only
  // its rho and poses, so the Schur complement of the landmarks is the sum of one per group of
  // them: one Marginalizer per anchor keyframe (~100 landmarks over <= 66 pose dimensions) gives
  // the same information as one over all of them, whose dense H (~1000 landmarks + 165 frame
  // dimensions squared) cost 100-300 ms per keyframe.
  std::map<int64_t, Marginalizer> by_anchor;
  std::map<int64_t, std::vector<double*>> rhos_by_anchor;
  reprojection_factors_.ReleaseAll();
  same_frame_factors_.ReleaseAll();
  stacked_terms_.ReleaseAll();
  for (auto& [track, l] : state->landmarks) {
    if (!l.initialized) continue;
    WindowFrame* anchor = state->FindFrame(l.anchor_frame_id);
    LONGMAP_CHECK(anchor != nullptr, "landmark anchored outside the window");
    Marginalizer& group =
        by_anchor.try_emplace(l.anchor_frame_id, options_.marginalization).first->second;
    bool has_term = false;
    // This landmark's views from one frame, all cameras, go in as one stacked term.
    WindowFrame* stacked_frame = nullptr;
    StackedReprojection* stacked = nullptr;
    const auto flush = [&] {
      if (stacked == nullptr) return;
      group.AddTerm(stacked, nullptr,
                    {anchor->PoseStateBlock(), stacked_frame->PoseStateBlock(), l.InverseDistanceBlock()});
      stacked = nullptr;
    };
    ForEachProjectingObservation(
        rig_, state, l, /*frame_id=*/-1,
        [&](WindowFrame* f, int /*camera*/, const AnchoredObservation& obs, const Eigen::Vector2d& /*r*/) {
          const ceres::LossFunction* loss = losses_.For(obs.sigma_px);
          has_term = true;
          if (f == anchor) {
            group.AddTerm(same_frame_factors_.Acquire(obs), loss, {l.InverseDistanceBlock()});
            return;
          }
          const ReprojectionFactor* factor = reprojection_factors_.Acquire(obs);
          if (f != stacked_frame) {
            flush();
            stacked = stacked_terms_.Acquire();
            stacked_frame = f;
          }
          stacked->Add(factor, loss);
        });
    flush();
    if (has_term) rhos_by_anchor[l.anchor_frame_id].push_back(&l.inverse_distance);
  }
  // Each group's prior on its poses joins the frame-level marginalizer as one more term (a
  // group seen by its anchor's cameras alone constrains its rhos only and leaves none).
  std::vector<std::unique_ptr<LinearPrior>> landmark_priors;
  for (auto& [anchor_id, group] : by_anchor) {
    std::unique_ptr<LinearPrior> prior = group.Marginalize(rhos_by_anchor[anchor_id]);
    if (prior == nullptr) continue;
    marginalizer.AddTerm(prior.get(), nullptr, prior->blocks());
    landmark_priors.push_back(std::move(prior));
  }

  const std::optional<Eigen::MatrixXd> covariance = MarginalCovariance(
      marginalizer, to_marginalize, {newest->PoseStateBlock(), newest->SpeedBiasStateBlock()});
  if (!covariance) return std::nullopt;
  keyframe_covariance_ = Matrix15d(*covariance);
  keyframe_id_ = newest->id;
  return keyframe_covariance_;
}

std::optional<Matrix15d> StateCovarianceTracker::OnFrame(const WindowFrame& from,
                                                         const WindowFrame& frame,
                                                         const Eigen::Vector3d& g_M) const {
  if (!keyframe_covariance_ || keyframe_id_ != from.id || !frame.imu.has_value()) {
    return std::nullopt;
  }
  return PropagateStateCovariance(*keyframe_covariance_, *frame.imu, from.State(), frame.State(),
                                  g_M);
}

}  // namespace longmap::vio

#include "shared/vio/vio_types.h"

namespace longmap::vio {

const char* VioStatusName(VioStatus status) {
  switch (status) {
    case VioStatus::kInitializing:
      return "initializing";
    case VioStatus::kTracking:
      return "tracking";
    case VioStatus::kLost:
      return "lost";
  }
  return "unknown";
}

const char* FailureReasonName(FailureReason reason) {
  switch (reason) {
    case FailureReason::kNone:
      return "none";
    case FailureReason::kTooFewFeatures:
      return "too_few_features";
    case FailureReason::kImplausibleState:
      return "implausible_state";
    case FailureReason::kInconsistentImu:
      return "inconsistent_imu";
    case FailureReason::kUnusableImu:
      return "unusable_imu";
    case FailureReason::kSolverFailure:
      return "solver_failure";
  }
  return "unknown";
}

}  // namespace longmap::vio

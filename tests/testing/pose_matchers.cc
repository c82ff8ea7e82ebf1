#include "tests/testing/pose_matchers.h"

namespace longmap::testing {

::testing::AssertionResult PosesNear(const core::SE3& a, const core::SE3& b,
                                     double max_translation_m, double max_rotation_rad) {
  const double dt = core::TranslationDistance(a, b);
  const double dr = core::RotationDistance(a, b);
  if (dt <= max_translation_m && dr <= max_rotation_rad) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "poses differ by " << dt << " m (max " << max_translation_m << ") and " << dr
         << " rad (max " << max_rotation_rad << ")\na: t=" << a.t().transpose()
         << " q=" << a.q().coeffs().transpose() << "\nb: t=" << b.t().transpose()
         << " q=" << b.q().coeffs().transpose();
}

}  // namespace longmap::testing

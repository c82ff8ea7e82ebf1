#pragma once

// Pose comparisons with named tolerances for tests: EXPECT_TRUE(PosesNear(a, b, 1e-9, 1e-9)).

#include <gtest/gtest.h>

#include "shared/core/se3.h"

namespace longmap::testing {

::testing::AssertionResult PosesNear(const core::SE3& a, const core::SE3& b,
                                     double max_translation_m, double max_rotation_rad);

}  // namespace longmap::testing

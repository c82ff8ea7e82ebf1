#pragma once

// Inverse distance of a landmark along its anchor bearing from other views. With the anchor
// camera's bearing f and each other view's bearing b_k and pose T_Ck_Ca, the point d f (d the
// distance) must lie on every ray: b_k x (R_Ck_Ca d f + t_Ck_Ca) = 0, linear in d,
//   d = -sum_k (a_k . c_k) / sum_k (a_k . a_k),  a_k = b_k x R_Ck_Ca f,  c_k = b_k x t_Ck_Ca.

#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"

namespace longmap::vio {

struct TriangulationView {
  core::SE3 T_Ck_Ca;           // maps anchor-camera points into this view's camera
  Eigen::Vector3d bearing_Ck;  // unit
};

struct TriangulationOptions {
  double min_parallax_deg = 1.0;  // largest angle between the anchor ray and a view's ray
  double min_distance_m = 0.1;
  double max_distance_m = 200.0;
  double max_ray_error_deg = 0.5;  // every view's ray must pass within this of the point
};

// rho = 1 / d, or false when the views give too little parallax or an implausible point.
bool TriangulateInverseDistance(const Eigen::Vector3d& bearing_Ca,
                                const std::vector<TriangulationView>& views,
                                const TriangulationOptions& options, double* rho);

}  // namespace longmap::vio

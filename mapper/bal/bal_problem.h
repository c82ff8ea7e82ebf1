#pragma once

// "Bundle Adjustment in the Large" problems (Agarwal et al. 2010,
// grail.cs.washington.edu/projects/bal), the standard benchmark of BA solvers. The text format,
// whitespace separated:
//   <num_cameras> <num_points> <num_observations>
//   <camera index> <point index> <x> <y>            num_observations lines
//   <9 camera parameters>                            num_cameras times (BAL puts one per line)
//   <3 point coordinates>                            num_points times
// Camera parameters: Rodrigues rotation r (3), translation t (3), focal length f, radial k1, k2.
// The camera model (bal_camera_model.h) projects X to pixel = f r(p) p, p = -P / P.z,
// P = R(r) X + t, r(p) = 1 + k1 |p|^2 + k2 |p|^4; observations are in pixels relative to the
// image centre, y up.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "shared/core/status.h"

namespace longmap::bal {

inline constexpr int kCameraParameters = 9;
inline constexpr int kPointParameters = 3;

struct BalObservation {
  int camera = 0;
  int point = 0;
  Eigen::Vector2d xy_px = Eigen::Vector2d::Zero();
};

struct BalProblem {
  std::vector<BalObservation> observations;
  std::vector<std::array<double, kCameraParameters>> cameras;  // r, t, f, k1, k2
  std::vector<std::array<double, kPointParameters>> points;    // X
};

// Errors name "<path>:<line>: <field>: ..." (the field as "observation 12 x", "camera 3 f",
// "point 7 z", "header num_points"), an index out of range, a negative count, and text missing
// or left over.
core::Expected<BalProblem> ReadBalProblem(const std::string& path);
core::Expected<BalProblem> ParseBalProblem(const std::string& text, const std::string& name);

// The same layout (one parameter per line, as the BAL files), atomically, numbers in the shortest
// form that reads back to the same double.
core::Status WriteBalProblem(const BalProblem& problem, const std::string& path);
std::string FormatBalProblem(const BalProblem& problem);

}  // namespace longmap::bal

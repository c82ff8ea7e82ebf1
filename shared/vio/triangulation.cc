#include "shared/vio/triangulation.h"

#include <algorithm>
#include <cmath>

namespace longmap::vio {

bool TriangulateInverseDistance(const Eigen::Vector3d& bearing_Ca,
                                const std::vector<TriangulationView>& views,
                                const TriangulationOptions& options, double* rho) {
  if (views.empty()) return false;
  double num = 0.0, den = 0.0, max_parallax_rad = 0.0;
  for (const TriangulationView& v : views) {
    const Eigen::Vector3d Rf = v.T_Ck_Ca.q() * bearing_Ca;
    const Eigen::Vector3d a = v.bearing_Ck.cross(Rf);
    const Eigen::Vector3d c = v.bearing_Ck.cross(v.T_Ck_Ca.t());
    num += a.dot(c);
    den += a.dot(a);
    max_parallax_rad =
        std::max(max_parallax_rad, std::acos(std::clamp(Rf.dot(v.bearing_Ck), -1.0, 1.0)));
  }
  const double kDegToRad = M_PI / 180.0;
  if (max_parallax_rad < options.min_parallax_deg * kDegToRad || den <= 0.0) return false;
  const double d = -num / den;
  if (!(d >= options.min_distance_m && d <= options.max_distance_m)) return false;
  const double max_error_rad = options.max_ray_error_deg * kDegToRad;
  for (const TriangulationView& v : views) {
    const Eigen::Vector3d p = v.T_Ck_Ca * (d * bearing_Ca);
    if (p.dot(v.bearing_Ck) <= 0.0) return false;
    const double err = std::acos(std::clamp(p.normalized().dot(v.bearing_Ck), -1.0, 1.0));
    if (err > max_error_rad) return false;
  }
  *rho = 1.0 / d;
  return true;
}

}  // namespace longmap::vio

#include "mapper/synthetic/synthetic_pose_graph.h"

#include <cmath>
#include <map>
#include <random>
#include <string>
#include <utility>

#include "mapper/posegraph/se2.h"
#include "shared/core/so3.h"
#include "shared/core/text.h"

namespace longmap::synthetic {

core::Status SyntheticPoseGraphOptions::Validate() const {
  const auto positive = [](double v, const char* name) -> core::Status {
    if (v > 0.0) return core::Status::Ok();
    return core::InvalidArgument(std::string(name) + " " + core::FormatDouble(v) +
                                 ": expected > 0");
  };
  const auto fraction = [](double v, const char* name) -> core::Status {
    if (v >= 0.0 && v <= 1.0) return core::Status::Ok();
    return core::InvalidArgument(std::string(name) + " " + core::FormatDouble(v) +
                                 ": expected in [0, 1]");
  };
  if (num_vertices < 10) {
    return core::InvalidArgument("num_vertices " + std::to_string(num_vertices) +
                                 ": expected >= 10");
  }
  LONGMAP_RETURN_IF_ERROR(positive(step_m, "step_m"));
  LONGMAP_RETURN_IF_ERROR(positive(translation_sigma_m, "translation_sigma_m"));
  LONGMAP_RETURN_IF_ERROR(positive(rotation_sigma_rad, "rotation_sigma_rad"));
  LONGMAP_RETURN_IF_ERROR(positive(false_loop_translation_m, "false_loop_translation_m"));
  LONGMAP_RETURN_IF_ERROR(fraction(turn_probability, "turn_probability"));
  LONGMAP_RETURN_IF_ERROR(fraction(loop_probability, "loop_probability"));
  if (!(false_loop_fraction >= 0.0)) {
    return core::InvalidArgument("false_loop_fraction " + core::FormatDouble(false_loop_fraction) +
                                 ": expected >= 0");
  }
  if (grid_cells < 0 || (grid_cells > 0 && grid_cells < 2)) {
    return core::InvalidArgument("grid_cells " + std::to_string(grid_cells) +
                                 ": expected 0 (automatic) or >= 2");
  }
  if (vertices_per_ring < 0 || (vertices_per_ring > 0 && vertices_per_ring < 3)) {
    return core::InvalidArgument("vertices_per_ring " + std::to_string(vertices_per_ring) +
                                 ": expected 0 (automatic) or >= 3");
  }
  return core::Status::Ok();
}

namespace {

// True poses and true loop pairs of the 2D grid walk.
void GridWalk(const SyntheticPoseGraphOptions& o, std::mt19937_64* rng,
              std::vector<core::SE3>* truth, std::vector<std::pair<int, int>>* loops) {
  const int side = o.grid_cells > 0
                       ? o.grid_cells
                       : std::max(4, static_cast<int>(std::lround(std::sqrt(o.num_vertices) / 2)));
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::map<std::pair<int, int>, std::vector<int>> visits;
  int x = 0, y = 0, heading = 0;  // heading in quarter turns
  const int dx[4] = {1, 0, -1, 0}, dy[4] = {0, 1, 0, -1};
  for (int k = 0; k < o.num_vertices; ++k) {
    truth->push_back(posegraph::Pose2{{o.step_m * x, o.step_m * y}, posegraph::WrapAngle(heading * M_PI / 2)}.ToSE3());
    std::vector<int>& earlier = visits[{x, y}];
    if (!earlier.empty() && uniform(*rng) < o.loop_probability) {
      std::uniform_int_distribution<size_t> pick(0, earlier.size() - 1);
      const int j = earlier[pick(*rng)];
      if (k - j > 1) loops->emplace_back(j, k);
    }
    earlier.push_back(k);
    // Next heading: turn at random, and away from the boundary (some turn always stays inside).
    if (uniform(*rng) < o.turn_probability) heading = (heading + (uniform(*rng) < 0.5 ? 1 : 3)) % 4;
    for (int attempt = 0; attempt < 4; ++attempt) {
      const int nx = x + dx[heading], ny = y + dy[heading];
      if (nx >= 0 && ny >= 0 && nx < side && ny < side) break;
      heading = (heading + (uniform(*rng) < 0.5 ? 1 : 3)) % 4;
      if (attempt == 3) heading = (heading + 2) % 4;
    }
    x += dx[heading];
    y += dy[heading];
  }
}

// True poses and true loop pairs of the 3D sphere spiral.
void SphereSpiral(const SyntheticPoseGraphOptions& o, std::mt19937_64* rng,
                  std::vector<core::SE3>* truth, std::vector<std::pair<int, int>>* loops) {
  const int per_ring = o.vertices_per_ring > 0
                           ? o.vertices_per_ring
                           : std::max(3, static_cast<int>(std::lround(std::sqrt(o.num_vertices))));
  const double radius_m = per_ring * o.step_m / (2.0 * M_PI);  // equator spacing = step
  const int n = o.num_vertices;
  const auto position = [&](double k) -> Eigen::Vector3d {
    const double longitude = 2.0 * M_PI * k / per_ring;
    const double latitude = -M_PI / 2 + M_PI * (k + 0.5) / n;  // never exactly at a pole
    return Eigen::Vector3d(std::cos(latitude) * std::cos(longitude),
                           std::cos(latitude) * std::sin(longitude), std::sin(latitude)) *
           radius_m;
  };
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d p = position(k);
    const Eigen::Vector3d z = p.normalized();
    const Eigen::Vector3d forward = position(k + 0.01) - position(k - 0.01);
    const Eigen::Vector3d x = (forward - forward.dot(z) * z).normalized();
    Eigen::Matrix3d R;
    R << x, z.cross(x), z;
    truth->emplace_back(R, p);
  }
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int k = per_ring; k < n; ++k) {
    if (uniform(*rng) < o.loop_probability) loops->emplace_back(k - per_ring, k);
  }
}

class Noise {
 public:
  Noise(const SyntheticPoseGraphOptions& o, std::mt19937_64* rng) : o_(o), rng_(rng) {}

  // Z = T_i^-1 T_j with the tangent-space noise of the residual.
  core::SE3 Measure(const core::SE3& T_i, const core::SE3& T_j) {
    const core::SE3 T_i_j = T_i.Inverse() * T_j;
    if (o_.dimension == posegraph::GraphDimension::k2d) {
      const posegraph::Pose2 n{{Gauss(o_.translation_sigma_m), Gauss(o_.translation_sigma_m)},
                    Gauss(o_.rotation_sigma_rad)};
      return (posegraph::Pose2::FromSE3(T_i_j) * n).ToSE3();
    }
    core::Vector6d xi;
    for (int a = 0; a < 3; ++a) xi(a) = Gauss(o_.translation_sigma_m);
    for (int a = 3; a < 6; ++a) xi(a) = Gauss(o_.rotation_sigma_rad);
    return T_i_j * core::SE3::Exp(xi);
  }

  core::SE3 RandomPose() {
    std::uniform_real_distribution<double> t(-o_.false_loop_translation_m,
                                             o_.false_loop_translation_m);
    std::uniform_real_distribution<double> angle(-M_PI, M_PI);
    if (o_.dimension == posegraph::GraphDimension::k2d)
      return posegraph::Pose2{{t(*rng_), t(*rng_)}, angle(*rng_)}.ToSE3();
    const Eigen::Vector3d axis(Gauss(1.0), Gauss(1.0), Gauss(1.0));
    return core::SE3(core::ExpSO3(axis.normalized() * angle(*rng_)),
                     Eigen::Vector3d(t(*rng_), t(*rng_), t(*rng_)));
  }

  core::Matrix6d Information() const {
    const double it = 1.0 / (o_.translation_sigma_m * o_.translation_sigma_m);
    const double ir = 1.0 / (o_.rotation_sigma_rad * o_.rotation_sigma_rad);
    if (o_.dimension == posegraph::GraphDimension::k2d) {
      return posegraph::FromPlanarBlock(Eigen::Vector3d(it, it, ir).asDiagonal());
    }
    core::Vector6d d;
    d << it, it, it, ir, ir, ir;
    return d.asDiagonal();
  }

 private:
  double Gauss(double sigma) { return std::normal_distribution<double>(0.0, sigma)(*rng_); }

  const SyntheticPoseGraphOptions& o_;
  std::mt19937_64* rng_;
};

}  // namespace

core::Expected<SyntheticPoseGraph> MakeSyntheticPoseGraph(
    const SyntheticPoseGraphOptions& options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  std::mt19937_64 rng(options.seed);
  SyntheticPoseGraph out;
  out.graph.dimension = options.dimension;
  std::vector<std::pair<int, int>> loops;
  if (options.dimension == posegraph::GraphDimension::k2d) {
    GridWalk(options, &rng, &out.truth, &loops);
  } else {
    SphereSpiral(options, &rng, &out.truth, &loops);
  }
  Noise noise(options, &rng);
  const core::Matrix6d information = noise.Information();
  const auto add_edge = [&](int i, int j, const core::SE3& Z, bool is_loop, bool is_false) {
    posegraph::PoseGraphEdge e;
    e.from = i;
    e.to = j;
    e.T_from_to = Z;
    e.information = information;
    e.is_loop = is_loop;
    out.graph.edges.push_back(e);
    out.is_false_loop.push_back(is_false);
  };
  const int n = options.num_vertices;
  core::SE3 chained = out.truth[0];
  for (int k = 0; k < n; ++k) {
    if (k > 0) {
      const core::SE3 Z = noise.Measure(out.truth[k - 1], out.truth[k]);
      add_edge(k - 1, k, Z, false, false);
      chained = chained * Z;
      if (options.dimension == posegraph::GraphDimension::k2d) chained = posegraph::Pose2::FromSE3(chained).ToSE3();
    }
    posegraph::PoseGraphVertex& vertex = out.graph.vertices[k];
    vertex.T_W_V = chained;
    vertex.has_pose = true;
  }
  for (const auto& [i, j] : loops)
    add_edge(i, j, noise.Measure(out.truth[i], out.truth[j]), true, false);
  out.true_loops = loops.size();
  out.false_loops = static_cast<size_t>(
      std::lround(options.false_loop_fraction * static_cast<double>(loops.size())));
  std::uniform_int_distribution<int> vertex(0, n - 1);
  for (size_t added = 0; added < out.false_loops;) {
    int i = vertex(rng), j = vertex(rng);
    if (std::abs(i - j) < 2) continue;
    if (i > j) std::swap(i, j);
    add_edge(i, j, noise.RandomPose(), true, true);
    ++added;
  }
  return out;
}

}  // namespace longmap::synthetic

#include "mapper/posegraph/pose_graph.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include <Eigen/Eigenvalues>

#include "mapper/posegraph/se2.h"
#include "shared/core/text.h"
#include "shared/core/union_find.h"

namespace longmap::posegraph {

const char* GraphDimensionName(GraphDimension dimension) {
  return dimension == GraphDimension::k2d ? "2d" : "3d";
}

size_t PoseGraph::NumLoopEdges() const {
  return static_cast<size_t>(
      std::count_if(edges.begin(), edges.end(), [](const PoseGraphEdge& e) { return e.is_loop; }));
}

const core::SE3& PoseGraph::Pose(int64_t id) const {
  const auto it = vertices.find(id);
  LONGMAP_CHECK(it != vertices.end(), "no vertex " + std::to_string(id));
  return it->second.T_W_V;
}

namespace {

std::string EdgeName(size_t index, const PoseGraphEdge& e) {
  return "edge " + std::to_string(index) + " (" + std::to_string(e.from) + " -> " +
         std::to_string(e.to) + ")";
}

// Planar: no z translation and a rotation about z only, to 1e-9.
bool IsPlanar(const core::SE3& T) {
  constexpr double kTolerance = 1e-9;
  const Eigen::Matrix3d R = T.R();
  return std::abs(T.t().z()) < kTolerance && std::abs(R(2, 2) - 1.0) < kTolerance;
}

}  // namespace

core::Status ValidatePoseGraph(const PoseGraph& graph) {
  const bool planar = graph.dimension == GraphDimension::k2d;
  if (planar) {
    for (const auto& [id, vertex] : graph.vertices) {
      if (vertex.has_pose && !IsPlanar(vertex.T_W_V)) {
        return core::InvalidArgument("2d pose graph: vertex " + std::to_string(id) +
                                     " is not a planar pose");
      }
    }
  }
  for (size_t k = 0; k < graph.edges.size(); ++k) {
    const PoseGraphEdge& e = graph.edges[k];
    if (e.from == e.to) return core::InvalidArgument(EdgeName(k, e) + " joins a vertex to itself");
    for (const int64_t id : {e.from, e.to}) {
      if (graph.vertices.count(id) == 0) {
        return core::InvalidArgument(EdgeName(k, e) + " uses vertex " + std::to_string(id) +
                                     ", which the graph does not have");
      }
    }
    const core::Matrix6d& I = e.information;
    if (!I.allFinite()) return core::InvalidArgument(EdgeName(k, e) + ": information not finite");
    if ((I - I.transpose()).cwiseAbs().maxCoeff() >
        1e-12 * std::max(1.0, I.cwiseAbs().maxCoeff())) {
      return core::InvalidArgument(EdgeName(k, e) + ": information matrix not symmetric");
    }
    if (planar) {
      if (!IsPlanar(e.T_from_to)) {
        return core::InvalidArgument(EdgeName(k, e) + ": 2d edge with a non-planar measurement");
      }
      if ((I - FromPlanarBlock(PlanarBlock(I))).cwiseAbs().maxCoeff() != 0.0) {
        return core::InvalidArgument(EdgeName(k, e) +
                                     ": 2d edge with information outside the x, y, theta block");
      }
    }
    // Relative to the largest eigenvalue: information of 1e8 carries rounding of ~1e-8.
    const Eigen::SelfAdjointEigenSolver<core::Matrix6d> eigen(I, Eigen::EigenvaluesOnly);
    const double largest = std::max(eigen.eigenvalues().cwiseAbs().maxCoeff(), 1e-300);
    if (eigen.eigenvalues().minCoeff() < -1e-9 * largest) {
      return core::InvalidArgument(EdgeName(k, e) +
                                   ": information matrix not positive semi-definite (eigenvalue " +
                                   core::FormatDouble(eigen.eigenvalues().minCoeff()) + ")");
    }
    if (e.is_loop && !(e.switch_variance > 0.0)) {
      return core::InvalidArgument(EdgeName(k, e) + ": switch variance " +
                                   core::FormatDouble(e.switch_variance) + " is not positive");
    }
  }
  return core::Status::Ok();
}

std::vector<int64_t> GaugeVertices(const PoseGraph& graph) {
  // Union-find over vertex indices in id order.
  std::unordered_map<int64_t, size_t> index;
  std::vector<int64_t> ids;
  for (const auto& [id, vertex] : graph.vertices) {
    index[id] = ids.size();
    ids.push_back(id);
  }
  core::UnionFind components(ids.size());
  for (const PoseGraphEdge& e : graph.edges) {
    const auto a = index.find(e.from), b = index.find(e.to);
    if (a == index.end() || b == index.end()) continue;  // ValidatePoseGraph reports these
    components.Union(a->second, b->second);
  }
  // A component is labelled by its smallest index (= its smallest id).
  std::vector<bool> anchored(ids.size(), false);
  for (size_t k = 0; k < ids.size(); ++k) {
    if (graph.vertices.at(ids[k]).fixed) anchored[components.Smallest(k)] = true;
  }
  std::vector<int64_t> gauge;
  for (size_t k = 0; k < ids.size(); ++k) {
    const bool is_root = components.Smallest(k) == k;
    if (graph.vertices.at(ids[k]).fixed || (is_root && !anchored[k])) gauge.push_back(ids[k]);
  }
  return gauge;
}

}  // namespace longmap::posegraph

#include "mapper/posegraph/initialization.h"

#include <cmath>
#include <deque>
#include <unordered_map>
#include <vector>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include "mapper/posegraph/se2.h"
#include "shared/core/so3.h"

namespace longmap::posegraph {

const char* InitMethodName(InitMethod method) {
  switch (method) {
    case InitMethod::kFile:
      return "file";
    case InitMethod::kOdometry:
      return "odometry";
    case InitMethod::kChordal:
      return "chordal";
  }
  return "?";
}

core::Expected<InitMethod> InitMethodFromName(const std::string& name) {
  if (name == "file") return InitMethod::kFile;
  if (name == "odometry") return InitMethod::kOdometry;
  if (name == "chordal") return InitMethod::kChordal;
  return core::InvalidArgument("init method '" + name + "': expected file, odometry or chordal");
}

namespace {

core::Status InitializeFromFile(const PoseGraph& graph) {
  for (const auto& [id, vertex] : graph.vertices) {
    if (!vertex.has_pose) {
      return core::InvalidArgument("file initialization: vertex " + std::to_string(id) +
                                   " has no pose (no VERTEX line); use odometry or chordal");
    }
  }
  return core::Status::Ok();
}

// Normal equations H X = B of a linear least-squares problem over `num_blocks` unknown blocks
// X_k (block_size x columns each), from terms e = A_i X_i + A_j X_j - C weighted by W:
//   H_ab += A_a^T W A_b,  B_a += A_a^T W C.
// A block index of -1 means "known": the caller has folded A X_known into C.
class BlockNormalEquations {
 public:
  BlockNormalEquations(int num_blocks, int block_size, int columns)
      : n_(block_size), B_(Eigen::MatrixXd::Zero(num_blocks * block_size, columns)) {}

  void AddTerm(int i, const Eigen::MatrixXd& A_i, int j, const Eigen::MatrixXd& A_j,
               const Eigen::MatrixXd& C, const Eigen::MatrixXd& W) {
    const int index[2] = {i, j};
    const Eigen::MatrixXd* A[2] = {&A_i, &A_j};
    for (int a = 0; a < 2; ++a) {
      if (index[a] < 0) continue;
      const Eigen::MatrixXd AtW = A[a]->transpose() * W;
      B_.middleRows(index[a] * n_, n_) += AtW * C;
      for (int b = 0; b < 2; ++b) {
        if (index[b] < 0) continue;
        const Eigen::MatrixXd H = AtW * *A[b];
        for (int r = 0; r < n_; ++r) {
          for (int c = 0; c < n_; ++c) {
            triplets_.emplace_back(index[a] * n_ + r, index[b] * n_ + c, H(r, c));
          }
        }
      }
    }
  }

  core::Expected<Eigen::MatrixXd> Solve(const std::string& what) const {
    Eigen::SparseMatrix<double> H(B_.rows(), B_.rows());
    H.setFromTriplets(triplets_.begin(), triplets_.end());
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H);
    if (ldlt.info() != Eigen::Success || (ldlt.vectorD().array() <= 0.0).any()) {
      return core::FailedPrecondition(
          "chordal initialization: the " + what +
          " normal equations are singular (a vertex without informative edges?)");
    }
    return Eigen::MatrixXd(ldlt.solve(B_));
  }

 private:
  int n_;
  Eigen::MatrixXd B_;
  std::vector<Eigen::Triplet<double>> triplets_;
};

// Free vertices get block indices 0..n-1 in id order; gauge vertices get -1.
struct BlockIndex {
  std::unordered_map<int64_t, int> index;
  int num_free = 0;

  explicit BlockIndex(const PoseGraph& graph) {
    for (const int64_t id : GaugeVertices(graph)) index[id] = -1;
    for (const auto& [id, vertex] : graph.vertices) {
      if (index.count(id) == 0) index[id] = num_free++;
    }
  }
  int operator[](int64_t id) const { return index.at(id); }
};

core::SE3 StartPose(const PoseGraphVertex& vertex) {
  return vertex.has_pose ? vertex.T_W_V : core::SE3::Identity();
}

// Rotations as matrices: 3D R_i (3x3), 2D R_i (2x2), both as Eigen::MatrixXd.
Eigen::MatrixXd RotationOf(const PoseGraph& graph, const core::SE3& T) {
  if (graph.dimension == GraphDimension::k3d) return T.R();
  return Pose2::FromSE3(T).R();
}

// Stage 1. 3D: the unknown block of vertex i is X_i = R_i^T (3x3); R_i Z = R_j reads
// Z^T X_i - X_j = 0. 2D: X_i = [cos theta_i; sin theta_i] and R_i Z = R_j reads M(Z) X_i - X_j = 0
// with M(Z) = [c -s; s c] of Z's angle (complex multiplication).
core::Expected<std::vector<Eigen::MatrixXd>> ChordalRotations(const PoseGraph& graph,
                                                              const BlockIndex& blocks) {
  const bool is_3d = graph.dimension == GraphDimension::k3d;
  const int n = is_3d ? 3 : 2;
  const int columns = is_3d ? 3 : 1;
  std::unordered_map<int64_t, Eigen::MatrixXd> known;  // X of the gauge vertices
  for (const auto& [id, index] : blocks.index) {
    if (index >= 0) continue;
    const Eigen::MatrixXd R = RotationOf(graph, StartPose(graph.vertices.at(id)));
    known[id] = is_3d ? Eigen::MatrixXd(R.transpose()) : Eigen::MatrixXd(R.col(0));
  }
  BlockNormalEquations equations(blocks.num_free, n, columns);
  const Eigen::MatrixXd minus_identity = -Eigen::MatrixXd::Identity(n, n);
  for (const PoseGraphEdge& e : graph.edges) {
    const double w =
        is_3d ? e.information.bottomRightCorner<3, 3>().trace() / 3.0 : e.information(5, 5);
    if (!(w > 0.0)) continue;
    const Eigen::MatrixXd Z = RotationOf(graph, e.T_from_to);
    const Eigen::MatrixXd A_i = is_3d ? Eigen::MatrixXd(Z.transpose()) : Z;
    const int i = blocks[e.from], j = blocks[e.to];
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, columns);
    if (i < 0) C -= A_i * known.at(e.from);
    if (j < 0) C -= minus_identity * known.at(e.to);
    if (i < 0 && j < 0) continue;
    equations.AddTerm(i, A_i, j, minus_identity, C, w * Eigen::MatrixXd::Identity(n, n));
  }
  LONGMAP_ASSIGN_OR_RETURN(const Eigen::MatrixXd X, equations.Solve("rotation"));
  std::vector<Eigen::MatrixXd> rotations(static_cast<size_t>(blocks.num_free));
  for (int k = 0; k < blocks.num_free; ++k) {
    const Eigen::MatrixXd X_k = X.middleRows(k * n, n);
    if (is_3d) {
      rotations[static_cast<size_t>(k)] = core::NearestRotation(X_k.transpose());
    } else {
      rotations[static_cast<size_t>(k)] = Pose2::Rotation(std::atan2(X_k(1, 0), X_k(0, 0)));
    }
  }
  return rotations;
}

}  // namespace

core::Status InitializeFromOdometry(PoseGraph* graph) {
  LONGMAP_RETURN_IF_ERROR(ValidatePoseGraph(*graph));
  // Adjacency over odometry edges: (neighbour, edge index, forward?).
  struct Link {
    int64_t to;
    size_t edge;
    bool forward;
  };
  std::unordered_map<int64_t, std::vector<Link>> links;
  for (size_t k = 0; k < graph->edges.size(); ++k) {
    const PoseGraphEdge& e = graph->edges[k];
    if (e.is_loop) continue;
    links[e.from].push_back({e.to, k, true});
    links[e.to].push_back({e.from, k, false});
  }
  std::unordered_map<int64_t, core::SE3> poses;
  std::deque<int64_t> queue;
  for (const int64_t id : GaugeVertices(*graph)) {
    poses[id] = StartPose(graph->vertices.at(id));
    queue.push_back(id);
  }
  while (!queue.empty()) {
    const int64_t id = queue.front();
    queue.pop_front();
    for (const Link& link : links[id]) {
      if (poses.count(link.to) != 0) continue;
      const core::SE3& Z = graph->edges[link.edge].T_from_to;
      const PoseGraphVertex& next = graph->vertices.at(link.to);
      poses[link.to] =
          next.fixed && next.has_pose ? next.T_W_V : poses[id] * (link.forward ? Z : Z.Inverse());
      queue.push_back(link.to);
    }
  }
  for (const auto& [id, vertex] : graph->vertices) {
    if (poses.count(id) == 0) {
      return core::FailedPrecondition(
          "odometry initialization: no chain of odometry (non-loop) "
          "edges reaches vertex " +
          std::to_string(id) + " from a gauge vertex");
    }
  }
  for (auto& [id, vertex] : graph->vertices) {
    vertex.T_W_V = graph->dimension == GraphDimension::k2d
                       ? Pose2::FromSE3(poses[id]).ToSE3()  // keep it exactly planar
                       : poses[id];
    vertex.has_pose = true;
  }
  return core::Status::Ok();
}

core::Status InitializeChordal(PoseGraph* graph) {
  LONGMAP_RETURN_IF_ERROR(ValidatePoseGraph(*graph));
  const bool is_3d = graph->dimension == GraphDimension::k3d;
  const int n = is_3d ? 3 : 2;
  const BlockIndex blocks(*graph);
  LONGMAP_ASSIGN_OR_RETURN(const std::vector<Eigen::MatrixXd> free_rotations,
                           ChordalRotations(*graph, blocks));
  std::unordered_map<int64_t, Eigen::MatrixXd> R;
  std::unordered_map<int64_t, Eigen::VectorXd> known_t;
  for (const auto& [id, vertex] : graph->vertices) {
    const int index = blocks[id];
    if (index >= 0) {
      R[id] = free_rotations[static_cast<size_t>(index)];
    } else {
      const core::SE3 start = StartPose(vertex);
      R[id] = RotationOf(*graph, start);
      known_t[id] = start.t().head(n);
    }
  }

  // Stage 2: e = t_j - t_i - R_i t_ij, weighted by the translation information rotated into W.
  BlockNormalEquations equations(blocks.num_free, n, 1);
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
  for (const PoseGraphEdge& e : graph->edges) {
    const Eigen::MatrixXd omega_t = is_3d ? Eigen::MatrixXd(e.information.topLeftCorner<3, 3>())
                                          : Eigen::MatrixXd(e.information.topLeftCorner<2, 2>());
    const Eigen::MatrixXd R_i = R.at(e.from);
    const Eigen::MatrixXd R_iz = R_i * RotationOf(*graph, e.T_from_to);
    const Eigen::MatrixXd W = R_iz * omega_t * R_iz.transpose();
    const int i = blocks[e.from], j = blocks[e.to];
    if (i < 0 && j < 0) continue;
    Eigen::MatrixXd C = R_i * e.T_from_to.t().head(n);
    if (i < 0) C += known_t.at(e.from);  // -(-I) t_i folded into C
    if (j < 0) C -= known_t.at(e.to);
    equations.AddTerm(i, -identity, j, identity, C, W);
  }
  LONGMAP_ASSIGN_OR_RETURN(const Eigen::MatrixXd t, equations.Solve("translation"));

  for (auto& [id, vertex] : graph->vertices) {
    const int index = blocks[id];
    if (index < 0) {
      vertex.T_W_V = StartPose(vertex);
    } else if (is_3d) {
      vertex.T_W_V =
          core::SE3(Eigen::Matrix3d(R.at(id)), Eigen::Vector3d(t.middleRows(index * n, n)));
    } else {
      const Eigen::MatrixXd& R2 = R.at(id);
      vertex.T_W_V = Pose2{t.middleRows(index * n, n), std::atan2(R2(1, 0), R2(0, 0))}.ToSE3();
    }
    vertex.has_pose = true;
  }
  return core::Status::Ok();
}

core::Status InitializePoseGraph(InitMethod method, PoseGraph* graph) {
  switch (method) {
    case InitMethod::kFile:
      LONGMAP_RETURN_IF_ERROR(ValidatePoseGraph(*graph));
      return InitializeFromFile(*graph);
    case InitMethod::kOdometry:
      return InitializeFromOdometry(graph);
    case InitMethod::kChordal:
      return InitializeChordal(graph);
  }
  return core::InvalidArgument("unknown init method");
}

}  // namespace longmap::posegraph

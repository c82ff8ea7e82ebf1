#include "mapper/posegraph/g2o_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <Eigen/Eigenvalues>

#include "mapper/posegraph/se2.h"
#include "shared/core/atomic_file.h"
#include "shared/core/so3.h"
#include "shared/core/text.h"

namespace longmap::posegraph {

namespace {

constexpr std::string_view kVertexSe2 = "VERTEX_SE2";
constexpr std::string_view kEdgeSe2 = "EDGE_SE2";
constexpr std::string_view kVertexSe3 = "VERTEX_SE3:QUAT";
constexpr std::string_view kEdgeSe3 = "EDGE_SE3:QUAT";
constexpr std::string_view kFix = "FIX";

core::Matrix6d G2oScaling() {
  core::Vector6d s;
  s << 1.0, 1.0, 1.0, 0.5, 0.5, 0.5;
  return s.asDiagonal();
}

// One line being parsed: its fields after the tag, and the prefix of every message about it.
class Record {
 public:
  Record(std::string_view tag, std::vector<std::string_view> fields, std::string where)
      : tag_(tag), fields_(std::move(fields)), where_(std::move(where)) {}

  core::Status ExpectCount(size_t count) const {
    if (fields_.size() == count) return core::Status::Ok();
    return Error("expected " + std::to_string(count) + " fields after the tag, got " +
                 std::to_string(fields_.size()));
  }
  core::Expected<double> Number(size_t k, const std::string& field) const {
    core::Expected<double> value = core::ParseDouble(fields_[k]);
    if (!value.ok()) return FieldError(field, value.status().message());
    return value;
  }
  core::Expected<int64_t> Id(size_t k, const std::string& field) const {
    core::Expected<int64_t> value = core::ParseInt64(fields_[k]);
    if (!value.ok()) return FieldError(field, value.status().message());
    return value;
  }
  // The upper triangle of an n x n symmetric matrix, row by row, from field `first` on.
  core::Expected<Eigen::MatrixXd> UpperTriangle(size_t first, int n) const {
    Eigen::MatrixXd m(n, n);
    size_t k = first;
    for (int r = 0; r < n; ++r) {
      for (int c = r; c < n; ++c, ++k) {
        const std::string field = "I" + std::to_string(r + 1) + std::to_string(c + 1);
        LONGMAP_ASSIGN_OR_RETURN(m(r, c), Number(k, field));
        m(c, r) = m(r, c);
      }
    }
    return m;
  }
  // x y z qx qy qz qw from field `first` on; the quaternion must not be zero.
  core::Expected<core::SE3> Se3(size_t first) const {
    double v[7];
    const char* kNames[7] = {"x", "y", "z", "qx", "qy", "qz", "qw"};
    for (int k = 0; k < 7; ++k) {
      LONGMAP_ASSIGN_OR_RETURN(v[k], Number(first + static_cast<size_t>(k), kNames[k]));
    }
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (q.norm() < 1e-9) return Error("quaternion (qx qy qz qw) has zero norm");
    return core::SE3(q, Eigen::Vector3d(v[0], v[1], v[2]));
  }
  core::Expected<core::SE3> Se2(size_t first) const {
    double v[3];
    const char* kNames[3] = {"x", "y", "theta"};
    for (int k = 0; k < 3; ++k) {
      LONGMAP_ASSIGN_OR_RETURN(v[k], Number(first + static_cast<size_t>(k), kNames[k]));
    }
    return Pose2{{v[0], v[1]}, WrapAngle(v[2])}.ToSE3();
  }

  core::Status Error(const std::string& message) const {
    return core::ParseError(where_ + ": " + std::string(tag_) + ": " + message);
  }
  core::Status FieldError(const std::string& field, const std::string& message) const {
    return core::ParseError(where_ + ": " + std::string(tag_) + " field '" + field +
                            "': " + message);
  }
  size_t size() const { return fields_.size(); }

 private:
  std::string_view tag_;
  std::vector<std::string_view> fields_;
  std::string where_;
};

class G2oParser {
 public:
  explicit G2oParser(std::string name) : name_(std::move(name)) {}

  core::Status ParseLine(std::string_view line, int line_number) {
    const size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    std::vector<std::string_view> fields = core::SplitWhitespace(line);
    if (fields.empty()) return core::Status::Ok();
    const std::string_view tag = fields.front();
    fields.erase(fields.begin());
    const std::string where = name_ + ":" + std::to_string(line_number);
    const Record record(tag, std::move(fields), where);
    if (tag == kVertexSe2 || tag == kVertexSe3) return ParseVertex(record, tag, line_number);
    if (tag == kEdgeSe2 || tag == kEdgeSe3) return ParseEdge(record, tag, line_number);
    if (tag == kFix) return ParseFix(record, line_number);
    return core::ParseError(where + ": unsupported tag '" + std::string(tag) +
                            "' (expected VERTEX_SE2, EDGE_SE2, VERTEX_SE3:QUAT, EDGE_SE3:QUAT or "
                            "FIX)");
  }

  core::Expected<PoseGraph> Finish() {
    if (!dimension_known_) return core::ParseError(name_ + ": no vertices or edges");
    for (const auto& [id, line] : fix_lines_) {
      if (graph_.vertices.count(id) == 0) {
        return core::ParseError(name_ + ":" + std::to_string(line) + ": FIX: vertex " +
                                std::to_string(id) + " is used by no VERTEX or EDGE line");
      }
      graph_.vertices[id].fixed = true;
    }
    core::Status valid = ValidatePoseGraph(graph_);
    if (!valid.ok()) return valid.WithContext(name_);
    return std::move(graph_);
  }

 private:
  core::Status SetDimension(const Record& record, GraphDimension dimension, int line_number) {
    if (!dimension_known_) {
      dimension_known_ = true;
      graph_.dimension = dimension;
      dimension_line_ = line_number;
      return core::Status::Ok();
    }
    if (graph_.dimension == dimension) return core::Status::Ok();
    return record.Error(std::string("a ") + GraphDimensionName(dimension) + " record in a " +
                        GraphDimensionName(graph_.dimension) + " graph (line " +
                        std::to_string(dimension_line_) + ")");
  }

  core::Status ParseVertex(const Record& record, std::string_view tag, int line_number) {
    const bool is_2d = tag == kVertexSe2;
    LONGMAP_RETURN_IF_ERROR(
        SetDimension(record, is_2d ? GraphDimension::k2d : GraphDimension::k3d, line_number));
    LONGMAP_RETURN_IF_ERROR(record.ExpectCount(is_2d ? 4 : 8));
    LONGMAP_ASSIGN_OR_RETURN(const int64_t id, record.Id(0, "id"));
    LONGMAP_ASSIGN_OR_RETURN(const core::SE3 pose, is_2d ? record.Se2(1) : record.Se3(1));
    const auto [it, inserted] = vertex_lines_.emplace(id, line_number);
    if (!inserted) {
      return record.Error("vertex " + std::to_string(id) + " defined twice (first on line " +
                          std::to_string(it->second) + ")");
    }
    PoseGraphVertex& vertex = graph_.vertices[id];  // may exist already, named by an edge
    vertex.T_W_V = pose;
    vertex.has_pose = true;
    return core::Status::Ok();
  }

  core::Status ParseEdge(const Record& record, std::string_view tag, int line_number) {
    const bool is_2d = tag == kEdgeSe2;
    LONGMAP_RETURN_IF_ERROR(
        SetDimension(record, is_2d ? GraphDimension::k2d : GraphDimension::k3d, line_number));
    LONGMAP_RETURN_IF_ERROR(record.ExpectCount(is_2d ? 11 : 30));
    PoseGraphEdge edge;
    LONGMAP_ASSIGN_OR_RETURN(edge.from, record.Id(0, "i"));
    LONGMAP_ASSIGN_OR_RETURN(edge.to, record.Id(1, "j"));
    if (edge.from == edge.to) {
      return record.Error("edge joins vertex " + std::to_string(edge.from) + " to itself");
    }
    if (is_2d) {
      LONGMAP_ASSIGN_OR_RETURN(edge.T_from_to, record.Se2(2));
      LONGMAP_ASSIGN_OR_RETURN(const Eigen::MatrixXd information, record.UpperTriangle(5, 3));
      edge.information = FromPlanarBlock(information);
    } else {
      LONGMAP_ASSIGN_OR_RETURN(edge.T_from_to, record.Se3(2));
      LONGMAP_ASSIGN_OR_RETURN(const Eigen::MatrixXd information, record.UpperTriangle(9, 6));
      edge.information = InformationFromG2oSe3(information);
    }
    const Eigen::SelfAdjointEigenSolver<core::Matrix6d> eigen(edge.information,
                                                              Eigen::EigenvaluesOnly);
    const double largest = std::max(eigen.eigenvalues().cwiseAbs().maxCoeff(), 1e-300);
    if (eigen.eigenvalues().minCoeff() < -1e-9 * largest) {
      char eigenvalue[32];
      std::snprintf(eigenvalue, sizeof(eigenvalue), "%.6g", eigen.eigenvalues().minCoeff());
      return record.Error("information matrix is not positive semi-definite (eigenvalue " +
                          std::string(eigenvalue) + ")");
    }
    edge.is_loop = std::abs(edge.to - edge.from) != 1;
    graph_.vertices.try_emplace(edge.from);
    graph_.vertices.try_emplace(edge.to);
    graph_.edges.push_back(edge);
    return core::Status::Ok();
  }

  core::Status ParseFix(const Record& record, int line_number) {
    if (record.size() == 0) return record.Error("expected at least one vertex id");
    for (size_t k = 0; k < record.size(); ++k) {
      LONGMAP_ASSIGN_OR_RETURN(const int64_t id, record.Id(k, "id"));
      fix_lines_.emplace_back(id, line_number);
    }
    return core::Status::Ok();
  }

  std::string name_;
  PoseGraph graph_;
  bool dimension_known_ = false;
  int dimension_line_ = 0;
  std::unordered_map<int64_t, int> vertex_lines_;
  std::vector<std::pair<int64_t, int>> fix_lines_;
};

void AppendNumbers(std::ostringstream& out, std::initializer_list<double> values) {
  for (const double v : values) out << ' ' << core::FormatDouble(v);
}

}  // namespace

core::Matrix6d InformationFromG2oSe3(const core::Matrix6d& information_g2o) {
  const core::Matrix6d S = G2oScaling();
  return S * information_g2o * S;
}

core::Matrix6d InformationToG2oSe3(const core::Matrix6d& information) {
  const core::Matrix6d S_inv = G2oScaling().inverse();
  return S_inv * information * S_inv;
}

core::Expected<PoseGraph> ParseG2o(const std::string& text, const std::string& name) {
  G2oParser parser(name);
  std::string_view rest = text;
  int line_number = 0;
  while (!rest.empty()) {
    const size_t newline = rest.find('\n');
    const std::string_view line = rest.substr(0, newline);
    rest = newline == std::string_view::npos ? std::string_view() : rest.substr(newline + 1);
    LONGMAP_RETURN_IF_ERROR(parser.ParseLine(line, ++line_number));
  }
  return parser.Finish();
}

core::Expected<PoseGraph> ReadG2o(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const std::string text, core::ReadFileToString(path));
  return ParseG2o(text, path);
}

std::string FormatG2o(const PoseGraph& graph) {
  std::ostringstream out;
  const bool is_2d = graph.dimension == GraphDimension::k2d;
  for (const auto& [id, vertex] : graph.vertices) {
    if (!vertex.has_pose) continue;
    if (is_2d) {
      const Pose2 p = Pose2::FromSE3(vertex.T_W_V);
      out << kVertexSe2 << ' ' << id;
      AppendNumbers(out, {p.t.x(), p.t.y(), p.theta_rad});
    } else {
      const core::SE3& T = vertex.T_W_V;
      const Eigen::Quaterniond q = core::CanonicalQuaternion(T.q());
      out << kVertexSe3 << ' ' << id;
      AppendNumbers(out, {T.t().x(), T.t().y(), T.t().z(), q.x(), q.y(), q.z(), q.w()});
    }
    out << '\n';
  }
  for (const PoseGraphEdge& e : graph.edges) {
    Eigen::MatrixXd information;
    if (is_2d) {
      const Pose2 z = Pose2::FromSE3(e.T_from_to);
      out << kEdgeSe2 << ' ' << e.from << ' ' << e.to;
      AppendNumbers(out, {z.t.x(), z.t.y(), z.theta_rad});
      information = PlanarBlock(e.information);
    } else {
      const core::SE3& Z = e.T_from_to;
      const Eigen::Quaterniond q = core::CanonicalQuaternion(Z.q());
      out << kEdgeSe3 << ' ' << e.from << ' ' << e.to;
      AppendNumbers(out, {Z.t().x(), Z.t().y(), Z.t().z(), q.x(), q.y(), q.z(), q.w()});
      information = InformationToG2oSe3(e.information);
    }
    for (int r = 0; r < information.rows(); ++r) {
      for (int c = r; c < information.cols(); ++c) AppendNumbers(out, {information(r, c)});
    }
    out << '\n';
  }
  bool any_fixed = false;
  for (const auto& [id, vertex] : graph.vertices) {
    if (!vertex.fixed) continue;
    out << (any_fixed ? " " : "FIX ") << id;
    any_fixed = true;
  }
  if (any_fixed) out << '\n';
  return out.str();
}

core::Status WriteG2o(const PoseGraph& graph, const std::string& path) {
  return core::WriteFileAtomically(path, FormatG2o(graph));
}

}  // namespace longmap::posegraph

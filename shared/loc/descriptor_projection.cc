#include "shared/loc/descriptor_projection.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include <Eigen/Eigenvalues>

#include "shared/core/binary_container.h"

namespace longmap::loc {
namespace {

constexpr core::ContainerFormat kFormat{"descriptor projection", "LMPROJ\0\0", 2};
// 512 x 512 (2 MB): too large for Eigen's fixed-size (stack) matrices.
using Matrix512d = Eigen::MatrixXd;
using Vector512d = Eigen::VectorXd;

}  // namespace

core::Status ProjectionTrainingOptions::Validate() const {
  if (target_dimension < 1 || target_dimension > kDescriptorBits) {
    return core::InvalidArgument("projection: target_dimension must be in [1, 512], got " +
                                 std::to_string(target_dimension));
  }
  if (min_track_length < 2) {
    return core::InvalidArgument("projection: min_track_length must be >= 2, got " +
                                 std::to_string(min_track_length));
  }
  if (max_tracks < 1 || max_descriptors < 2) {
    return core::InvalidArgument("projection: max_tracks must be >= 1 and max_descriptors >= 2");
  }
  if (!(ridge > 0.0) || !std::isfinite(ridge)) {
    return core::InvalidArgument("projection: ridge must be > 0, got " + std::to_string(ridge));
  }
  return core::Status::Ok();
}

DescriptorProjection::DescriptorProjection(Matrix matrix) : matrix_(std::move(matrix)) {
  LONGMAP_CHECK(matrix_.rows() >= 1, "a projection needs at least one row");
  BuildByteTable();
}

void DescriptorProjection::BuildByteTable() {
  const int dim = dimension();
  byte_table_.assign(static_cast<size_t>(kDescriptorBytes) * 256 * dim, 0.0f);
  for (int byte = 0; byte < kDescriptorBytes; ++byte) {
    for (int value = 1; value < 256; ++value) {
      // table[byte][value] = table[byte][value without its lowest bit] + column of that bit.
      const int low = __builtin_ctz(value);
      const float* prev = &byte_table_[(static_cast<size_t>(byte) * 256 + (value & (value - 1))) * dim];
      float* entry = &byte_table_[(static_cast<size_t>(byte) * 256 + value) * dim];
      for (int r = 0; r < dim; ++r) entry[r] = prev[r] + matrix_(r, 8 * byte + low);
    }
  }
}

void DescriptorProjection::Project(const Descriptor& d, float* out) const {
  const int dim = dimension();
  std::fill(out, out + dim, 0.0f);
  for (int byte = 0; byte < kDescriptorBytes; ++byte) {
    const float* entry = &byte_table_[(static_cast<size_t>(byte) * 256 + d.bytes[byte]) * dim];
    for (int r = 0; r < dim; ++r) out[r] += entry[r];
  }
}

void DescriptorProjection::ProjectMany(std::span<const Descriptor> descriptors, float* out) const {
  // 128 descriptors: their 8 kB of bytes and 5 kB of outputs (10-D) stay in L1 with the slice.
  constexpr size_t kChunk = 128;
  const size_t dim = static_cast<size_t>(dimension());
  std::fill(out, out + descriptors.size() * dim, 0.0f);
  for (size_t first = 0; first < descriptors.size(); first += kChunk) {
    const size_t last = std::min(descriptors.size(), first + kChunk);
    // The same additions, in the same byte order, as Project(): bit-identical results.
    for (int byte = 0; byte < kDescriptorBytes; ++byte) {
      const float* slice = &byte_table_[static_cast<size_t>(byte) * 256 * dim];
      for (size_t i = first; i < last; ++i) {
        const float* entry = slice + static_cast<size_t>(descriptors[i].bytes[byte]) * dim;
        float* o = out + i * dim;
        for (size_t r = 0; r < dim; ++r) o[r] += entry[r];
      }
    }
  }
}

void DescriptorProjection::ProjectAll(std::span<const Descriptor> descriptors,
                                      std::vector<float>* out) const {
  out->resize(descriptors.size() * static_cast<size_t>(dimension()));
  ProjectMany(descriptors, out->data());
}

core::Expected<DescriptorProjection> DescriptorProjection::Train(
    std::span<const Descriptor> descriptors, std::span<const uint32_t> track_ids,
    const ProjectionTrainingOptions& options, ProjectionTrainingSummary* summary) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  if (descriptors.size() != track_ids.size()) {
    return core::InvalidArgument("projection: " + std::to_string(descriptors.size()) +
                                 " descriptors but " + std::to_string(track_ids.size()) +
                                 " track ids");
  }
  // Group descriptors by track, in order of first appearance (deterministic).
  std::unordered_map<uint32_t, int> track_slot;
  std::vector<std::vector<int64_t>> tracks;
  for (size_t i = 0; i < track_ids.size(); ++i) {
    auto [it, inserted] = track_slot.try_emplace(track_ids[i], static_cast<int>(tracks.size()));
    if (inserted) tracks.emplace_back();
    tracks[it->second].push_back(static_cast<int64_t>(i));
  }
  std::vector<int> long_tracks;
  for (size_t t = 0; t < tracks.size(); ++t) {
    if (static_cast<int>(tracks[t].size()) >= options.min_track_length) long_tracks.push_back(static_cast<int>(t));
  }
  if (long_tracks.size() < 2) {
    return core::InvalidArgument("projection: need at least 2 tracks of >= " +
                                 std::to_string(options.min_track_length) +
                                 " descriptors, got " + std::to_string(long_tracks.size()));
  }
  // Evenly spaced subsets when over the caps: every part of the map is represented.
  if (static_cast<int>(long_tracks.size()) > options.max_tracks) {
    std::vector<int> subset;
    for (int i = 0; i < options.max_tracks; ++i) {
      subset.push_back(long_tracks[static_cast<size_t>(i) * long_tracks.size() / options.max_tracks]);
    }
    long_tracks.swap(subset);
  }
  // sum_t n_t mu_t mu_t^T = sum_t s_t s_t^T / n_t with s_t the bit sums of track t: a float GEMM
  // on rows s_t / sqrt(n_t) (exact enough: the entries are integers scaled once).
  std::vector<int64_t> track_members;
  Eigen::MatrixXf scaled_sums = Eigen::MatrixXf::Zero(static_cast<Eigen::Index>(long_tracks.size()), kDescriptorBits);
  for (size_t k = 0; k < long_tracks.size(); ++k) {
    const auto& members = tracks[long_tracks[k]];
    track_members.insert(track_members.end(), members.begin(), members.end());
    std::vector<int> sums(kDescriptorBits, 0);
    for (int64_t i : members) {
      for (int b = 0; b < kDescriptorBits; ++b) sums[b] += descriptors[i].Bit(b);
    }
    const float inv_sqrt_n = 1.0f / std::sqrt(static_cast<float>(members.size()));
    for (int b = 0; b < kDescriptorBits; ++b) scaled_sums(static_cast<Eigen::Index>(k), b) = sums[b] * inv_sqrt_n;
  }
  {
    Matrix512d sum_xxt = Matrix512d::Zero(kDescriptorBits, kDescriptorBits);
    Vector512d unused = Vector512d::Zero(kDescriptorBits);
    AccumulateBitCooccurrence(descriptors, track_members, &sum_xxt, &unused);
    const Eigen::MatrixXd mean_term = (scaled_sums.transpose() * scaled_sums).cast<double>();
    const double dof = static_cast<double>(track_members.size() - long_tracks.size());
    Matrix512d sigma_m = (sum_xxt - mean_term) * (2.0 / dof);

    std::vector<int64_t> all;
    const int64_t n = static_cast<int64_t>(descriptors.size());
    const int64_t n_used = std::min<int64_t>(n, options.max_descriptors);
    all.reserve(n_used);
    for (int64_t i = 0; i < n_used; ++i) all.push_back(i * n / n_used);
    Matrix512d sum_all = Matrix512d::Zero(kDescriptorBits, kDescriptorBits);
    Vector512d sum_x = Vector512d::Zero(kDescriptorBits);
    AccumulateBitCooccurrence(descriptors, all, &sum_all, &sum_x);
    const Vector512d mean_all = sum_x / static_cast<double>(n_used);
    Matrix512d sigma_n = (sum_all / static_cast<double>(n_used) - mean_all * mean_all.transpose()) *
                         (2.0 * n_used / (n_used - 1.0));

    const double eps = options.ridge * sigma_m.trace() / kDescriptorBits;
    sigma_m.diagonal().array() += eps;
    Eigen::SelfAdjointEigenSolver<Matrix512d> match_solver(sigma_m);
    const Vector512d s = match_solver.eigenvalues().cwiseMax(eps);
    const Matrix512d whiten =
        s.cwiseSqrt().cwiseInverse().asDiagonal() * match_solver.eigenvectors().transpose();
    const Matrix512d sigma_n_white = whiten * sigma_n * whiten.transpose();
    Eigen::SelfAdjointEigenSolver<Matrix512d> nonmatch_solver(sigma_n_white);
    // Eigen sorts eigenvalues ascending: the last columns are the most discriminative.
    Matrix projection(options.target_dimension, kDescriptorBits);
    std::vector<double> kept;
    for (int r = 0; r < options.target_dimension; ++r) {
      const int col = kDescriptorBits - 1 - r;
      const double d = nonmatch_solver.eigenvalues()[col];
      kept.push_back(d);
      const double weight = d > 1.0 ? std::sqrt(1.0 - 1.0 / d) : 0.0;
      projection.row(r) =
          (weight * nonmatch_solver.eigenvectors().col(col).transpose() * whiten).cast<float>();
    }
    if (!projection.allFinite()) {
      return core::InvalidArgument("projection: training produced non-finite values");
    }
    if (summary != nullptr) {
      summary->num_tracks = static_cast<int>(long_tracks.size());
      summary->num_track_descriptors = static_cast<int64_t>(track_members.size());
      summary->num_all_descriptors = n_used;
      summary->eigenvalues = kept;
    }
    return DescriptorProjection(std::move(projection));
  }
}

core::Status DescriptorProjection::Save(const std::string& path) const {
  LONGMAP_ASSIGN_OR_RETURN(core::ContainerWriter writer, core::ContainerWriter::Open(path, kFormat));
  core::PayloadWriter shape;
  shape.Put<int32_t>(static_cast<int32_t>(matrix_.rows()));
  shape.Put<int32_t>(kDescriptorBits);
  LONGMAP_RETURN_IF_ERROR(writer.WriteChunk("shape", shape.bytes()));
  LONGMAP_RETURN_IF_ERROR(
      writer.WriteArray("matrix", std::span<const float>(matrix_.data(), static_cast<size_t>(matrix_.size()))));
  return writer.Commit();
}

core::Expected<DescriptorProjection> DescriptorProjection::Load(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const core::ContainerReader reader, core::ContainerReader::Open(path, kFormat));
  LONGMAP_RETURN_IF_ERROR(reader.VerifyAll());
  LONGMAP_ASSIGN_OR_RETURN(const size_t shape_chunk, reader.Find("shape"));
  LONGMAP_ASSIGN_OR_RETURN(core::PayloadReader shape, reader.Fields(shape_chunk));
  int32_t rows = 0;
  int32_t cols = 0;
  LONGMAP_RETURN_IF_ERROR(shape.Get(&rows, "rows"));
  LONGMAP_RETURN_IF_ERROR(shape.Get(&cols, "cols"));
  LONGMAP_RETURN_IF_ERROR(shape.Finish());
  if (rows < 1 || rows > kDescriptorBits) {
    return shape.Error("rows", "expected 1..512, got " + std::to_string(rows));
  }
  if (cols != kDescriptorBits) {
    return shape.Error("cols", "expected 512 (64-byte descriptors), got " + std::to_string(cols));
  }
  LONGMAP_ASSIGN_OR_RETURN(const std::span<const float> values,
                           reader.Array<float>("matrix", static_cast<uint64_t>(rows) * kDescriptorBits));
  Matrix matrix(rows, kDescriptorBits);
  std::copy(values.begin(), values.end(), matrix.data());
  if (!matrix.allFinite()) return core::Corrupt(reader.Where(*reader.Find("matrix")) + ": non-finite values");
  return DescriptorProjection(std::move(matrix));
}

}  // namespace longmap::loc

// SaveLocalizationMap / LoadLocalizationMap: the "LMLOC" file (what it holds in
// localization_map.h), a core binary container:
//
//   'header'    u64 landmarks, keyframes, observations | i32 projection rows | i32 words
//   the index   InvertedMultiIndex::WriteChunks (projection, codebooks, cell offsets, entries)
//   landmarks   'p_G_landmarks' (3 doubles each), 'landmark_ids' (u64 hi, lo)
//   keyframes   'kf_vertex_ids', 'kf_mission_ids' (u64 hi, lo), 'kf_t_ns' (i64), 'kf_T_G_I',
//               'kf_T_W_I' (qx qy qz qw tx ty tz doubles), 'kf_has_gt' (u8 0/1)
//
// Every chunk has its own checksum, so a damaged file is reported with the chunk that is damaged,
// and its payload is 64-byte aligned so that the arrays of doubles, floats and descriptors are
// used in place. Version 1 was a file of its own layout (a section table, FNV-1a checksums).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "shared/core/binary_container.h"
#include "shared/loc/localization_map.h"

namespace longmap::loc {
namespace {

constexpr core::ContainerFormat kFormat{"localization map", "LMLOC\0\0\0", 2};

// Poses on disk: qx qy qz qw tx ty tz.
using PoseRecord = std::array<double, 7>;
using IdRecord = std::array<uint64_t, 2>;  // hi, lo

PoseRecord ToRecord(const core::SE3& T) {
  return {T.q().x(), T.q().y(), T.q().z(), T.q().w(), T.t().x(), T.t().y(), T.t().z()};
}
IdRecord ToRecord(uint64_t hi, uint64_t lo) { return {hi, lo}; }

}  // namespace

core::Status SaveLocalizationMap(const LocalizationMap& map, const std::string& path) {
  const InvertedMultiIndex& index = map.index();
  std::vector<double> positions;
  positions.reserve(map.num_landmarks() * 3);
  for (const Eigen::Vector3d& p : map.p_G_landmarks()) positions.insert(positions.end(), {p.x(), p.y(), p.z()});
  std::vector<IdRecord> landmark_ids, vertex_ids, mission_ids;
  for (const map::LandmarkId& id : map.landmark_ids()) landmark_ids.push_back(ToRecord(id.hi(), id.lo()));
  std::vector<int64_t> times;
  std::vector<PoseRecord> poses, ground_truth;
  std::vector<uint8_t> has_ground_truth;
  for (const LocalizationKeyframe& k : map.keyframes()) {
    vertex_ids.push_back(ToRecord(k.vertex_id.hi(), k.vertex_id.lo()));
    mission_ids.push_back(ToRecord(k.mission_id.hi(), k.mission_id.lo()));
    times.push_back(k.t_ns);
    poses.push_back(ToRecord(k.T_G_I));
    ground_truth.push_back(k.T_W_I_ground_truth ? ToRecord(*k.T_W_I_ground_truth) : PoseRecord{0, 0, 0, 1, 0, 0, 0});
    has_ground_truth.push_back(k.T_W_I_ground_truth ? 1 : 0);
  }
  LONGMAP_ASSIGN_OR_RETURN(core::ContainerWriter writer, core::ContainerWriter::Open(path, kFormat));
  core::PayloadWriter header;
  header.Put<uint64_t>(map.num_landmarks());
  header.Put<uint64_t>(map.num_keyframes());
  header.Put<uint64_t>(map.num_observations());
  header.Put<int32_t>(index.projection().dimension());
  header.Put<int32_t>(index.num_words());
  LONGMAP_RETURN_IF_ERROR(writer.WriteChunk("header", header.bytes()));
  LONGMAP_RETURN_IF_ERROR(index.WriteChunks(&writer));
  LONGMAP_RETURN_IF_ERROR(writer.WriteArray("p_G_landmarks", positions));
  LONGMAP_RETURN_IF_ERROR(writer.WriteArray("landmark_ids", landmark_ids));
  LONGMAP_RETURN_IF_ERROR(writer.WriteArray("kf_vertex_ids", vertex_ids));
  LONGMAP_RETURN_IF_ERROR(writer.WriteArray("kf_mission_ids", mission_ids));
  LONGMAP_RETURN_IF_ERROR(writer.WriteArray("kf_t_ns", times));
  LONGMAP_RETURN_IF_ERROR(writer.WriteArray("kf_T_G_I", poses));
  LONGMAP_RETURN_IF_ERROR(writer.WriteArray("kf_T_W_I", ground_truth));
  LONGMAP_RETURN_IF_ERROR(writer.WriteArray("kf_has_gt", has_ground_truth));
  return writer.Commit();
}

core::Expected<LocalizationMap> LoadLocalizationMap(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const core::ContainerReader file, core::ContainerReader::Open(path, kFormat));
  LONGMAP_RETURN_IF_ERROR(file.VerifyAll());
  auto corrupt = [&](const std::string& message) { return core::Corrupt(path + ": " + message); };
  LONGMAP_ASSIGN_OR_RETURN(const size_t header_chunk, file.Find("header"));
  LONGMAP_ASSIGN_OR_RETURN(core::PayloadReader header, file.Fields(header_chunk));
  InvertedMultiIndex::Shape shape;
  LONGMAP_RETURN_IF_ERROR(header.Get(&shape.num_landmarks, "num_landmarks"));
  LONGMAP_RETURN_IF_ERROR(header.Get(&shape.num_keyframes, "num_keyframes"));
  LONGMAP_RETURN_IF_ERROR(header.Get(&shape.num_entries, "num_observations"));
  LONGMAP_RETURN_IF_ERROR(header.Get(&shape.projection_rows, "projection_rows"));
  LONGMAP_RETURN_IF_ERROR(header.Get(&shape.num_words, "num_words"));
  LONGMAP_RETURN_IF_ERROR(header.Finish());
  // The counts are bounded here, before the landmark and keyframe tables are sized from them.
  LONGMAP_ASSIGN_OR_RETURN(InvertedMultiIndex index, InvertedMultiIndex::ReadChunks(file, shape));
  const uint64_t num_landmarks = shape.num_landmarks, num_keyframes = shape.num_keyframes;

  // Small arrays are copied into their typed form; the index arrays stay in the mapping.
  LocalizationMap out;
  LONGMAP_ASSIGN_OR_RETURN(const auto positions, file.Array<double>("p_G_landmarks", 3 * num_landmarks));
  LONGMAP_ASSIGN_OR_RETURN(const auto landmark_ids, file.Array<IdRecord>("landmark_ids", num_landmarks));
  out.p_G_landmarks_.resize(num_landmarks);
  out.landmark_ids_.resize(num_landmarks);
  for (size_t l = 0; l < num_landmarks; ++l) {
    out.p_G_landmarks_[l] = Eigen::Vector3d(positions[3 * l], positions[3 * l + 1], positions[3 * l + 2]);
    if (!out.p_G_landmarks_[l].allFinite()) {
      return corrupt("chunk 'p_G_landmarks': landmark " + std::to_string(l) + ": non-finite position");
    }
    out.landmark_ids_[l] = map::LandmarkId(landmark_ids[l][0], landmark_ids[l][1]);
    if (!out.landmark_ids_[l].valid()) {
      return corrupt("chunk 'landmark_ids': landmark " + std::to_string(l) + ": invalid (zero) id");
    }
  }
  LONGMAP_ASSIGN_OR_RETURN(const auto vertex_ids, file.Array<IdRecord>("kf_vertex_ids", num_keyframes));
  LONGMAP_ASSIGN_OR_RETURN(const auto mission_ids, file.Array<IdRecord>("kf_mission_ids", num_keyframes));
  LONGMAP_ASSIGN_OR_RETURN(const auto times, file.Array<int64_t>("kf_t_ns", num_keyframes));
  LONGMAP_ASSIGN_OR_RETURN(const auto poses, file.Array<PoseRecord>("kf_T_G_I", num_keyframes));
  LONGMAP_ASSIGN_OR_RETURN(const auto ground_truth, file.Array<PoseRecord>("kf_T_W_I", num_keyframes));
  LONGMAP_ASSIGN_OR_RETURN(const auto has_ground_truth, file.Array<uint8_t>("kf_has_gt", num_keyframes));
  // A pose record must be finite with a unit quaternion (1e-6: written from normalized doubles).
  auto to_pose = [&](const PoseRecord& r, const char* chunk, size_t k) -> core::Expected<core::SE3> {
    const Eigen::Quaterniond q(r[3], r[0], r[1], r[2]);
    const Eigen::Vector3d t(r[4], r[5], r[6]);
    if (!q.coeffs().allFinite() || !t.allFinite() || std::abs(q.norm() - 1.0) > 1e-6) {
      return corrupt(std::string("chunk '") + chunk + "': keyframe " + std::to_string(k) +
                     ": not a finite pose with a unit quaternion");
    }
    return core::SE3(q, t);
  };
  out.keyframes_.resize(num_keyframes);
  for (size_t k = 0; k < num_keyframes; ++k) {
    LocalizationKeyframe& kf = out.keyframes_[k];
    kf.vertex_id = map::VertexId(vertex_ids[k][0], vertex_ids[k][1]);
    kf.mission_id = map::MissionId(mission_ids[k][0], mission_ids[k][1]);
    kf.t_ns = times[k];
    LONGMAP_ASSIGN_OR_RETURN(kf.T_G_I, to_pose(poses[k], "kf_T_G_I", k));
    if (has_ground_truth[k] > 1) {
      return corrupt("chunk 'kf_has_gt': keyframe " + std::to_string(k) + ": " +
                     std::to_string(has_ground_truth[k]) + ", expected 0 or 1");
    }
    if (has_ground_truth[k] == 1) {
      LONGMAP_ASSIGN_OR_RETURN(const core::SE3 T_W_I, to_pose(ground_truth[k], "kf_T_W_I", k));
      kf.T_W_I_ground_truth = T_W_I;
    }
  }
  out.index_ = std::move(index);
  return out;
}

}  // namespace longmap::loc

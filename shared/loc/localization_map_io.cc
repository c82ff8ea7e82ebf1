// SaveLocalizationMap / LoadLocalizationMap: the "LMLOC" file (layout in localization_map.h).
//
//   FileHeader (128 B) | SectionEntry x num_sections (48 B each) | uint64 header checksum |
//   padding to 64 | section 0 | padding | section 1 | ... | section n-1
//
// Each section has its own checksum (binary_io.h's Checksum), so a damaged file is reported with
// the section that is damaged, and the header has one over the header and table. Sections are
// 64-byte aligned so that arrays of doubles, floats and descriptors can be used in place.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "shared/core/atomic_file.h"
#include "shared/loc/binary_io.h"
#include "shared/loc/localization_map.h"
#include "shared/loc/mapped_file.h"

namespace longmap::loc {
namespace {

constexpr char kMagic[8] = {'L', 'M', 'L', 'O', 'C', 0, 0, 0};
constexpr uint32_t kVersion = 1;
constexpr uint64_t kAlignment = 64;

struct FileHeader {
  char magic[8];
  uint32_t version;
  uint32_t num_sections;
  uint64_t file_bytes;  // the whole file: a cut file is caught before any section is read
  uint64_t num_landmarks;
  uint64_t num_keyframes;
  uint64_t num_observations;
  int32_t projection_rows;
  int32_t num_words;
  uint64_t reserved[9];
};
static_assert(sizeof(FileHeader) == 128 && std::is_trivially_copyable_v<FileHeader>);

struct SectionEntry {
  char name[24];  // NUL-padded
  uint64_t offset;
  uint64_t bytes;
  uint64_t checksum;
};
static_assert(sizeof(SectionEntry) == 48);

// Poses on disk: qx qy qz qw tx ty tz.
using PoseRecord = std::array<double, 7>;
using IdRecord = std::array<uint64_t, 2>;  // hi, lo

// The sections of version 1, in file order.
enum Section : int {
  kProjection, kCodebook1, kCodebook2, kCellOffsets, kDescriptors, kObservations, kLandmarks,
  kKeyframes, kProjected, kLandmarkPositions, kLandmarkIds, kKeyframeVertexIds, kKeyframeMissionIds,
  kKeyframeTimes, kKeyframePoses, kKeyframeGroundTruth, kKeyframeHasGroundTruth, kNumSections
};
constexpr const char* kSectionNames[kNumSections] = {
    "projection", "codebook_1", "codebook_2", "cell_offsets", "descriptors", "observations",
    "landmarks", "keyframes", "projected", "p_G_landmarks", "landmark_ids", "kf_vertex_ids",
    "kf_mission_ids", "kf_t_ns", "kf_T_G_I", "kf_T_W_I", "kf_has_ground_truth"};

uint64_t AlignUp(uint64_t x) { return (x + kAlignment - 1) / kAlignment * kAlignment; }

// Expected byte size of each section from the header's counts (the reader's check and the
// writer's layout use the same function).
std::array<uint64_t, kNumSections> SectionBytes(const FileHeader& h) {
  const uint64_t rows = static_cast<uint64_t>(h.projection_rows);
  const uint64_t words = static_cast<uint64_t>(h.num_words);
  const uint64_t n = h.num_observations, l = h.num_landmarks, f = h.num_keyframes;
  std::array<uint64_t, kNumSections> b{};
  b[kProjection] = rows * kDescriptorBits * sizeof(float);
  b[kCodebook1] = (rows / 2) * words * sizeof(float);
  b[kCodebook2] = (rows - rows / 2) * words * sizeof(float);
  b[kCellOffsets] = (words * words + 1) * sizeof(uint32_t);
  b[kDescriptors] = n * sizeof(Descriptor);
  b[kObservations] = b[kLandmarks] = b[kKeyframes] = n * sizeof(uint32_t);
  b[kProjected] = n * rows * sizeof(float);
  b[kLandmarkPositions] = l * 3 * sizeof(double);
  b[kLandmarkIds] = l * sizeof(IdRecord);
  b[kKeyframeVertexIds] = b[kKeyframeMissionIds] = f * sizeof(IdRecord);
  b[kKeyframeTimes] = f * sizeof(int64_t);
  b[kKeyframePoses] = b[kKeyframeGroundTruth] = f * sizeof(PoseRecord);
  b[kKeyframeHasGroundTruth] = f;
  return b;
}

uint64_t Checksum64(const void* data, size_t size) {
  Checksum c;
  c.Update(data, size);
  return c.value();
}

PoseRecord ToRecord(const core::SE3& T) {
  return {T.q().x(), T.q().y(), T.q().z(), T.q().w(), T.t().x(), T.t().y(), T.t().z()};
}
IdRecord ToRecord(uint64_t hi, uint64_t lo) { return {hi, lo}; }

template <typename T>
std::span<const uint8_t> AsBytes(std::span<const T> values) {
  return {reinterpret_cast<const uint8_t*>(values.data()), values.size_bytes()};
}

}  // namespace

core::Status SaveLocalizationMap(const LocalizationMap& map, const std::string& path) {
  const InvertedMultiIndex& index = map.index();
  const MultiIndexArrays a = index.arrays();
  const auto& matrix = index.projection().matrix();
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
  std::array<std::span<const uint8_t>, kNumSections> data;
  data[kProjection] = {reinterpret_cast<const uint8_t*>(matrix.data()), sizeof(float) * matrix.size()};
  data[kCodebook1] = AsBytes(a.codebook_soa[0]);
  data[kCodebook2] = AsBytes(a.codebook_soa[1]);
  data[kCellOffsets] = AsBytes(a.cell_offsets);
  data[kDescriptors] = AsBytes(a.descriptors);
  data[kObservations] = AsBytes(a.observations);
  data[kLandmarks] = AsBytes(a.landmarks);
  data[kKeyframes] = AsBytes(a.keyframes);
  data[kProjected] = AsBytes(a.projected);
  data[kLandmarkPositions] = AsBytes(std::span<const double>(positions));
  data[kLandmarkIds] = AsBytes(std::span<const IdRecord>(landmark_ids));
  data[kKeyframeVertexIds] = AsBytes(std::span<const IdRecord>(vertex_ids));
  data[kKeyframeMissionIds] = AsBytes(std::span<const IdRecord>(mission_ids));
  data[kKeyframeTimes] = AsBytes(std::span<const int64_t>(times));
  data[kKeyframePoses] = AsBytes(std::span<const PoseRecord>(poses));
  data[kKeyframeGroundTruth] = AsBytes(std::span<const PoseRecord>(ground_truth));
  data[kKeyframeHasGroundTruth] = has_ground_truth;

  FileHeader header{};
  std::memcpy(header.magic, kMagic, sizeof(kMagic));
  header.version = kVersion;
  header.num_sections = kNumSections;
  header.num_landmarks = map.num_landmarks();
  header.num_keyframes = map.num_keyframes();
  header.num_observations = map.num_observations();
  header.projection_rows = index.projection().dimension();
  header.num_words = index.num_words();
  const auto expected = SectionBytes(header);
  std::array<SectionEntry, kNumSections> table{};
  uint64_t offset = AlignUp(sizeof(FileHeader) + sizeof(table) + sizeof(uint64_t));
  for (int s = 0; s < kNumSections; ++s) {
    LONGMAP_CHECK(data[s].size() == expected[s], "section size does not follow the counts");
    std::strncpy(table[s].name, kSectionNames[s], sizeof(table[s].name) - 1);
    table[s].offset = offset;
    table[s].bytes = data[s].size();
    table[s].checksum = Checksum64(data[s].data(), data[s].size());
    offset = AlignUp(offset + data[s].size());
  }
  header.file_bytes = offset;
  Checksum header_checksum;
  header_checksum.Update(&header, sizeof(header));
  header_checksum.Update(table.data(), sizeof(table));
  const uint64_t header_sum = header_checksum.value();

  LONGMAP_ASSIGN_OR_RETURN(core::AtomicFileWriter writer, core::AtomicFileWriter::Open(path));
  LONGMAP_RETURN_IF_ERROR(writer.Write(&header, sizeof(header)));
  LONGMAP_RETURN_IF_ERROR(writer.Write(table.data(), sizeof(table)));
  LONGMAP_RETURN_IF_ERROR(writer.Write(&header_sum, sizeof(header_sum)));
  uint64_t written = sizeof(header) + sizeof(table) + sizeof(header_sum);
  static const std::array<uint8_t, kAlignment> kZeros{};
  for (int s = 0; s < kNumSections; ++s) {
    LONGMAP_RETURN_IF_ERROR(writer.Write(kZeros.data(), table[s].offset - written));
    LONGMAP_RETURN_IF_ERROR(writer.Write(data[s].data(), data[s].size()));
    written = table[s].offset + data[s].size();
  }
  LONGMAP_RETURN_IF_ERROR(writer.Write(kZeros.data(), header.file_bytes - written));
  return writer.Commit();
}

core::Expected<LocalizationMap> LoadLocalizationMap(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(std::shared_ptr<const MappedFile> file, MappedFile::Open(path));
  auto corrupt = [&](const std::string& message) { return core::Corrupt(path + ": " + message); };
  const uint64_t size = file->size();
  const uint64_t table_end = sizeof(FileHeader) + kNumSections * sizeof(SectionEntry) + sizeof(uint64_t);
  if (size < sizeof(FileHeader)) {
    return corrupt(std::to_string(size) + " bytes is too short for the header (truncated file)");
  }
  FileHeader h;
  std::memcpy(&h, file->data(), sizeof(h));
  if (std::memcmp(h.magic, kMagic, sizeof(kMagic)) != 0) {
    return core::ParseError(path + ": not a localization map (wrong magic)");
  }
  if (h.version != kVersion) {
    return core::Unsupported(path + ": localization map version " + std::to_string(h.version) +
                             " not supported, this build reads version " + std::to_string(kVersion));
  }
  if (h.file_bytes != size) {
    return corrupt("the header says " + std::to_string(h.file_bytes) + " bytes, the file has " +
                   std::to_string(size) + " (truncated file)");
  }
  if (h.num_sections != kNumSections || size < table_end) {
    return corrupt("header: " + std::to_string(h.num_sections) + " sections, expected " +
                   std::to_string(kNumSections));
  }
  std::array<SectionEntry, kNumSections> table;
  std::memcpy(table.data(), file->data() + sizeof(FileHeader), sizeof(table));
  uint64_t stored_sum;
  std::memcpy(&stored_sum, file->data() + sizeof(FileHeader) + sizeof(table), sizeof(stored_sum));
  Checksum header_checksum;
  header_checksum.Update(&h, sizeof(h));
  header_checksum.Update(table.data(), sizeof(table));
  if (header_checksum.value() != stored_sum) return corrupt("header: checksum mismatch (corrupt file)");
  // Counts bound before any size is computed from them, so no product overflows.
  if (h.projection_rows < 2 || h.projection_rows > kDescriptorBits) {
    return corrupt("header: projection_rows " + std::to_string(h.projection_rows) + ", expected 2..512");
  }
  if (h.num_words < 1 || h.num_words > kMaxCodebookWords) {
    return corrupt("header: num_words " + std::to_string(h.num_words) + ", expected 1..4096");
  }
  constexpr uint64_t kMaxCount = 0xFFFFFFFFull;
  if (h.num_observations > kMaxCount || h.num_landmarks > kMaxCount || h.num_keyframes > kMaxCount) {
    return corrupt("header: counts beyond 2^32 (observations " + std::to_string(h.num_observations) +
                   ", landmarks " + std::to_string(h.num_landmarks) + ", keyframes " +
                   std::to_string(h.num_keyframes) + ")");
  }
  const auto expected = SectionBytes(h);
  std::array<std::span<const uint8_t>, kNumSections> sections;
  for (int s = 0; s < kNumSections; ++s) {
    const SectionEntry& e = table[s];
    const std::string name(e.name, strnlen(e.name, sizeof(e.name)));
    if (name != kSectionNames[s]) {
      return corrupt("section " + std::to_string(s) + " is '" + name + "', expected '" + kSectionNames[s] + "'");
    }
    const std::string where = "section '" + name + "': ";
    if (e.bytes != expected[s]) {
      return corrupt(where + std::to_string(e.bytes) + " bytes, expected " + std::to_string(expected[s]) +
                     " for the header's counts");
    }
    if (e.offset % kAlignment != 0 || e.offset < table_end || e.offset > size || e.bytes > size - e.offset) {
      return corrupt(where + "offset " + std::to_string(e.offset) + " + " + std::to_string(e.bytes) +
                     " bytes does not lie aligned inside the " + std::to_string(size) + "-byte file");
    }
    sections[s] = {file->data() + e.offset, e.bytes};
    if (Checksum64(sections[s].data(), sections[s].size()) != e.checksum) {
      return corrupt(where + "checksum mismatch (corrupt file)");
    }
  }
  auto view = [&]<typename T>(int s, T*) {
    return std::span<const T>(reinterpret_cast<const T*>(sections[s].data()), sections[s].size() / sizeof(T));
  };

  // Small arrays are copied into their typed form; the index arrays stay in the mapping.
  LocalizationMap out;
  const auto positions = view(kLandmarkPositions, static_cast<double*>(nullptr));
  const auto landmark_ids = view(kLandmarkIds, static_cast<IdRecord*>(nullptr));
  out.p_G_landmarks_.resize(h.num_landmarks);
  out.landmark_ids_.resize(h.num_landmarks);
  for (size_t l = 0; l < h.num_landmarks; ++l) {
    out.p_G_landmarks_[l] = Eigen::Vector3d(positions[3 * l], positions[3 * l + 1], positions[3 * l + 2]);
    if (!out.p_G_landmarks_[l].allFinite()) {
      return corrupt("section 'p_G_landmarks': landmark " + std::to_string(l) + ": non-finite position");
    }
    out.landmark_ids_[l] = map::LandmarkId(landmark_ids[l][0], landmark_ids[l][1]);
    if (!out.landmark_ids_[l].valid()) {
      return corrupt("section 'landmark_ids': landmark " + std::to_string(l) + ": invalid (zero) id");
    }
  }
  const auto vertex_ids = view(kKeyframeVertexIds, static_cast<IdRecord*>(nullptr));
  const auto mission_ids = view(kKeyframeMissionIds, static_cast<IdRecord*>(nullptr));
  const auto times = view(kKeyframeTimes, static_cast<int64_t*>(nullptr));
  const auto poses = view(kKeyframePoses, static_cast<PoseRecord*>(nullptr));
  const auto ground_truth = view(kKeyframeGroundTruth, static_cast<PoseRecord*>(nullptr));
  const auto has_ground_truth = sections[kKeyframeHasGroundTruth];
  // A pose record must be finite with a unit quaternion (1e-6: written from normalized doubles).
  auto to_pose = [&](const PoseRecord& r, const char* section, size_t k) -> core::Expected<core::SE3> {
    const Eigen::Quaterniond q(r[3], r[0], r[1], r[2]);
    const Eigen::Vector3d t(r[4], r[5], r[6]);
    if (!q.coeffs().allFinite() || !t.allFinite() || std::abs(q.norm() - 1.0) > 1e-6) {
      return corrupt(std::string("section '") + section + "': keyframe " + std::to_string(k) +
                     ": not a finite pose with a unit quaternion");
    }
    return core::SE3(q, t);
  };
  out.keyframes_.resize(h.num_keyframes);
  for (size_t k = 0; k < h.num_keyframes; ++k) {
    LocalizationKeyframe& kf = out.keyframes_[k];
    kf.vertex_id = map::VertexId(vertex_ids[k][0], vertex_ids[k][1]);
    kf.mission_id = map::MissionId(mission_ids[k][0], mission_ids[k][1]);
    kf.t_ns = times[k];
    LONGMAP_ASSIGN_OR_RETURN(kf.T_G_I, to_pose(poses[k], "kf_T_G_I", k));
    if (has_ground_truth[k] > 1) {
      return corrupt("section 'kf_has_ground_truth': keyframe " + std::to_string(k) + ": " +
                     std::to_string(has_ground_truth[k]) + ", expected 0 or 1");
    }
    if (has_ground_truth[k] == 1) {
      LONGMAP_ASSIGN_OR_RETURN(const core::SE3 T_W_I, to_pose(ground_truth[k], "kf_T_W_I", k));
      kf.T_W_I_ground_truth = T_W_I;
    }
  }

  DescriptorProjection::Matrix matrix(h.projection_rows, kDescriptorBits);
  std::memcpy(matrix.data(), sections[kProjection].data(), sections[kProjection].size());
  if (!matrix.allFinite()) return corrupt("section 'projection': non-finite values");
  MultiIndexArrays a;
  a.codebook_soa[0] = view(kCodebook1, static_cast<float*>(nullptr));
  a.codebook_soa[1] = view(kCodebook2, static_cast<float*>(nullptr));
  a.cell_offsets = view(kCellOffsets, static_cast<uint32_t*>(nullptr));
  a.descriptors = view(kDescriptors, static_cast<Descriptor*>(nullptr));
  a.observations = view(kObservations, static_cast<uint32_t*>(nullptr));
  a.landmarks = view(kLandmarks, static_cast<uint32_t*>(nullptr));
  a.keyframes = view(kKeyframes, static_cast<uint32_t*>(nullptr));
  a.projected = view(kProjected, static_cast<float*>(nullptr));
  core::Expected<InvertedMultiIndex> index =
      InvertedMultiIndex::FromArrays(DescriptorProjection(std::move(matrix)), h.num_words, a, h.num_landmarks,
                                     h.num_keyframes, file);
  if (!index.ok()) {
    // FromArrays names the array first ("landmarks: entry 5: ..."), which is the section name.
    const std::string& m = index.status().message();
    const size_t colon = m.find(": ");
    return corrupt(colon == std::string::npos ? m : "section '" + m.substr(0, colon) + "'" + m.substr(colon));
  }
  out.index_ = std::move(index).value();
  return out;
}

}  // namespace longmap::loc

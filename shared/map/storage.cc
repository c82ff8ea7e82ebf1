#include "shared/map/storage.h"

// Format: a core::ContainerFormat (shared/core/binary_container.h), magic "\x89LONGMAP", version
// 2. All integers and IEEE-754 doubles little-endian.
//
//   chunks   'mission' one mission each, then 'landmarks' (with their observation count, a
//            reservation hint), 'vertices' (each mission's in time order), 'edges', each batched
//            up to ~4 MiB with a u32 record count first; the container's end chunk catches a file
//            cut at a chunk boundary.
//   strings  u32 length | bytes;  ids u64 hi | u64 lo;  SE3 qx qy qz qw tx ty tz;
//   matrices column-major doubles.
// Version 1 had the same records in a container of its own (u32 tags, a trailing CRC per chunk,
// a totals chunk last).
//
// Landmark backlinks are not stored: the keypoints' landmark ids are the one stored copy of each
// observation, and the backlinks are rebuilt while vertices load (landmarks come first). That
// makes a file with forward and backward links that disagree impossible, and saves 24 bytes per
// observation. Backlink order after a load is therefore vertex order, not the order before saving.
//
// The loader maps the file and decodes it chunk by chunk, releasing each chunk's pages after it,
// so its memory beyond the map is about one chunk; the writer holds one chunk's batch at a time.

#include <cstring>
#include <vector>

#include "shared/core/binary_container.h"

namespace longmap::map {
namespace {

constexpr core::ContainerFormat kFormat{"map", "\x89LONGMAP", kMapFormatVersion};
constexpr size_t kChunkTargetBytes = size_t{4} << 20;

constexpr const char* kMissionChunk = "mission";
constexpr const char* kLandmarksChunk = "landmarks";
constexpr const char* kVerticesChunk = "vertices";
constexpr const char* kEdgesChunk = "edges";

// --- encoding -------------------------------------------------------------------------------------

// The map's field types on top of the container's payload writer.
class Encoder : public core::PayloadWriter {
 public:
  template <typename Tag>
  void PutId(const Id<Tag>& id) {
    Put(id.hi());
    Put(id.lo());
  }
  void PutVector(const Eigen::Vector3d& v) { PutBytes(v.data(), 3 * sizeof(double)); }
  void PutPose(const core::SE3& T) {
    PutBytes(T.q().coeffs().data(), 4 * sizeof(double));  // Eigen's coeffs are x y z w
    PutBytes(T.t().data(), 3 * sizeof(double));
  }
  template <int N>
  void PutMatrix(const Eigen::Matrix<double, N, N>& m) { PutBytes(m.data(), N * N * sizeof(double)); }
};

// Batches records into chunks of about kChunkTargetBytes.
class ChunkBatcher {
 public:
  explicit ChunkBatcher(core::ContainerWriter* file) : file_(file) {}

  Encoder& encoder() { return payload_; }
  void BeginRecord() { ++records_; }
  // Writes the batch if it reached the target size (force: if it holds anything).
  core::Status MaybeFlush(const char* name, bool force = false) {
    if (records_ == 0 || (!force && payload_.buffer().size() < kChunkTargetBytes)) {
      return core::Status::Ok();
    }
    std::string& body = payload_.buffer();
    std::memcpy(body.data(), &records_, sizeof(records_));
    LONGMAP_RETURN_IF_ERROR(file_->WriteChunk(name, payload_.bytes()));
    StartBatch();
    return core::Status::Ok();
  }
  void StartBatch() {
    payload_.buffer().assign(sizeof(uint32_t), '\0');
    records_ = 0;
  }

 private:
  core::ContainerWriter* file_;
  Encoder payload_;
  uint32_t records_ = 0;
};

void EncodeMission(const Mission& m, Encoder* e) {
  e->PutId(m.id);
  e->PutString(m.name);
  e->Put(static_cast<uint8_t>(m.base_frame_known));
  e->PutPose(m.T_G_M);
  e->PutMatrix<6>(m.T_G_M_covariance);
  const sensors::Rig& rig = m.rig;
  e->PutString(rig.label);
  e->Put(static_cast<int64_t>(rig.time_offset_ns));
  e->PutString(rig.imu.label);
  e->Put(rig.imu.rate_hz);
  e->Put(rig.imu.gravity_mps2);
  e->Put(rig.imu.noise.accel_noise_density);
  e->Put(rig.imu.noise.accel_random_walk);
  e->Put(rig.imu.noise.gyro_noise_density);
  e->Put(rig.imu.noise.gyro_random_walk);
  e->Put(static_cast<uint32_t>(rig.cameras.size()));
  for (const sensors::RigCamera& c : rig.cameras) {
    e->PutString(c.label);
    e->PutString(sensors::CameraModelName(c.camera.type()));  // by name: enum order may change
    e->Put(static_cast<int32_t>(c.camera.width()));
    e->Put(static_cast<int32_t>(c.camera.height()));
    e->Put(static_cast<uint32_t>(c.camera.params().size()));
    e->PutBytes(c.camera.params().data(), c.camera.params().size() * sizeof(double));
    e->PutPose(c.T_I_C);
    e->Put(c.rate_hz);
  }
}

void EncodeLandmark(const Landmark& l, Encoder* e) {
  e->PutId(l.id);
  e->PutId(l.mission_id);
  e->PutVector(l.p_M);
  e->Put(static_cast<uint8_t>(l.quality));
  e->Put(static_cast<uint8_t>(l.covariance_M.has_value()));
  if (l.covariance_M) e->PutMatrix<3>(*l.covariance_M);
  e->Put(static_cast<uint32_t>(l.observations.size()));  // lets the loader reserve the backlinks
}

void EncodeVertex(const Vertex& v, Encoder* e) {
  e->PutId(v.id);
  e->PutId(v.mission_id);
  e->Put(static_cast<int64_t>(v.t_ns));
  e->PutPose(v.T_M_I);
  e->PutVector(v.v_M);
  e->PutVector(v.accel_bias);
  e->PutVector(v.gyro_bias);
  e->Put(static_cast<uint8_t>(v.T_W_I_ground_truth.has_value()));
  if (v.T_W_I_ground_truth) e->PutPose(*v.T_W_I_ground_truth);
  e->Put(static_cast<uint32_t>(v.frames.size()));
  for (const VisualFrame& f : v.frames) {
    const uint64_t n = f.size();
    e->Put(n);
    std::string& buf = e->buffer();
    const size_t start = buf.size();
    buf.resize(start + n * 5 * sizeof(double));
    auto* out = reinterpret_cast<double*>(buf.data() + start);
    for (const Keypoint& kp : f.keypoints) {
      *out++ = kp.uv_px.x();
      *out++ = kp.uv_px.y();
      *out++ = kp.scale_px;
      *out++ = kp.orientation_rad;
      *out++ = kp.uncertainty_px;
    }
    e->PutBytes(f.descriptors.data(), n * kDescriptorBytes);
    e->PutBytes(f.track_ids.data(), n * sizeof(int64_t));
    for (const LandmarkId& l : f.landmark_ids) e->PutId(l);
  }
}

void EncodeEdge(const Edge& edge, Encoder* e) {
  e->PutId(edge.id);
  e->PutId(edge.from);
  e->PutId(edge.to);
  e->Put(static_cast<uint8_t>(edge.type()));
  if (const auto* imu = std::get_if<ImuEdge>(&edge.data)) {
    e->Put(static_cast<uint64_t>(imu->samples.size()));
    for (const sensors::ImuSample& s : imu->samples) {
      e->Put(static_cast<int64_t>(s.t_ns));
      e->PutVector(s.accel_mps2);
      e->PutVector(s.gyro_radps);
    }
  } else if (const auto* rel = std::get_if<RelativePoseEdge>(&edge.data)) {
    e->PutPose(rel->T_A_B);
    e->PutMatrix<6>(rel->covariance);
  } else if (const auto* lc = std::get_if<LoopClosureEdge>(&edge.data)) {
    e->PutPose(lc->T_A_B);
    e->PutMatrix<6>(lc->covariance);
    e->Put(lc->switch_variable);
    e->Put(lc->switch_variance);
  }
}

// --- decoding -------------------------------------------------------------------------------------

// The map's field types on top of the container's payload reader; every read is bounds-checked
// and names the field it was reading.
class Decoder : public core::PayloadReader {
 public:
  using core::PayloadReader::PayloadReader;

  template <typename Tag>
  core::Status GetId(Id<Tag>* id, const char* field) {
    uint64_t hi = 0;
    uint64_t lo = 0;
    LONGMAP_RETURN_IF_ERROR(Get(&hi, field));
    LONGMAP_RETURN_IF_ERROR(Get(&lo, field));
    *id = Id<Tag>(hi, lo);
    return core::Status::Ok();
  }
  core::Status GetVector(Eigen::Vector3d* v, const char* field) {
    return Read(v->data(), 3 * sizeof(double), field);
  }
  core::Status GetPose(core::SE3* T, const char* field) {
    double q[4];
    Eigen::Vector3d t;
    LONGMAP_RETURN_IF_ERROR(Read(q, sizeof(q), field));
    LONGMAP_RETURN_IF_ERROR(GetVector(&t, field));
    const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
    // A zero or non-finite quaternion cannot be a rotation; normalizing it would give NaNs.
    if (!(quat.norm() > 0.5 && quat.norm() < 2.0)) return Error(field, "not a unit quaternion");
    *T = core::SE3(quat, t);
    return core::Status::Ok();
  }
  template <int N>
  core::Status GetMatrix(Eigen::Matrix<double, N, N>* m, const char* field) {
    return Read(m->data(), N * N * sizeof(double), field);
  }
  // The next n bytes in place; the caller has bounded n with GetCount.
  const uint8_t* TakeCounted(size_t n) {
    const uint8_t* p = nullptr;
    LONGMAP_CHECK(Take(n, "counted bytes", &p).ok(), "a count bounded by GetCount overran the chunk");
    return p;
  }
};

core::Status DecodeMission(Decoder* d, Map* map) {
  Mission m;
  LONGMAP_RETURN_IF_ERROR(d->GetId(&m.id, "mission.id"));
  LONGMAP_RETURN_IF_ERROR(d->GetString(&m.name, "mission.name"));
  LONGMAP_RETURN_IF_ERROR(d->GetFlag(&m.base_frame_known, "mission.base_frame_known"));
  LONGMAP_RETURN_IF_ERROR(d->GetPose(&m.T_G_M, "mission.T_G_M"));
  LONGMAP_RETURN_IF_ERROR(d->GetMatrix<6>(&m.T_G_M_covariance, "mission.T_G_M_covariance"));
  sensors::Rig& rig = m.rig;
  LONGMAP_RETURN_IF_ERROR(d->GetString(&rig.label, "rig.label"));
  LONGMAP_RETURN_IF_ERROR(d->Get(&rig.time_offset_ns, "rig.time_offset_ns"));
  LONGMAP_RETURN_IF_ERROR(d->GetString(&rig.imu.label, "imu.label"));
  LONGMAP_RETURN_IF_ERROR(d->Get(&rig.imu.rate_hz, "imu.rate_hz"));
  LONGMAP_RETURN_IF_ERROR(d->Get(&rig.imu.gravity_mps2, "imu.gravity_mps2"));
  LONGMAP_RETURN_IF_ERROR(d->Get(&rig.imu.noise.accel_noise_density, "imu.noise"));
  LONGMAP_RETURN_IF_ERROR(d->Get(&rig.imu.noise.accel_random_walk, "imu.noise"));
  LONGMAP_RETURN_IF_ERROR(d->Get(&rig.imu.noise.gyro_noise_density, "imu.noise"));
  LONGMAP_RETURN_IF_ERROR(d->Get(&rig.imu.noise.gyro_random_walk, "imu.noise"));
  uint32_t num_cameras = 0;
  LONGMAP_RETURN_IF_ERROR(d->Get(&num_cameras, "rig.cameras"));
  for (uint32_t c = 0; c < num_cameras; ++c) {
    std::string label;
    std::string model;
    int32_t width = 0;
    int32_t height = 0;
    uint64_t num_params = 0;
    uint32_t num_params32 = 0;
    LONGMAP_RETURN_IF_ERROR(d->GetString(&label, "camera.label"));
    LONGMAP_RETURN_IF_ERROR(d->GetString(&model, "camera.model"));
    LONGMAP_RETURN_IF_ERROR(d->Get(&width, "camera.width"));
    LONGMAP_RETURN_IF_ERROR(d->Get(&height, "camera.height"));
    LONGMAP_RETURN_IF_ERROR(d->Get(&num_params32, "camera.params"));
    num_params = num_params32;
    if (num_params > 64) return core::Corrupt("camera " + label + ": " + std::to_string(num_params) + " parameters");
    std::vector<double> params(num_params);
    LONGMAP_RETURN_IF_ERROR(d->Read(params.data(), num_params * sizeof(double), "camera.params"));
    core::SE3 T_I_C;
    double rate_hz = 0.0;
    LONGMAP_RETURN_IF_ERROR(d->GetPose(&T_I_C, "camera.T_I_C"));
    LONGMAP_RETURN_IF_ERROR(d->Get(&rate_hz, "camera.rate_hz"));
    const auto type = sensors::CameraModelFromName(model);
    if (!type.ok()) return type.status().WithContext("camera " + label);
    auto camera = sensors::Camera::Create(*type, width, height, std::move(params));
    if (!camera.ok()) return camera.status().WithContext("camera " + label);
    rig.cameras.push_back(sensors::RigCamera{label, std::move(camera).value(), T_I_C, rate_hz});
  }
  return map->AddMission(std::move(m));
}

// `observation_budget`: observations the rest of the file can still hold (each costs at least
// its 16-byte landmark id in a vertex), so that reserving for the backlinks is bounded by the
// file's size, whatever the counts say.
core::Status DecodeLandmark(Decoder* d, Map* map, uint64_t* observation_budget) {
  Landmark l;
  uint8_t quality = 0;
  bool has_covariance = false;
  LONGMAP_RETURN_IF_ERROR(d->GetId(&l.id, "landmark.id"));
  LONGMAP_RETURN_IF_ERROR(d->GetId(&l.mission_id, "landmark.mission_id"));
  LONGMAP_RETURN_IF_ERROR(d->GetVector(&l.p_M, "landmark.p_M"));
  LONGMAP_RETURN_IF_ERROR(d->Get(&quality, "landmark.quality"));
  if (quality > static_cast<uint8_t>(LandmarkQuality::kGood)) {
    return core::Corrupt("landmark " + l.id.Hex() + ": quality " + std::to_string(quality));
  }
  l.quality = static_cast<LandmarkQuality>(quality);
  LONGMAP_RETURN_IF_ERROR(d->GetFlag(&has_covariance, "landmark.has_covariance"));
  if (has_covariance) {
    Eigen::Matrix3d cov;
    LONGMAP_RETURN_IF_ERROR(d->GetMatrix<3>(&cov, "landmark.covariance"));
    l.covariance_M = cov;
  }
  uint32_t num_observations = 0;
  LONGMAP_RETURN_IF_ERROR(d->Get(&num_observations, "landmark.observations"));
  if (num_observations > *observation_budget) {
    return core::Corrupt("landmark " + l.id.Hex() + ": " + std::to_string(num_observations) +
                         " observations, more than the file can hold");
  }
  *observation_budget -= num_observations;
  const LandmarkId id = l.id;
  LONGMAP_RETURN_IF_ERROR(map->AddLandmark(std::move(l)));
  map->MutableLandmark(id).observations.reserve(num_observations);
  return core::Status::Ok();
}

core::Status DecodeVertex(Decoder* d, Map* map) {
  Vertex v;
  bool has_ground_truth = false;
  uint32_t num_frames = 0;
  LONGMAP_RETURN_IF_ERROR(d->GetId(&v.id, "vertex.id"));
  LONGMAP_RETURN_IF_ERROR(d->GetId(&v.mission_id, "vertex.mission_id"));
  LONGMAP_RETURN_IF_ERROR(d->Get(&v.t_ns, "vertex.t_ns"));
  LONGMAP_RETURN_IF_ERROR(d->GetPose(&v.T_M_I, "vertex.T_M_I"));
  LONGMAP_RETURN_IF_ERROR(d->GetVector(&v.v_M, "vertex.v_M"));
  LONGMAP_RETURN_IF_ERROR(d->GetVector(&v.accel_bias, "vertex.accel_bias"));
  LONGMAP_RETURN_IF_ERROR(d->GetVector(&v.gyro_bias, "vertex.gyro_bias"));
  LONGMAP_RETURN_IF_ERROR(d->GetFlag(&has_ground_truth, "vertex.has_ground_truth"));
  if (has_ground_truth) {
    core::SE3 T;
    LONGMAP_RETURN_IF_ERROR(d->GetPose(&T, "vertex.T_W_I_ground_truth"));
    v.T_W_I_ground_truth = T;
  }
  LONGMAP_RETURN_IF_ERROR(d->Get(&num_frames, "vertex.frames"));
  if (num_frames > 64) return core::Corrupt("vertex " + v.id.Hex() + ": " + std::to_string(num_frames) + " frames");
  v.frames.resize(num_frames);
  constexpr size_t kBytesPerKeypoint = 5 * sizeof(double) + kDescriptorBytes + sizeof(int64_t) + 16;
  for (VisualFrame& f : v.frames) {
    uint64_t n = 0;
    LONGMAP_RETURN_IF_ERROR(d->GetCount(&n, kBytesPerKeypoint, "frame.keypoints"));
    // Built with reserve + append: resize would zero-fill what is overwritten right after.
    const uint8_t* in = d->TakeCounted(n * 5 * sizeof(double));
    f.keypoints.reserve(n);
    for (uint64_t k = 0; k < n; ++k) {
      double values[5];
      std::memcpy(values, in + k * sizeof(values), sizeof(values));
      f.keypoints.push_back({Eigen::Vector2d(values[0], values[1]), values[2], values[3], values[4]});
    }
    const uint8_t* descriptors = d->TakeCounted(n * kDescriptorBytes);
    f.descriptors.assign(descriptors, descriptors + n * kDescriptorBytes);
    f.track_ids.resize(n);
    std::memcpy(f.track_ids.data(), d->TakeCounted(n * sizeof(int64_t)), n * sizeof(int64_t));
    const uint8_t* ids = d->TakeCounted(n * 16);
    f.landmark_ids.reserve(n);
    for (uint64_t k = 0; k < n; ++k) {
      uint64_t hi = 0;
      uint64_t lo = 0;
      std::memcpy(&hi, ids + 16 * k, 8);
      std::memcpy(&lo, ids + 16 * k + 8, 8);
      f.landmark_ids.emplace_back(hi, lo);
    }
  }
  return map->AddVertex(std::move(v));
}

core::Status DecodeEdge(Decoder* d, Map* map) {
  Edge e;
  uint8_t type = 0;
  LONGMAP_RETURN_IF_ERROR(d->GetId(&e.id, "edge.id"));
  LONGMAP_RETURN_IF_ERROR(d->GetId(&e.from, "edge.from"));
  LONGMAP_RETURN_IF_ERROR(d->GetId(&e.to, "edge.to"));
  LONGMAP_RETURN_IF_ERROR(d->Get(&type, "edge.type"));
  switch (static_cast<EdgeType>(type)) {
    case EdgeType::kImu: {
      ImuEdge imu;
      uint64_t n = 0;
      LONGMAP_RETURN_IF_ERROR(d->GetCount(&n, 7 * sizeof(double), "imu.samples"));
      imu.samples.resize(n);
      for (sensors::ImuSample& s : imu.samples) {
        LONGMAP_RETURN_IF_ERROR(d->Get(&s.t_ns, "imu.t_ns"));
        LONGMAP_RETURN_IF_ERROR(d->GetVector(&s.accel_mps2, "imu.accel"));
        LONGMAP_RETURN_IF_ERROR(d->GetVector(&s.gyro_radps, "imu.gyro"));
      }
      e.data = std::move(imu);
      break;
    }
    case EdgeType::kRelativePose: {
      RelativePoseEdge rel;
      LONGMAP_RETURN_IF_ERROR(d->GetPose(&rel.T_A_B, "relative_pose.T_A_B"));
      LONGMAP_RETURN_IF_ERROR(d->GetMatrix<6>(&rel.covariance, "relative_pose.covariance"));
      e.data = rel;
      break;
    }
    case EdgeType::kLoopClosure: {
      LoopClosureEdge lc;
      LONGMAP_RETURN_IF_ERROR(d->GetPose(&lc.T_A_B, "loop_closure.T_A_B"));
      LONGMAP_RETURN_IF_ERROR(d->GetMatrix<6>(&lc.covariance, "loop_closure.covariance"));
      LONGMAP_RETURN_IF_ERROR(d->Get(&lc.switch_variable, "loop_closure.switch_variable"));
      LONGMAP_RETURN_IF_ERROR(d->Get(&lc.switch_variance, "loop_closure.switch_variance"));
      e.data = lc;
      break;
    }
    default:
      return core::Corrupt("edge " + e.id.Hex() + ": unknown type " + std::to_string(type));
  }
  return map->AddEdge(std::move(e));
}

core::Status LoadInto(const core::ContainerReader& file, Map* map, core::ProgressReporter* progress) {
  // Chunks in the order the writer puts them.
  const char* const order[] = {kMissionChunk, kLandmarksChunk, kVerticesChunk, kEdgesChunk};
  size_t phase = 0;
  uint64_t observation_budget = file.file()->size() / 16;
  for (size_t i = 0; i < file.num_chunks(); ++i) {
    const std::string& name = file.chunk(i).name;
    size_t chunk_phase = std::size(order);
    for (size_t p = 0; p < std::size(order); ++p) {
      if (name == order[p]) chunk_phase = p;
    }
    if (chunk_phase == std::size(order)) return core::Corrupt(file.Where(i) + ": unknown chunk type");
    if (chunk_phase < phase) return core::Corrupt(file.Where(i) + ": out of order");
    phase = chunk_phase;
    LONGMAP_ASSIGN_OR_RETURN(const std::span<const uint8_t> payload, file.Payload(i));
    Decoder d(payload, "");
    core::Status status;
    if (name == kMissionChunk) {
      status = DecodeMission(&d, map);
    } else {
      uint32_t records = 0;
      status = d.Get(&records, "record count");
      for (uint32_t r = 0; status.ok() && r < records; ++r) {
        if (name == kLandmarksChunk) status = DecodeLandmark(&d, map, &observation_budget);
        if (name == kVerticesChunk) status = DecodeVertex(&d, map);
        if (name == kEdgesChunk) status = DecodeEdge(&d, map);
      }
      if (status.ok() && name == kVerticesChunk && progress != nullptr) progress->Add(records);
    }
    if (status.ok()) status = d.Finish();
    if (!status.ok()) return status.WithContext(file.Where(i));
    file.Release(i);
  }
  return core::Status::Ok();
}

}  // namespace

core::Status SaveMap(const Map& map, const std::string& path, core::ProgressReporter* progress) {
  LONGMAP_ASSIGN_OR_RETURN(core::ContainerWriter file, core::ContainerWriter::Open(path, kFormat));
  for (const MissionId& id : map.mission_ids()) {
    Encoder e;
    EncodeMission(map.mission(id), &e);
    LONGMAP_RETURN_IF_ERROR(file.WriteChunk(kMissionChunk, e.bytes()));
  }
  ChunkBatcher chunks(&file);
  chunks.StartBatch();
  for (const auto& [id, landmark] : map.landmarks()) {
    chunks.BeginRecord();
    EncodeLandmark(landmark, &chunks.encoder());
    LONGMAP_RETURN_IF_ERROR(chunks.MaybeFlush(kLandmarksChunk));
  }
  LONGMAP_RETURN_IF_ERROR(chunks.MaybeFlush(kLandmarksChunk, /*force=*/true));
  for (const MissionId& mission_id : map.mission_ids()) {
    for (const VertexId& id : map.MissionVertices(mission_id)) {
      chunks.BeginRecord();
      EncodeVertex(map.vertex(id), &chunks.encoder());
      LONGMAP_RETURN_IF_ERROR(chunks.MaybeFlush(kVerticesChunk));
      if (progress != nullptr) progress->Add();
    }
  }
  LONGMAP_RETURN_IF_ERROR(chunks.MaybeFlush(kVerticesChunk, /*force=*/true));
  for (const auto& [id, edge] : map.edges()) {
    chunks.BeginRecord();
    EncodeEdge(edge, &chunks.encoder());
    LONGMAP_RETURN_IF_ERROR(chunks.MaybeFlush(kEdgesChunk));
  }
  LONGMAP_RETURN_IF_ERROR(chunks.MaybeFlush(kEdgesChunk, /*force=*/true));
  return file.Commit();
}

core::Expected<Map> LoadMap(const std::string& path, core::ProgressReporter* progress) {
  LONGMAP_ASSIGN_OR_RETURN(const core::ContainerReader file,
                           core::ContainerReader::Open(path, kFormat, core::MappedFile::Access::kSequential));
  Map map;
  LONGMAP_RETURN_IF_ERROR(LoadInto(file, &map, progress));
  return map;
}

}  // namespace longmap::map

#include "shared/map/storage.h"

// Format, version 1. All integers and IEEE-754 doubles little-endian.
//
//   header   8 bytes magic "\x89LONGMAP" | u32 version | u32 crc32(magic, version)
//   chunk    u32 tag | u64 payload bytes | payload | u32 crc32(tag, size, payload)
//   chunks   'MISS' one mission each, then 'LMRK' landmarks (with their observation count, a
//            reservation hint), 'VERT' vertices (each mission's in
//            time order), 'EDGE' edges, each batched up to ~4 MiB with a u32 record count
//            first; 'END ' last, holding the totals (missions, vertices, landmarks, edges,
//            observations) so that a file cut at a chunk boundary is still caught. Nothing may
//            follow 'END '.
//   strings  u32 length | bytes;  ids u64 hi | u64 lo;  SE3 qx qy qz qw tx ty tz;
//   matrices column-major doubles.
//
// Landmark backlinks are not stored: the keypoints' landmark ids are the one stored copy of each
// observation, and the backlinks are rebuilt while vertices load (landmarks come first). That
// makes a file with forward and backward links that disagree impossible, and saves 24 bytes per
// observation. Backlink order after a load is therefore vertex order, not the order before saving.
//
// Why a hand-written chunked binary rather than a serialization library from Debian: protobuf
// (what maplab uses) caps a message at 2 GiB, so a paper-scale map must be split by hand anyway,
// and it parses repeated fields element by element; here keypoint, track and descriptor arrays are
// written and read as blocks (memcpy speed), memory stays bounded by one chunk while streaming,
// and a per-chunk CRC names the damaged chunk. CRC-32 (zlib, already pulled in by OpenCV) detects
// every burst error up to 32 bits and other corruption with probability 1 - 2^-32, at GB/s.

#include <zlib.h>

#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "shared/core/atomic_file.h"

namespace longmap::map {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the map format is little-endian and is read and written by memcpy");

constexpr char kMagic[8] = {'\x89', 'L', 'O', 'N', 'G', 'M', 'A', 'P'};
constexpr size_t kHeaderBytes = 16;
constexpr size_t kChunkHeaderBytes = 12;  // tag + size
constexpr size_t kChunkTargetBytes = size_t{4} << 20;
constexpr uint64_t kMaxChunkBytes = uint64_t{1} << 32;  // a reader's sanity bound, far above 4 MiB

constexpr uint32_t Tag(const char (&s)[5]) {
  return static_cast<uint32_t>(static_cast<uint8_t>(s[0])) |
         static_cast<uint32_t>(static_cast<uint8_t>(s[1])) << 8 |
         static_cast<uint32_t>(static_cast<uint8_t>(s[2])) << 16 |
         static_cast<uint32_t>(static_cast<uint8_t>(s[3])) << 24;
}
constexpr uint32_t kTagMission = Tag("MISS");
constexpr uint32_t kTagLandmarks = Tag("LMRK");
constexpr uint32_t kTagVertices = Tag("VERT");
constexpr uint32_t kTagEdges = Tag("EDGE");
constexpr uint32_t kTagEnd = Tag("END ");

std::string TagName(uint32_t tag) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((tag >> (8 * i)) & 0xff);
    s += (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  return s;
}

uint32_t Crc(uint32_t crc, const void* data, size_t size) {
  const auto* p = static_cast<const Bytef*>(data);
  while (size > 0) {  // zlib takes uInt lengths
    const uInt n = static_cast<uInt>(std::min<size_t>(size, 1u << 30));
    crc = static_cast<uint32_t>(crc32(crc, p, n));
    p += n;
    size -= n;
  }
  return crc;
}

// --- encoding -------------------------------------------------------------------------------------

class Encoder {
 public:
  template <typename T>
  void Put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    buf_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void PutBytes(const void* data, size_t size) { buf_.append(static_cast<const char*>(data), size); }
  void PutString(const std::string& s) {
    Put(static_cast<uint32_t>(s.size()));
    PutBytes(s.data(), s.size());
  }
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

  std::string& buffer() { return buf_; }

 private:
  std::string buf_;
};

// Batches records into chunks and writes them with their checksums.
class ChunkWriter {
 public:
  explicit ChunkWriter(core::AtomicFileWriter* file) : file_(file) {}

  Encoder& encoder() { return payload_; }
  void BeginRecord() { ++records_; }
  // Writes the batch if it reached the target size (force: if it holds anything).
  core::Status MaybeFlush(uint32_t tag, bool force = false) {
    if (records_ == 0 || (!force && payload_.buffer().size() < kChunkTargetBytes)) {
      return core::Status::Ok();
    }
    std::string& body = payload_.buffer();
    std::memcpy(body.data(), &records_, sizeof(records_));
    LONGMAP_RETURN_IF_ERROR(WriteChunk(tag, body));
    body.assign(sizeof(uint32_t), '\0');
    records_ = 0;
    return core::Status::Ok();
  }
  void StartBatch() { payload_.buffer().assign(sizeof(uint32_t), '\0'); records_ = 0; }

  core::Status WriteChunk(uint32_t tag, const std::string& payload) {
    char header[kChunkHeaderBytes];
    const uint64_t size = payload.size();
    std::memcpy(header, &tag, 4);
    std::memcpy(header + 4, &size, 8);
    uint32_t crc = Crc(0, header, sizeof(header));
    crc = Crc(crc, payload.data(), payload.size());
    LONGMAP_RETURN_IF_ERROR(file_->Write(header, sizeof(header)));
    LONGMAP_RETURN_IF_ERROR(file_->Write(payload));
    return file_->Write(&crc, sizeof(crc));
  }

 private:
  core::AtomicFileWriter* file_;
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

// Reads a chunk payload; every read is bounds-checked and names the field it was reading.
class Decoder {
 public:
  Decoder(const char* data, size_t size) : data_(data), size_(size) {}

  core::Status Read(void* out, size_t n, const char* field) {
    if (n > size_ - pos_) return Truncated(field);
    std::memcpy(out, data_ + pos_, n);
    pos_ += n;
    return core::Status::Ok();
  }
  template <typename T>
  core::Status Get(T* out, const char* field) {
    return Read(out, sizeof(T), field);
  }
  // A count of items of at least `min_item_bytes` each: rejected before any allocation if the
  // rest of the chunk cannot hold that many.
  core::Status GetCount(uint64_t* n, size_t min_item_bytes, const char* field) {
    LONGMAP_RETURN_IF_ERROR(Get(n, field));
    if (*n > (size_ - pos_) / std::max<size_t>(min_item_bytes, 1)) {
      return core::Corrupt(std::string("field '") + field + "': count " + std::to_string(*n) +
                           " exceeds the chunk");
    }
    return core::Status::Ok();
  }
  core::Status GetString(std::string* s, const char* field) {
    uint32_t n = 0;
    LONGMAP_RETURN_IF_ERROR(Get(&n, field));
    if (n > size_ - pos_) return Truncated(field);
    s->assign(data_ + pos_, n);
    pos_ += n;
    return core::Status::Ok();
  }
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
    if (!(quat.norm() > 0.5 && quat.norm() < 2.0)) {
      return core::Corrupt(std::string("field '") + field + "': not a unit quaternion");
    }
    *T = core::SE3(quat, t);
    return core::Status::Ok();
  }
  template <int N>
  core::Status GetMatrix(Eigen::Matrix<double, N, N>* m, const char* field) {
    return Read(m->data(), N * N * sizeof(double), field);
  }
  core::Status GetFlag(bool* flag, const char* field) {
    uint8_t b = 0;
    LONGMAP_RETURN_IF_ERROR(Get(&b, field));
    if (b > 1) return core::Corrupt(std::string("field '") + field + "': flag " + std::to_string(b));
    *flag = b == 1;
    return core::Status::Ok();
  }
  const char* Take(size_t n) {  // caller has bounds-checked n with GetCount
    const char* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  bool AtEnd() const { return pos_ == size_; }

 private:
  core::Status Truncated(const char* field) const {
    return core::Corrupt(std::string("record truncated reading '") + field + "'");
  }
  const char* data_;
  size_t size_;
  size_t pos_ = 0;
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
    const char* in = d->Take(n * 5 * sizeof(double));
    f.keypoints.reserve(n);
    for (uint64_t k = 0; k < n; ++k) {
      double values[5];
      std::memcpy(values, in + k * sizeof(values), sizeof(values));
      f.keypoints.push_back({Eigen::Vector2d(values[0], values[1]), values[2], values[3], values[4]});
    }
    const auto* descriptors = reinterpret_cast<const uint8_t*>(d->Take(n * kDescriptorBytes));
    f.descriptors.assign(descriptors, descriptors + n * kDescriptorBytes);
    f.track_ids.resize(n);
    std::memcpy(f.track_ids.data(), d->Take(n * sizeof(int64_t)), n * sizeof(int64_t));
    const char* ids = d->Take(n * 16);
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

// A FILE* that closes itself.
struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

core::Status ReadExact(std::FILE* file, void* out, size_t n) {
  return std::fread(out, 1, n, file) == n ? core::Status::Ok()
                                          : core::IoError(std::string("read failed: ") + std::strerror(errno));
}

core::Status LoadInto(std::FILE* file, uint64_t file_size, Map* map,
                      core::ProgressReporter* progress) {
  // Header.
  if (file_size < kHeaderBytes) {
    return core::Corrupt("truncated: " + std::to_string(file_size) + " bytes, shorter than a map header");
  }
  char header[kHeaderBytes];
  LONGMAP_RETURN_IF_ERROR(ReadExact(file, header, sizeof(header)));
  if (std::memcmp(header, kMagic, sizeof(kMagic)) != 0) {
    return core::ParseError("not a longmap map file (bad magic)");
  }
  uint32_t version = 0;
  uint32_t header_crc = 0;
  std::memcpy(&version, header + 8, 4);
  std::memcpy(&header_crc, header + 12, 4);
  if (Crc(0, header, 12) != header_crc) return core::Corrupt("header checksum mismatch");
  if (version != kMapFormatVersion) {
    return core::Unsupported("version " + std::to_string(version) + " not supported (this build reads version " +
                             std::to_string(kMapFormatVersion) + ")");
  }

  // Chunks, in the order the writer puts them.
  const uint32_t order[] = {kTagMission, kTagLandmarks, kTagVertices, kTagEdges, kTagEnd};
  int phase = 0;
  uint64_t offset = kHeaderBytes;
  std::vector<char> payload;
  uint64_t observation_budget = file_size / 16;
  while (true) {
    if (offset == file_size) return core::Corrupt("truncated: no end chunk after offset " + std::to_string(offset));
    if (file_size - offset < kChunkHeaderBytes + 4) {
      return core::Corrupt("truncated: " + std::to_string(file_size - offset) + " bytes at offset " +
                           std::to_string(offset) + ", too few for a chunk");
    }
    char chunk_header[kChunkHeaderBytes];
    LONGMAP_RETURN_IF_ERROR(ReadExact(file, chunk_header, sizeof(chunk_header)));
    uint32_t tag = 0;
    uint64_t size = 0;
    std::memcpy(&tag, chunk_header, 4);
    std::memcpy(&size, chunk_header + 4, 8);
    const std::string where = "chunk '" + TagName(tag) + "' at offset " + std::to_string(offset);
    if (size > kMaxChunkBytes || size > file_size - offset - kChunkHeaderBytes - 4) {
      return core::Corrupt(where + ": size " + std::to_string(size) + " runs past the end of the file (truncated?)");
    }
    payload.resize(size + 4);
    LONGMAP_RETURN_IF_ERROR(ReadExact(file, payload.data(), payload.size()));
    uint32_t stored_crc = 0;
    std::memcpy(&stored_crc, payload.data() + size, 4);
    const uint32_t crc = Crc(Crc(0, chunk_header, sizeof(chunk_header)), payload.data(), size);
    if (crc != stored_crc) return core::Corrupt(where + ": checksum mismatch");

    int tag_phase = -1;
    for (int i = 0; i < 5; ++i) {
      if (order[i] == tag) tag_phase = i;
    }
    if (tag_phase < 0) return core::Corrupt(where + ": unknown chunk type");
    if (tag_phase < phase) {
      return core::Corrupt(where + ": out of order");
    }
    phase = tag_phase;
    offset += kChunkHeaderBytes + size + 4;

    Decoder d(payload.data(), size);
    core::Status status;
    if (tag == kTagEnd) {
      uint64_t totals[5];
      status = d.Read(totals, sizeof(totals), "end.totals");
      if (status.ok()) {
        const uint64_t actual[5] = {map->num_missions(), map->num_vertices(), map->num_landmarks(),
                                    map->num_edges(), map->num_observations()};
        for (int i = 0; i < 5; ++i) {
          if (totals[i] != actual[i]) {
            status = core::Corrupt("the end chunk's totals disagree with the chunks read (truncated?)");
          }
        }
      }
      if (status.ok() && !d.AtEnd()) status = core::Corrupt("trailing bytes in the chunk");
      if (status.ok() && offset != file_size) {
        return core::Corrupt("trailing bytes after the end chunk at offset " + std::to_string(offset));
      }
      if (!status.ok()) return status.WithContext(where);
      return core::Status::Ok();
    }
    if (tag == kTagMission) {
      status = DecodeMission(&d, map);
    } else {
      uint32_t records = 0;
      status = d.Get(&records, "record count");
      for (uint32_t r = 0; status.ok() && r < records; ++r) {
        if (tag == kTagLandmarks) status = DecodeLandmark(&d, map, &observation_budget);
        if (tag == kTagVertices) status = DecodeVertex(&d, map);
        if (tag == kTagEdges) status = DecodeEdge(&d, map);
      }
      if (status.ok() && tag == kTagVertices && progress != nullptr) progress->Add(records);
    }
    if (status.ok() && !d.AtEnd()) status = core::Corrupt("trailing bytes in the chunk");
    if (!status.ok()) return status.WithContext(where);
  }
}

}  // namespace

core::Status SaveMap(const Map& map, const std::string& path, core::ProgressReporter* progress) {
  auto opened = core::AtomicFileWriter::Open(path);
  if (!opened.ok()) return opened.status();
  core::AtomicFileWriter& file = *opened;

  char header[kHeaderBytes];
  std::memcpy(header, kMagic, sizeof(kMagic));
  std::memcpy(header + 8, &kMapFormatVersion, 4);
  const uint32_t header_crc = Crc(0, header, 12);
  std::memcpy(header + 12, &header_crc, 4);
  LONGMAP_RETURN_IF_ERROR(file.Write(header, sizeof(header)));

  ChunkWriter chunks(&file);
  for (const MissionId& id : map.mission_ids()) {
    Encoder e;
    EncodeMission(map.mission(id), &e);
    LONGMAP_RETURN_IF_ERROR(chunks.WriteChunk(kTagMission, e.buffer()));
  }
  chunks.StartBatch();
  for (const auto& [id, landmark] : map.landmarks()) {
    chunks.BeginRecord();
    EncodeLandmark(landmark, &chunks.encoder());
    LONGMAP_RETURN_IF_ERROR(chunks.MaybeFlush(kTagLandmarks));
  }
  LONGMAP_RETURN_IF_ERROR(chunks.MaybeFlush(kTagLandmarks, /*force=*/true));
  for (const MissionId& mission_id : map.mission_ids()) {
    for (const VertexId& id : map.MissionVertices(mission_id)) {
      chunks.BeginRecord();
      EncodeVertex(map.vertex(id), &chunks.encoder());
      LONGMAP_RETURN_IF_ERROR(chunks.MaybeFlush(kTagVertices));
      if (progress != nullptr) progress->Add();
    }
  }
  LONGMAP_RETURN_IF_ERROR(chunks.MaybeFlush(kTagVertices, /*force=*/true));
  for (const auto& [id, edge] : map.edges()) {
    chunks.BeginRecord();
    EncodeEdge(edge, &chunks.encoder());
    LONGMAP_RETURN_IF_ERROR(chunks.MaybeFlush(kTagEdges));
  }
  LONGMAP_RETURN_IF_ERROR(chunks.MaybeFlush(kTagEdges, /*force=*/true));

  Encoder end;
  end.Put(static_cast<uint64_t>(map.num_missions()));
  end.Put(static_cast<uint64_t>(map.num_vertices()));
  end.Put(static_cast<uint64_t>(map.num_landmarks()));
  end.Put(static_cast<uint64_t>(map.num_edges()));
  end.Put(static_cast<uint64_t>(map.num_observations()));
  LONGMAP_RETURN_IF_ERROR(chunks.WriteChunk(kTagEnd, end.buffer()));
  const core::Status committed = file.Commit();
  if (!committed.ok()) return committed;
  return core::Status::Ok();
}

core::Expected<Map> LoadMap(const std::string& path, core::ProgressReporter* progress) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) return core::NotFound(path + ": cannot open map file: " + std::strerror(errno));
  if (std::fseek(file.get(), 0, SEEK_END) != 0) return core::IoError(path + ": cannot seek");
  const long size = std::ftell(file.get());
  if (size < 0) return core::IoError(path + ": cannot tell size (not a regular file?)");
  std::rewind(file.get());
  Map map;
  const core::Status status = LoadInto(file.get(), static_cast<uint64_t>(size), &map, progress);
  if (!status.ok()) return status.WithContext(path);
  return map;
}

}  // namespace longmap::map

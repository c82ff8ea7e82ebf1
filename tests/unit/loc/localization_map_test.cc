// The localization map: selection from a map::Map (good landmarks with enough observers only), an
// exact save/load round trip, every kind of damage rejected with its message, and a keyframe's own
// keypoints localizing at that keyframe's pose.

#include "shared/loc/localization_map.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include <gtest/gtest.h>

#include <zlib.h>

#include "shared/core/atomic_file.h"
#include "shared/core/binary_container.h"
#include "shared/loc/localizer.h"
#include "tests/unit/map/synthetic_map.h"

namespace longmap::loc {
namespace {

// The chunks of a localization map, in file order (localization_map_io.cc).
constexpr size_t kNumChunks = 18;
constexpr const char* kChunkNames[kNumChunks] = {
    "header", "projection", "codebook_1", "codebook_2", "cell_offsets", "descriptors", "observations",
    "landmarks", "keyframes", "projected", "p_G_landmarks", "landmark_ids", "kf_vertex_ids",
    "kf_mission_ids", "kf_t_ns", "kf_T_G_I", "kf_T_W_I", "kf_has_gt"};

class LocalizationMapTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    map::IdGenerator ids(5);
    testing::SyntheticMapOptions options;
    options.vertices_per_mission = 60;
    options.landmarks_per_m = 30.0;
    synthetic_ = new testing::SyntheticMap(testing::BuildSyntheticMap(options, &ids));
    // Every 5th landmark (in id order, deterministic) is bad, the rest good.
    std::vector<map::LandmarkId> landmark_ids;
    for (const auto& [id, landmark] : synthetic_->map.landmarks()) landmark_ids.push_back(id);
    std::sort(landmark_ids.begin(), landmark_ids.end());
    for (size_t i = 0; i < landmark_ids.size(); ++i) {
      synthetic_->map.MutableLandmark(landmark_ids[i]).quality =
          i % 5 == 0 ? map::LandmarkQuality::kBad : map::LandmarkQuality::kGood;
    }
    auto tracks = CollectTrackDescriptors(synthetic_->map, LocalizationMapOptions{});
    ASSERT_TRUE(tracks.ok()) << tracks.status().ToString();
    auto projection = DescriptorProjection::Train(tracks->descriptors, tracks->track_ids, ProjectionTrainingOptions{});
    ASSERT_TRUE(projection.ok()) << projection.status().ToString();
    projection_ = new DescriptorProjection(std::move(projection).value());
  }
  static void TearDownTestSuite() {
    delete synthetic_;
    delete projection_;
  }

  std::string TempPath(const std::string& name) const {
    return (std::filesystem::temp_directory_path() / ("locmap_test_" + name)).string();
  }
  // Saves a fresh export and returns its bytes.
  std::string SavedBytes(const std::string& path) const {
    auto built = BuildLocalizationMap(synthetic_->map, *projection_, LocalizationMapOptions{});
    EXPECT_TRUE(built.ok()) << built.status().ToString();
    EXPECT_TRUE(SaveLocalizationMap(*built, path).ok());
    return core::ReadFileToString(path).value();
  }
  // The chunks of the saved file at `path`, read with the container's own reader.
  static std::vector<core::ChunkInfo> Chunks(const std::string& path) {
    std::vector<core::ChunkInfo> chunks;
    constexpr core::ContainerFormat kFormat{"localization map", "LMLOC\0\0\0", 2};
    auto reader = core::ContainerReader::Open(path, kFormat);
    EXPECT_TRUE(reader.ok()) << reader.status().ToString();
    for (size_t i = 0; reader.ok() && i < reader->num_chunks(); ++i) chunks.push_back(reader->chunk(i));
    return chunks;
  }
  static uint32_t Crc(const char* data, size_t size, uint32_t crc = 0) {
    return static_cast<uint32_t>(crc32(crc, reinterpret_cast<const Bytef*>(data), static_cast<uInt>(size)));
  }
  // Recomputes a chunk's CRC (over the first 28 bytes of its header and its payload): a
  // well-formed file with forged content.
  static void Reseal(std::string* bytes, const core::ChunkInfo& chunk) {
    const uint32_t crc = Crc(bytes->data() + chunk.payload_offset, chunk.payload_bytes,
                             Crc(bytes->data() + chunk.header_offset, 28));
    std::memcpy(bytes->data() + chunk.header_offset + 28, &crc, 4);
  }
  static std::string LoadError(const std::string& path, const std::string& bytes) {
    EXPECT_TRUE(core::WriteFileAtomically(path, bytes).ok());
    auto loaded = LoadLocalizationMap(path);
    EXPECT_FALSE(loaded.ok());
    return loaded.ok() ? std::string("loaded") : loaded.status().message();
  }

  static testing::SyntheticMap* synthetic_;
  static DescriptorProjection* projection_;
};
testing::SyntheticMap* LocalizationMapTest::synthetic_ = nullptr;
DescriptorProjection* LocalizationMapTest::projection_ = nullptr;

TEST_F(LocalizationMapTest, ExportsOnlyGoodLandmarksWithEnoughObservers) {
  const map::Map& m = synthetic_->map;
  LocalizationMapBuildSummary summary;
  auto built = BuildLocalizationMap(m, *projection_, LocalizationMapOptions{}, &summary);
  ASSERT_TRUE(built.ok()) << built.status().ToString();
  // The truth, counted independently from the map.
  size_t good_landmarks = 0, good_observations = 0, few = 0;
  for (const auto& [id, landmark] : m.landmarks()) {
    if (landmark.quality != map::LandmarkQuality::kGood) continue;
    if (landmark.observations.size() < 4) {
      ++few;
      continue;
    }
    ++good_landmarks;
    good_observations += landmark.observations.size();
  }
  ASSERT_GT(good_landmarks, 100u);
  EXPECT_EQ(built->num_landmarks(), good_landmarks);
  EXPECT_EQ(built->num_observations(), good_observations);
  EXPECT_EQ(built->num_keyframes(), m.num_vertices());
  EXPECT_EQ(built->num_keyframes_with_ground_truth(), m.num_vertices());
  EXPECT_EQ(summary.landmarks_kept, static_cast<int64_t>(good_landmarks));
  EXPECT_EQ(summary.landmarks_few_observers, static_cast<int64_t>(few));
  EXPECT_EQ(summary.landmarks_kept + summary.landmarks_bad_quality + summary.landmarks_few_observers +
                summary.landmarks_unanchored,
            static_cast<int64_t>(m.num_landmarks()));
  for (size_t l = 0; l < built->num_landmarks(); ++l) {
    const map::LandmarkId id = built->landmark_ids()[l];
    EXPECT_EQ(m.landmark(id).quality, map::LandmarkQuality::kGood);
    EXPECT_LT((built->p_G_landmarks()[l] - m.LandmarkPositionInGlobal(id)).norm(), 1e-12);
  }
  // Each index entry names the landmark and keyframe of a real observation with its descriptor.
  const MultiIndexArrays a = built->index().arrays();
  for (size_t e = 0; e < a.descriptors.size(); e += 97) {
    const LocalizationKeyframe& kf = built->keyframes()[a.keyframes[e]];
    const map::Landmark& landmark = m.landmark(built->landmark_ids()[a.landmarks[e]]);
    bool found = false;
    for (const map::Observation& o : landmark.observations) {
      if (o.vertex_id != kf.vertex_id) continue;
      const uint8_t* d = m.vertex(o.vertex_id).frames[o.camera_index].descriptor(o.keypoint_index);
      found |= std::memcmp(d, a.descriptors[e].bytes.data(), kDescriptorBytes) == 0;
    }
    EXPECT_TRUE(found) << "entry " << e;
  }
  // min_observers is applied on top of quality.
  LocalizationMapOptions strict;
  strict.min_observers = 12;
  auto fewer = BuildLocalizationMap(m, *projection_, strict);
  ASSERT_TRUE(fewer.ok());
  EXPECT_LT(fewer->num_landmarks(), built->num_landmarks());
  for (const map::LandmarkId& id : fewer->landmark_ids()) EXPECT_GE(m.landmark(id).observations.size(), 12u);
}

TEST_F(LocalizationMapTest, SkipsMissionsWithoutAKnownBaseFrame) {
  map::IdGenerator ids(9);
  testing::SyntheticMapOptions options;
  options.num_missions = 2;  // the generator anchors only mission 0
  options.vertices_per_mission = 20;
  testing::SyntheticMap two = testing::BuildSyntheticMap(options, &ids);
  LocalizationMapOptions loc_options;
  loc_options.good_landmarks_only = false;
  LocalizationMapBuildSummary summary;
  auto built = BuildLocalizationMap(two.map, *projection_, loc_options, &summary);
  ASSERT_TRUE(built.ok()) << built.status().ToString();
  const map::MissionId anchored = two.map.mission_ids()[0];
  ASSERT_TRUE(two.map.mission(anchored).base_frame_known);
  EXPECT_EQ(built->num_keyframes(), two.map.MissionVertices(anchored).size());
  for (const LocalizationKeyframe& kf : built->keyframes()) EXPECT_EQ(kf.mission_id, anchored);
  EXPECT_GT(summary.landmarks_unanchored, 0);
  for (const map::LandmarkId& id : built->landmark_ids()) EXPECT_EQ(two.map.landmark(id).mission_id, anchored);
}

TEST_F(LocalizationMapTest, RejectsInvalidOptionsAndEmptySelections) {
  LocalizationMapOptions options;
  options.min_observers = 0;
  EXPECT_EQ(options.Validate().message(), "localization map: min_observers must be >= 1, got 0");
  options.min_observers = 1000;
  auto empty = BuildLocalizationMap(synthetic_->map, *projection_, options);
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("no observation survives the selection"), std::string::npos)
      << empty.status().message();
}

TEST_F(LocalizationMapTest, SaveLoadRoundTripIsExact) {
  const std::string path = TempPath("roundtrip.loc");
  auto built = BuildLocalizationMap(synthetic_->map, *projection_, LocalizationMapOptions{});
  ASSERT_TRUE(built.ok());
  ASSERT_TRUE(SaveLocalizationMap(*built, path).ok());
  auto loaded = LoadLocalizationMap(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  ASSERT_EQ(loaded->num_landmarks(), built->num_landmarks());
  ASSERT_EQ(loaded->num_keyframes(), built->num_keyframes());
  ASSERT_EQ(loaded->num_observations(), built->num_observations());
  EXPECT_EQ(loaded->index().num_words(), built->index().num_words());
  EXPECT_EQ(loaded->projection().matrix(), built->projection().matrix());
  const MultiIndexArrays a = built->index().arrays(), b = loaded->index().arrays();
  auto same = [](auto x, auto y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size_bytes()) == 0;
  };
  EXPECT_TRUE(same(a.codebook_soa[0], b.codebook_soa[0]));
  EXPECT_TRUE(same(a.codebook_soa[1], b.codebook_soa[1]));
  EXPECT_TRUE(same(a.cell_offsets, b.cell_offsets));
  EXPECT_TRUE(same(a.descriptors, b.descriptors));
  EXPECT_TRUE(same(a.observations, b.observations));
  EXPECT_TRUE(same(a.landmarks, b.landmarks));
  EXPECT_TRUE(same(a.keyframes, b.keyframes));
  EXPECT_TRUE(same(a.projected, b.projected));
  EXPECT_EQ(loaded->landmark_ids(), built->landmark_ids());
  for (size_t l = 0; l < built->num_landmarks(); ++l) {
    EXPECT_EQ(loaded->p_G_landmarks()[l], built->p_G_landmarks()[l]);
  }
  for (size_t k = 0; k < built->num_keyframes(); ++k) {
    const LocalizationKeyframe &x = built->keyframes()[k], &y = loaded->keyframes()[k];
    EXPECT_EQ(x.vertex_id, y.vertex_id);
    EXPECT_EQ(x.mission_id, y.mission_id);
    EXPECT_EQ(x.t_ns, y.t_ns);
    EXPECT_LT(core::TranslationDistance(x.T_G_I, y.T_G_I), 1e-15);
    EXPECT_LT(core::RotationDistance(x.T_G_I, y.T_G_I), 1e-12);
    ASSERT_TRUE(y.T_W_I_ground_truth.has_value());
    EXPECT_LT(core::TranslationDistance(*x.T_W_I_ground_truth, *y.T_W_I_ground_truth), 1e-15);
  }
  // The loaded index answers queries exactly as the built one.
  std::vector<Descriptor> queries(a.descriptors.begin(), a.descriptors.begin() + 50);
  MultiIndexScratch scratch;
  std::vector<IndexMatch> ma, mb;
  built->index().Query(queries, MultiIndexQueryOptions{}, &scratch, &ma);
  loaded->index().Query(queries, MultiIndexQueryOptions{}, &scratch, &mb);
  ASSERT_EQ(ma.size(), mb.size());
  for (size_t i = 0; i < ma.size(); ++i) EXPECT_EQ(ma[i].observation, mb[i].observation);
  // The index outlives a move of the map that owns its mapping.
  LocalizationMap moved = std::move(loaded).value();
  mb.clear();
  moved.index().Query(queries, MultiIndexQueryOptions{}, &scratch, &mb);
  EXPECT_EQ(ma.size(), mb.size());
  std::filesystem::remove(path);
}

TEST_F(LocalizationMapTest, RejectsEveryKindOfDamageWithItsMessage) {
  const std::string path = TempPath("damaged.loc");
  const std::string good = SavedBytes(path);
  ASSERT_TRUE(LoadLocalizationMap(path).ok());

  auto missing = LoadLocalizationMap(path + ".missing");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), core::StatusCode::kNotFound);
  EXPECT_EQ(missing.status().message(), path + ".missing: cannot open localization map file: No such file or directory");

  const std::vector<core::ChunkInfo> chunks = Chunks(path);
  ASSERT_EQ(chunks.size(), kNumChunks);
  for (size_t c = 0; c < kNumChunks; ++c) EXPECT_EQ(chunks[c].name, kChunkNames[c]);
  auto chunk = [&](const std::string& name) {
    for (const core::ChunkInfo& c : chunks) {
      if (c.name == name) return c;
    }
    ADD_FAILURE() << "no chunk " << name;
    return core::ChunkInfo{};
  };

  EXPECT_EQ(LoadError(path, good.substr(0, 10)),
            path + ": 10 bytes, too short for a localization map file header (truncated file)");
  // Cut in the middle of the largest chunk.
  const core::ChunkInfo& cut = *std::max_element(chunks.begin(), chunks.end(), [](const auto& a, const auto& b) {
    return a.payload_bytes < b.payload_bytes;
  });
  const size_t cut_at = cut.payload_offset + cut.payload_bytes / 2;
  EXPECT_EQ(LoadError(path, good.substr(0, cut_at)),
            path + ": chunk '" + cut.name + "' at offset " + std::to_string(cut.header_offset) + ": " +
                std::to_string(cut.payload_bytes) + " bytes run past the end of the " + std::to_string(cut_at) +
                "-byte file (truncated file)");

  std::string bytes = good;
  bytes[0] = 'X';
  EXPECT_EQ(LoadError(path, bytes), path + ": not a localization map file (wrong magic)");

  bytes = good;
  const uint32_t version = 3;
  std::memcpy(bytes.data() + 8, &version, 4);
  const uint32_t header_crc = Crc(bytes.data(), 12);
  std::memcpy(bytes.data() + 12, &header_crc, 4);
  EXPECT_EQ(LoadError(path, bytes), path + ": localization map version 3 not supported, this build reads version 2");

  // One flipped bit in each chunk is caught by that chunk's checksum.
  for (const core::ChunkInfo& c : chunks) {
    bytes = good;
    ASSERT_GT(c.payload_bytes, 0u);
    bytes[c.payload_offset + c.payload_bytes / 2] ^= 0x10;
    EXPECT_EQ(LoadError(path, bytes), path + ": chunk '" + c.name + "' at offset " +
                                          std::to_string(c.header_offset) + ": checksum mismatch (corrupt file)");
  }

  // Forged files (checksums recomputed): the structural checks still reject them.
  auto forge = [&](const std::string& name, size_t element_offset, const void* value, size_t size) {
    std::string out = good;
    const core::ChunkInfo c = chunk(name);
    std::memcpy(out.data() + c.payload_offset + element_offset, value, size);
    Reseal(&out, c);
    return out;
  };

  ASSERT_TRUE(core::WriteFileAtomically(path, good).ok());
  auto built = LoadLocalizationMap(path);
  ASSERT_TRUE(built.ok()) << built.status().ToString();
  const uint32_t num_landmarks = static_cast<uint32_t>(built->num_landmarks());
  const uint32_t num_keyframes = static_cast<uint32_t>(built->num_keyframes());
  // A count that would size a table of 2^40 keyframes is refused before anything is allocated.
  const uint64_t many = uint64_t{1} << 40;
  EXPECT_EQ(LoadError(path, forge("header", 8, &many, 8)),
            path + ": counts beyond 2^32 (entries " + std::to_string(built->num_observations()) + ", landmarks " +
                std::to_string(num_landmarks) + ", keyframes " + std::to_string(many) + ")");
  EXPECT_EQ(LoadError(path, forge("landmarks", 4 * 3, &num_landmarks, 4)),
            path + ": chunk 'landmarks': entry 3: landmark " + std::to_string(num_landmarks) + " >= " +
                std::to_string(num_landmarks) + " landmarks");
  EXPECT_EQ(LoadError(path, forge("keyframes", 0, &num_keyframes, 4)),
            path + ": chunk 'keyframes': entry 0: keyframe " + std::to_string(num_keyframes) + " >= " +
                std::to_string(num_keyframes) + " keyframes");
  const uint32_t first_observation = built->index().arrays().observations[0];
  EXPECT_EQ(LoadError(path, forge("observations", 4, &first_observation, 4)),
            path + ": chunk 'observations': entry 1 names observation " + std::to_string(first_observation) +
                " a second time");
  const uint32_t huge = 0xFFFFFFF0u;
  EXPECT_EQ(LoadError(path, forge("cell_offsets", 4, &huge, 4)), path + ": chunk 'cell_offsets': decreasing at cell 1");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(LoadError(path, forge("p_G_landmarks", 3 * 8 * 2 + 8, &nan, 8)),
            path + ": chunk 'p_G_landmarks': landmark 2: non-finite position");
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(LoadError(path, forge("projected", 40, &inf, 4)), path + ": chunk 'projected': non-finite values");
  const double half = 0.5;
  EXPECT_EQ(LoadError(path, forge("kf_T_G_I", 56 * 4 + 24, &half, 8)),
            path + ": chunk 'kf_T_G_I': keyframe 4: not a finite pose with a unit quaternion");
  const uint8_t two = 2;
  EXPECT_EQ(LoadError(path, forge("kf_has_gt", 1, &two, 1)),
            path + ": chunk 'kf_has_gt': keyframe 1: 2, expected 0 or 1");
  const uint64_t zero_id[2] = {0, 0};
  EXPECT_EQ(LoadError(path, forge("landmark_ids", 0, zero_id, 16)),
            path + ": chunk 'landmark_ids': landmark 0: invalid (zero) id");
  std::filesystem::remove(path);
}

TEST_F(LocalizationMapTest, AKeyframesOwnKeypointsLocalizeAtItsPose) {
  const std::string path = TempPath("own.loc");
  SavedBytes(path);
  auto loaded = LoadLocalizationMap(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  const map::Map& m = synthetic_->map;
  const map::MissionId mission = m.mission_ids()[0];
  const sensors::RigCamera& camera = m.mission(mission).rig.cameras[0];
  LocalizerOptions options;
  auto localizer = Localizer::Create(&loaded->index(), loaded->p_G_landmarks(), options);
  ASSERT_TRUE(localizer.ok()) << localizer.status().ToString();
  int tested = 0;
  for (size_t i : {10u, 30u, 50u}) {
    const map::VertexId vertex_id = m.MissionVertices(mission)[i];
    const map::VisualFrame& frame = m.vertex(vertex_id).frames[0];
    std::vector<Eigen::Vector2d> pixels;
    std::vector<Descriptor> descriptors(frame.size());
    for (size_t k = 0; k < frame.size(); ++k) {
      pixels.push_back(frame.keypoints[k].uv_px);
      std::memcpy(descriptors[k].bytes.data(), frame.descriptor(k), kDescriptorBytes);
    }
    std::vector<Eigen::Vector3d> bearings;
    std::vector<uint8_t> valid;
    BearingsFromPixels(camera.camera, pixels, &bearings, &valid);
    LocalizationQuery query;
    query.bearings_C = bearings;
    query.descriptors = descriptors;
    query.focal_length_px = camera.camera.MeanFocalLength();
    query.T_I_C = camera.T_I_C;
    const LocalizationResult result = localizer->Localize(query);
    ASSERT_TRUE(result.localized()) << LocalizationStatusName(result.status);
    ASSERT_TRUE(result.T_G_I.has_value());
    // Noise-free keypoints of exact landmarks: the pose is recovered to numerical precision.
    EXPECT_LT(core::TranslationDistance(*result.T_G_I, m.T_G_I(vertex_id)), /*max_position_error_m=*/1e-6);
    EXPECT_LT(core::RotationDistance(*result.T_G_I, m.T_G_I(vertex_id)), /*max_rotation_error_rad=*/1e-6);
    EXPECT_GT(result.inliers.size(), 20u);
    ++tested;
  }
  EXPECT_EQ(tested, 3);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace longmap::loc

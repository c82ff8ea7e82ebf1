#pragma once

// The localization map: what longmapd loads to localize against a prior map, exported from a
// map::Map by `longmap export-loc`. It holds
//   - the selected landmarks (good quality, enough observers) with their positions in G,
//   - one entry per observation of them (a landmark seen in a keyframe): raw 512-bit descriptor,
//     projected descriptor, landmark and keyframe index (the covisibility structure), stored once,
//     inside the trained inverted multi-index (entries in cell order, each with its observation
//     index),
//   - the projection matrix and the two codebooks of the index,
//   - per keyframe (= map vertex): its ids, time, estimated T_G_I and, when the map has it, the
//     ground-truth T_W_I, so that evaluation (`longmap localize`) can align G to the ground-truth
//     world once. No localization code reads the ground truth.
//
// File: a core binary container (shared/core/binary_container.h), magic "LMLOC", version 2: a
// 'header' chunk with the counts, then one 64-byte aligned chunk per array, each with its CRC.
// LoadLocalizationMap memory-maps the file, checks every checksum, every chunk's size against the
// counts, index ranges, monotone cell offsets, finite values and unit quaternions, then uses the
// large index arrays in place (no copy): a paper-scale map (7.3M observations, ~0.9 GB) loads in
// well under 2 s from the page cache. Errors name the file and the chunk or field ("map.loc:
// chunk 'descriptors' at offset 4096: checksum mismatch (corrupt file)"). SaveLocalizationMap
// writes through core::AtomicFileWriter.
//
// Lifetime: the index views the mapping that the LocalizationMap owns; a Localizer created from
// index() and p_G_landmarks() must not outlive the LocalizationMap, and the LocalizationMap must
// not be moved while a Localizer points into it (moving keeps the arrays, but index() moves).

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/loc/descriptor_projection.h"
#include "shared/loc/inverted_multi_index.h"
#include "shared/map/id.h"
#include "shared/map/map.h"

namespace longmap::loc {

struct LocalizationMapOptions {
  bool good_landmarks_only = true;  // keep only LandmarkQuality::kGood (run filter-landmarks
                                    // first); false also keeps kUnknown (never kBad)
  int min_observers = 4;            // observations (backlinks) a kept landmark needs (maplab: 4)
  // A mission whose base frame is not known has no place in G; its landmarks and vertices are
  // skipped. A map with a single mission is always used: its frame M is G.
  bool require_known_base_frame = true;
  // Index vocabulary: num_words per half is clamped to max(8, sqrt(observations)) for small
  // maps, so that k-means has points enough per word (paper scale keeps 1000).
  MultiIndexBuildOptions index;

  core::Status Validate() const;
};

// One keyframe of the localization map (one vertex of the source map).
struct LocalizationKeyframe {
  map::VertexId vertex_id;
  map::MissionId mission_id;
  core::TimeNs t_ns = 0;
  core::SE3 T_G_I;  // estimated pose of the body in G
  // The dataset's ground truth T_W_I. EVALUATION ONLY (see map::Vertex).
  std::optional<core::SE3> T_W_I_ground_truth;
};

// What the export selected, for logs and the --json of export-loc.
struct LocalizationMapBuildSummary {
  int64_t landmarks_in_map = 0;
  int64_t landmarks_kept = 0;
  int64_t landmarks_bad_quality = 0;    // rejected by quality
  int64_t landmarks_few_observers = 0;  // rejected by min_observers
  int64_t landmarks_unanchored = 0;     // in a mission without a known base frame
  int64_t observations_kept = 0;
  int num_words = 0;                    // words per half of the index after clamping
};

class LocalizationMap {
 public:
  LocalizationMap() = default;
  // A map from parts made elsewhere (the synthetic benchmark). Sizes must agree and every index
  // entry's landmark and keyframe must be in range.
  static core::Expected<LocalizationMap> FromParts(InvertedMultiIndex index,
                                                   std::vector<Eigen::Vector3d> p_G_landmarks,
                                                   std::vector<map::LandmarkId> landmark_ids,
                                                   std::vector<LocalizationKeyframe> keyframes);

  // For Localizer::Create(&map.index(), map.p_G_landmarks(), options).
  const InvertedMultiIndex& index() const { return index_; }
  std::span<const Eigen::Vector3d> p_G_landmarks() const { return p_G_landmarks_; }
  const DescriptorProjection& projection() const { return index_.projection(); }

  size_t num_landmarks() const { return p_G_landmarks_.size(); }
  size_t num_keyframes() const { return keyframes_.size(); }
  size_t num_observations() const { return index_.size(); }

  // Landmark index (as in IndexMatch::landmark, Correspondence::landmark) -> source map id.
  const std::vector<map::LandmarkId>& landmark_ids() const { return landmark_ids_; }
  // Keyframe index (as in IndexMatch::keyframe) -> metadata.
  const std::vector<LocalizationKeyframe>& keyframes() const { return keyframes_; }
  // Number of keyframes that carry a ground-truth pose.
  size_t num_keyframes_with_ground_truth() const;

 private:
  friend core::Expected<LocalizationMap> BuildLocalizationMap(const map::Map&,
                                                              const DescriptorProjection&,
                                                              const LocalizationMapOptions&,
                                                              LocalizationMapBuildSummary*);
  friend core::Expected<LocalizationMap> LoadLocalizationMap(const std::string& path);

  InvertedMultiIndex index_;
  std::vector<Eigen::Vector3d> p_G_landmarks_;
  std::vector<map::LandmarkId> landmark_ids_;
  std::vector<LocalizationKeyframe> keyframes_;
};

// Selects landmarks and observations, projects the descriptors with `projection` and trains the
// index. Keyframes are all vertices of the used missions, in mission order then time order.
// Fails when the options are invalid or no observation survives the selection.
core::Expected<LocalizationMap> BuildLocalizationMap(const map::Map& map,
                                                     const DescriptorProjection& projection,
                                                     const LocalizationMapOptions& options,
                                                     LocalizationMapBuildSummary* summary = nullptr);

// The descriptors of every observation of the landmarks BuildLocalizationMap would keep, with
// their landmark as track label: the input of DescriptorProjection::Train (`train-projection`).
struct TrackDescriptors {
  std::vector<Descriptor> descriptors;
  std::vector<uint32_t> track_ids;  // dense landmark index per descriptor
};
core::Expected<TrackDescriptors> CollectTrackDescriptors(const map::Map& map,
                                                         const LocalizationMapOptions& options);

core::Status SaveLocalizationMap(const LocalizationMap& map, const std::string& path);
core::Expected<LocalizationMap> LoadLocalizationMap(const std::string& path);

}  // namespace longmap::loc

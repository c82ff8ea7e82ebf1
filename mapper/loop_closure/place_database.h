#pragma once

// The place-recognition engine shared by mission alignment and loop closure: a localization
// database built from the good landmarks of a set of missions (their observations' descriptors;
// keyframes = the missions' vertices; positions in G through each mission's T_G_M), queried with
// the keypoints a vertex's camera already holds (bearings through the mission's rig camera, the
// stored 512-bit descriptors: no images needed).
//
// A query runs the shared/loc stages one by one instead of through loc::Localizer so that the
// caller can exclude database keyframes from retrieval: loop closure must not "recognize" the
// query's own temporal neighbourhood (maplab's lc_min_image_time_seconds). Dropping those
// matches after retrieval is not enough: a keypoint's k nearest neighbours are nearly always the
// other observations of its own track, in the neighbouring keyframes, so nothing would be left.
// With exclusions, each query descriptor's candidates (InvertedMultiIndex::Candidates) are
// ranked by exact Hamming distance among the allowed keyframes only, as Query ranks them all:
//   retrieval (k nearest allowed) -> FilterByCovisibility -> EstimateAbsolutePose (P3P RANSAC +
//   refinement).
//
// The descriptor projection comes from a file (`longmap train-projection`) or is learned here from
// the map's own feature tracks (TrainProjectionOnMap): every landmark is a track of descriptors
// of one 3D point, which is exactly the training signal the projection needs.

#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/loc/absolute_pose_ransac.h"
#include "shared/loc/covisibility_filter.h"
#include "shared/loc/descriptor_projection.h"
#include "shared/loc/inverted_multi_index.h"
#include "shared/loc/localizer.h"
#include "shared/map/map.h"

namespace longmap::loop_closure {

struct PlaceDatabaseOptions {
  bool good_landmarks_only = true;  // only LandmarkQuality::kGood (else also kUnknown, never kBad)
  int min_observers = 4;            // observations a database landmark needs (maplab: 4)
  // Vocabulary; num_words is clamped to max(8, sqrt(observations)) as for the localization map.
  loc::MultiIndexBuildOptions index;

  core::Status Validate() const;
};

struct PlaceQueryOptions {
  loc::MultiIndexQueryOptions retrieval;
  loc::CovisibilityOptions covisibility;
  loc::AbsolutePoseRansacOptions ransac;  // focal_length_px is replaced by the query camera's

  core::Status Validate() const;
};

// Reads `projection_file` when it is not empty, else learns a projection from the descriptors of
// the map's landmarks (good, >= min_observers) grouped by landmark.
core::Expected<loc::DescriptorProjection> LoadOrTrainProjection(
    const map::Map& map, const std::string& projection_file,
    const loc::ProjectionTrainingOptions& training = {});

class PlaceDatabase {
 public:
  // Indexes the landmarks of `missions` (positions in G at the map's current T_G_M and p_M).
  // Fails when no observation survives the selection.
  static core::Expected<PlaceDatabase> Build(const map::Map& map,
                                             std::span<const map::MissionId> missions,
                                             const loc::DescriptorProjection& projection,
                                             const PlaceDatabaseOptions& options);

  // Localizes camera `camera_index` of `vertex_id` (any mission of `map`). `excluded_keyframes`
  // is empty or has one flag per database keyframe; matches into flagged keyframes are dropped.
  // Inlier correspondences name the query keypoint and the database landmark index.
  loc::LocalizationResult Query(const map::Map& map, const map::VertexId& vertex_id,
                                int camera_index, std::span<const uint8_t> excluded_keyframes,
                                const PlaceQueryOptions& options) const;

  size_t num_keyframes() const { return keyframe_vertices_.size(); }
  size_t num_landmarks() const { return landmark_ids_.size(); }
  size_t num_observations() const { return index_.size(); }
  // Keyframe index -> vertex; landmark index -> landmark id; keyframe index of a vertex or -1.
  const std::vector<map::VertexId>& keyframe_vertices() const { return keyframe_vertices_; }
  const std::vector<map::LandmarkId>& landmark_ids() const { return landmark_ids_; }
  int64_t KeyframeOf(const map::VertexId& vertex_id) const;
  // Keyframes observing landmark index `landmark` (ascending, each once).
  std::span<const uint32_t> KeyframesSeeing(uint32_t landmark) const;

 private:
  // The k nearest database observations of each query outside the excluded keyframes.
  void RetrieveAllowed(std::span<const loc::Descriptor> queries, std::span<const uint8_t> excluded_keyframes,
                       const loc::MultiIndexQueryOptions& options, loc::MultiIndexScratch* scratch,
                       std::vector<loc::IndexMatch>* matches) const;

  loc::InvertedMultiIndex index_;
  std::vector<Eigen::Vector3d> p_G_landmarks_;
  std::vector<map::LandmarkId> landmark_ids_;
  std::vector<map::VertexId> keyframe_vertices_;
  std::unordered_map<map::VertexId, uint32_t> keyframe_of_vertex_;
  std::vector<uint32_t> entry_of_observation_;  // index entries are in cell order
  // CSR landmark -> keyframes.
  std::vector<uint32_t> landmark_keyframe_offsets_;
  std::vector<uint32_t> landmark_keyframes_;
};

}  // namespace longmap::loop_closure

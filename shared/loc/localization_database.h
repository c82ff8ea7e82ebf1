#pragma once

// The plain input of the localization engine, independent of how the map stores it: one entry per
// map observation (a landmark seen in a keyframe) with its descriptor, and one position per
// landmark. Landmarks and keyframes are dense indices (0..n-1); the map's typed ids are
// translated to them when the localization map is exported, so that the hot loops index arrays
// instead of hashing ids.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "shared/core/status.h"
#include "shared/loc/binary_descriptor.h"

namespace longmap::loc {

struct LocalizationDatabase {
  std::vector<Descriptor> descriptors;        // one per observation
  std::vector<uint32_t> landmark_of;          // observation -> landmark index
  std::vector<uint32_t> keyframe_of;          // observation -> keyframe index
  std::vector<Eigen::Vector3d> p_G_landmarks; // landmark index -> position in G (m)
  uint32_t num_keyframes = 0;                 // keyframe indices are < num_keyframes

  size_t num_observations() const { return descriptors.size(); }
  // Equal array sizes, indices in range, finite positions.
  core::Status Validate() const;
};

// maplab's automatic neighbour count (lc_num_neighbors = -1): more neighbours in larger
// databases, where a landmark's observations are more likely to be outranked by look-alikes.
// 1 below 1e4 descriptors, 2 below 1e5, 3 below 1e6, 6 below 1e7, else 8.
int AutoNumNeighbors(size_t num_database_descriptors);

}  // namespace longmap::loc

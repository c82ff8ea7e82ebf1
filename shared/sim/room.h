#pragma once

// A world built around a given trajectory (`sim render`): a room the size of the trajectory's
// bounding box plus a margin, walled with facade textures (a street canyon turned inwards),
// a textured ceiling and floor, and pillars, crates and bins standing wherever they keep a
// clearance from the path. Deterministic per seed.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "shared/core/status.h"
#include "shared/sim/world.h"

namespace longmap::sim {

struct RoomOptions {
  double margin_m = 3.0;             // walls this far beyond the trajectory's bounding box
  double floor_below_m = 1.2;        // floor below the lowest trajectory point
  double ceiling_above_m = 2.5;      // ceiling above the highest
  double clutter_spacing_m = 2.5;    // one candidate clutter object per cell of this size
  double clearance_m = 1.0;          // clutter keeps this distance from every trajectory point
  double texel_m = 0.02;             // wall texture resolution (coarsened for huge rooms)
  double max_texture_texels = 40e6;  // cap on the walls' texture size
  int num_threads = 2;

  core::Status Validate() const;
};

struct Room {
  World world;
  Eigen::Vector3d lo_W = Eigen::Vector3d::Zero();  // inner corners of the room
  Eigen::Vector3d hi_W = Eigen::Vector3d::Zero();
  int num_clutter = 0;
};

// `path_W`: positions along the trajectory (a few per metre is enough).
core::Expected<Room> BuildRoom(const std::vector<Eigen::Vector3d>& path_W,
                               const RoomOptions& options, uint64_t seed);

}  // namespace longmap::sim

#pragma once

// Routes through the city's street graph for the sessions of a multi-session dataset.
//   kOwn:    each session random-walks the graph from its own start (no U-turns, preferring
//            streets it has not walked yet), so sessions share some streets, sometimes in the
//            opposite direction, and each also sees streets the others do not.
//   kShared: every session walks session 0's route; the walk itself differs slightly (lateral
//            offset, speed, heading: see SessionWalkOptions), the paper's long-term setting.
// A route keeps to the right-hand side of the street, lateral_offset_m from the centre line.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "shared/core/status.h"
#include "shared/sim/city.h"
#include "shared/sim/walk_trajectory.h"

namespace longmap::sim {

enum class RouteMode { kOwn, kShared };

// "own", "shared".
core::Expected<RouteMode> RouteModeFromName(const std::string& name);

struct Route {
  std::vector<int> nodes;                 // intersections in walking order
  std::vector<Eigen::Vector2d> polyline;  // offset to the right of the centre lines, W xy
  double length_m = 0.0;
};

// The route of session `session`, at least `min_length_m` long.
Route PlanRoute(const City& city, int session, RouteMode mode, double min_length_m,
                double lateral_offset_m, uint64_t seed);

// The walk of session `session`: `base` with, in shared mode, the session's small differences
// (speed +-8 %, heading +-3 deg; the lateral offset is the route's). Session 0 keeps `base`.
WalkOptions SessionWalkOptions(const WalkOptions& base, int session, RouteMode mode, uint64_t seed);
// The lateral offset (m, right of the centre line) of session `session`: 1.2 m +- 0.3 m in
// shared mode so that repeated walks do not retrace each other exactly.
double SessionLateralOffset(int session, RouteMode mode, uint64_t seed);

}  // namespace longmap::sim

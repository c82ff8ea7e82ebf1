#pragma once

// Routes through the city's street graph for the sessions of a multi-session dataset.
//   kOwn:    a robot fleet leaving from a depot. Every session starts at the same intersection
//            (the depot) and walks the same first street(s) in the same direction, ending at
//            the hub (the intersection with the most streets, so that the sessions fan out);
//            from there each session walks on its own (no U-turns), at every intersection taking
//            the street the fewest earlier sessions walked (one it walked itself last; ties at
//            random). So every pair of sessions shares the depot street(s) in the same
//            direction, and each also sees streets the others do not (or sees them from the
//            other side, where the facades are different ones).
//   kShared: every session walks one route from a seeded random start; the walk itself differs
//            slightly (lateral offset, speed, heading: see SessionWalkOptions), the paper's
//            long-term setting.
// A route keeps to the right-hand side of the street, lateral_offset_m from the centre line.
//
// The depot part's length: ceil(kDepotShareOfRoute * min_length_m / block pitch) streets, so at
// least 25 % of the route (for a 60 s walk at 1.25 m/s: 1 street of 22 m of the 72 m walked,
// 30 %). Mission alignment (mapper/alignment) accepts a pair when the RANSAC inliers are >= 20 %
// of the frames that localized. The frames on the depot street localize correctly (they see the
// same facades from the same side: ~30 keyframes x 2 cameras of ~110 x 2), and a correct
// estimate is an inlier wherever it comes from; only frames localized to a wrong place are
// outliers, and those do not agree on one transform. So even if every frame off the depot
// street localized wrongly, the inlier ratio would stay >= 0.25 > 0.2; in practice they fail PnP
// instead (out/depot5, 4 x 60 s: 64-69 of 222-226 frames localized per pair, all of them RANSAC
// inliers, 4 of 4 missions aligned). Longer shared parts would buy nothing for alignment and
// leave the sessions little of their own. A street walked in the opposite direction does not
// count: the cameras then see the facades of the other side (out/sim4: 1 of 4 missions aligned
// with random starts).
//
// Session k's route depends only on the seed, k and the routes of sessions 0..k-1, so the first
// sessions of a dataset do not change when more sessions are asked for.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "shared/core/status.h"
#include "shared/sim/city.h"
#include "shared/sim/walk_trajectory.h"

namespace longmap::sim {

enum class RouteMode { kOwn, kShared };

// "own", "shared".
core::Expected<RouteMode> RouteModeFromName(const std::string& name);

// The depot part covers at least this fraction of a route's min_length_m (see above).
inline constexpr double kDepotShareOfRoute = 0.25;

struct Route {
  std::vector<int> nodes;                 // intersections in walking order
  std::vector<Eigen::Vector2d> polyline;  // offset to the right of the centre lines, W xy
  double length_m = 0.0;
  int depot_streets = 0;  // kOwn: nodes[0..depot_streets] is the depot part; kShared: 0
};

// The number of streets of the depot part for routes at least `min_length_m` long (>= 1).
int DepotStreets(const City& city, double min_length_m);

// The depot part of the kOwn routes: depot_streets + 1 nodes, from the depot to the hub.
std::vector<int> DepotNodes(const City& city, int depot_streets, uint64_t seed);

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

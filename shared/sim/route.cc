#include "shared/sim/route.h"

#include <algorithm>
#include <set>
#include <utility>

#include "shared/sim/noise.h"

namespace longmap::sim {

core::Expected<RouteMode> RouteModeFromName(const std::string& name) {
  if (name == "own") return RouteMode::kOwn;
  if (name == "shared") return RouteMode::kShared;
  return core::InvalidArgument("route must be 'own' or 'shared', got '" + name + "'");
}

Route PlanRoute(const City& city, int session, RouteMode mode, double min_length_m,
                double lateral_offset_m, uint64_t seed) {
  const int walker = mode == RouteMode::kShared ? 0 : session;
  Rng rng(Hash(seed, 0x20u, static_cast<uint64_t>(walker)));
  Route route;
  int node = rng.UniformInt(0, city.num_nodes() - 1);
  int previous = -1;
  route.nodes.push_back(node);
  std::set<std::pair<int, int>> walked;
  double length = 0.0;
  // Node-to-node length is a lower bound of the offset polyline's length minus the corners;
  // walk on until the offset polyline (computed below) is long enough.
  while (true) {
    std::vector<int> options;
    std::vector<double> weights;
    for (const int next : city.Neighbours(node)) {
      if (next == previous) continue;
      options.push_back(next);
      const bool fresh = walked.count({std::min(node, next), std::max(node, next)}) == 0;
      weights.push_back(fresh ? 4.0 : 1.0);
    }
    double total = 0.0;
    for (const double w : weights) total += w;
    double pick = rng.Uniform(0.0, total);
    size_t choice = 0;
    while (choice + 1 < options.size() && pick > weights[choice]) pick -= weights[choice++];
    const int next = options[choice];
    walked.insert({std::min(node, next), std::max(node, next)});
    length += (city.NodePosition(next) - city.NodePosition(node)).norm();
    previous = node;
    node = next;
    route.nodes.push_back(node);
    if (length >= min_length_m + 2.0 * city.half_width_m() + 4.0 * lateral_offset_m) break;
  }
  // Offset to the right: at a corner the two offset lines meet at node + o (r0 + r1) / (1 + r0.r1)
  // (a mitre; no U-turns, so r0.r1 >= 0).
  const size_t n = route.nodes.size();
  std::vector<Eigen::Vector2d> right(n - 1);
  for (size_t k = 0; k + 1 < n; ++k) {
    const Eigen::Vector2d d =
        (city.NodePosition(route.nodes[k + 1]) - city.NodePosition(route.nodes[k])).normalized();
    right[k] = Eigen::Vector2d(d.y(), -d.x());
  }
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d node_p = city.NodePosition(route.nodes[k]);
    Eigen::Vector2d offset;
    if (k == 0) {
      offset = right[0];
    } else if (k + 1 == n) {
      offset = right[n - 2];
    } else {
      offset = (right[k - 1] + right[k]) / (1.0 + right[k - 1].dot(right[k]));
    }
    route.polyline.push_back(node_p + lateral_offset_m * offset);
  }
  for (size_t k = 1; k < n; ++k)
    route.length_m += (route.polyline[k] - route.polyline[k - 1]).norm();
  return route;
}

WalkOptions SessionWalkOptions(const WalkOptions& base, int session, RouteMode mode,
                               uint64_t seed) {
  WalkOptions w = base;
  if (mode != RouteMode::kShared || session == 0) return w;
  Rng rng(Hash(seed, 0x21u, static_cast<uint64_t>(session)));
  w.speed_mps *= rng.Uniform(0.92, 1.08);
  w.heading_offset_deg += rng.Uniform(-3.0, 3.0);
  return w;
}

double SessionLateralOffset(int session, RouteMode mode, uint64_t seed) {
  if (mode != RouteMode::kShared || session == 0) return 1.2;
  Rng rng(Hash(seed, 0x22u, static_cast<uint64_t>(session)));
  return 1.2 + rng.Uniform(-0.3, 0.3);
}

}  // namespace longmap::sim

#include "shared/sim/route.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include "shared/core/check.h"
#include "shared/sim/noise.h"

namespace longmap::sim {
namespace {

// A street segment between two neighbouring intersections, either direction.
using Street = std::pair<int, int>;
Street StreetOf(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

double StreetLength(const City& city, int a, int b) {
  return (city.NodePosition(b) - city.NodePosition(a)).norm();
}

// The intersection with the most streets; ties: the one nearest the centroid of all nodes, then
// the lowest index (the 3 x 3 grid's centre).
int HubNode(const City& city) {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (int n = 0; n < city.num_nodes(); ++n) centroid += city.NodePosition(n);
  centroid /= city.num_nodes();
  int best = 0;
  size_t best_degree = 0;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int n = 0; n < city.num_nodes(); ++n) {
    const size_t degree = city.Neighbours(n).size();
    const double distance = (city.NodePosition(n) - centroid).norm();
    if (degree > best_degree || (degree == best_degree && distance < best_distance - 1e-9)) {
      best = n;
      best_degree = degree;
      best_distance = distance;
    }
  }
  return best;
}

// Walk without U-turns continuing `nodes` (at least one node) until the node-to-node length
// reaches `stop_length_m`; `choose(node, options, walked)` picks the index of the next node among
// `options` given the streets this walk took so far.
template <typename Choose>
void ContinueWalk(const City& city, double stop_length_m, std::vector<int>* nodes,
                  Choose&& choose) {
  LONGMAP_CHECK(!nodes->empty());
  std::set<Street> walked;
  double length = 0.0;
  for (size_t k = 0; k + 1 < nodes->size(); ++k) {
    walked.insert(StreetOf((*nodes)[k], (*nodes)[k + 1]));
    length += StreetLength(city, (*nodes)[k], (*nodes)[k + 1]);
  }
  int node = nodes->back();
  int previous = nodes->size() >= 2 ? (*nodes)[nodes->size() - 2] : -1;
  while (length < stop_length_m) {
    std::vector<int> options;
    for (const int next : city.Neighbours(node)) {
      if (next != previous) options.push_back(next);  // every node has >= 2 (grids >= 2 x 2)
    }
    LONGMAP_CHECK(!options.empty());
    const int next = options[choose(node, options, walked)];
    walked.insert(StreetOf(node, next));
    length += StreetLength(city, node, next);
    previous = node;
    node = next;
    nodes->push_back(node);
  }
}

// Shared mode's choice: at random, a street this walk has not taken 4 times as likely as one it
// has.
size_t ChooseWeighted(int node, const std::vector<int>& options, const std::set<Street>& walked,
                      Rng* rng) {
  std::vector<double> weights;
  double total = 0.0;
  for (const int next : options) {
    weights.push_back(walked.count(StreetOf(node, next)) ? 1.0 : 4.0);
    total += weights.back();
  }
  double pick = rng->Uniform(0.0, total);
  size_t choice = 0;
  while (choice + 1 < options.size() && pick > weights[choice]) pick -= weights[choice++];
  return choice;
}

// Own mode's choice: the street walked by the fewest earlier sessions (`fleet_uses`), one this
// walk took itself last; ties at random. So the first sessions take different ways from the hub
// and a later one leaves a street it shares with an earlier one wherever the graph allows.
size_t ChooseLeastWalked(int node, const std::vector<int>& options, const std::set<Street>& walked,
                         const std::map<Street, int>& fleet_uses, Rng* rng) {
  constexpr int kSelfWalked = 1000;  // outranks any count of earlier sessions (<= 100 sessions)
  std::vector<size_t> best;
  int best_score = std::numeric_limits<int>::max();
  for (size_t k = 0; k < options.size(); ++k) {
    const Street street = StreetOf(node, options[k]);
    const auto uses = fleet_uses.find(street);
    const int score =
        (walked.count(street) ? kSelfWalked : 0) + (uses == fleet_uses.end() ? 0 : uses->second);
    if (score < best_score) best.clear();
    if (score <= best_score) {
      best.push_back(k);
      best_score = score;
    }
  }
  return best[static_cast<size_t>(rng->UniformInt(0, static_cast<int>(best.size()) - 1))];
}

// Node-to-node length is a lower bound of the offset polyline's length minus the corners; walk
// on until the offset polyline (computed by OffsetRoute) is long enough.
double StopLength(const City& city, double min_length_m, double lateral_offset_m) {
  return min_length_m + 2.0 * city.half_width_m() + 4.0 * lateral_offset_m;
}

// The node sequence of own-mode session `session`: the depot part, then its own walk.
std::vector<int> OwnRouteNodes(const City& city, int session, double min_length_m,
                               double lateral_offset_m, uint64_t seed) {
  const std::vector<int> depot = DepotNodes(city, DepotStreets(city, min_length_m), seed);
  const double stop_length_m = StopLength(city, min_length_m, lateral_offset_m);
  std::map<Street, int> fleet_uses;  // how many of sessions 0 .. s-1 walked a street
  std::vector<int> nodes;
  for (int s = 0; s <= session; ++s) {
    Rng rng(Hash(seed, 0x20u, static_cast<uint64_t>(s)));
    nodes = depot;
    ContinueWalk(city, stop_length_m, &nodes,
                 [&](int node, const std::vector<int>& options, const std::set<Street>& walked) {
                   return ChooseLeastWalked(node, options, walked, fleet_uses, &rng);
                 });
    std::set<Street> streets;
    for (size_t k = 0; k + 1 < nodes.size(); ++k) streets.insert(StreetOf(nodes[k], nodes[k + 1]));
    for (const Street& street : streets) ++fleet_uses[street];
  }
  return nodes;
}

// Offset to the right: at a corner the two offset lines meet at node + o (r0 + r1) / (1 + r0.r1)
// (a mitre; no U-turns, so r0.r1 >= 0).
Route OffsetRoute(const City& city, std::vector<int> nodes, double lateral_offset_m) {
  Route route;
  route.nodes = std::move(nodes);
  const size_t n = route.nodes.size();
  LONGMAP_CHECK(n >= 2);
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

}  // namespace

core::Expected<RouteMode> RouteModeFromName(const std::string& name) {
  if (name == "own") return RouteMode::kOwn;
  if (name == "shared") return RouteMode::kShared;
  return core::InvalidArgument("route must be 'own' or 'shared', got '" + name + "'");
}

int DepotStreets(const City& city, double min_length_m) {
  const double streets = std::ceil(kDepotShareOfRoute * min_length_m / city.options.block_pitch_m);
  return std::max(1, static_cast<int>(std::min(streets, 1e6)));
}

std::vector<int> DepotNodes(const City& city, int depot_streets, uint64_t seed) {
  LONGMAP_CHECK(depot_streets >= 1);
  // Walked backwards from the hub, without U-turns and preferring streets not taken yet, then
  // reversed: a walk without U-turns backwards is one forwards.
  Rng rng(Hash(seed, 0x23u));
  std::vector<int> nodes = {HubNode(city)};
  std::set<Street> taken;
  while (static_cast<int>(nodes.size()) <= depot_streets) {
    const int node = nodes.back();
    const int previous = nodes.size() >= 2 ? nodes[nodes.size() - 2] : -1;
    std::vector<int> fresh, options;
    for (const int next : city.Neighbours(node)) {
      if (next == previous) continue;
      options.push_back(next);
      if (!taken.count(StreetOf(node, next))) fresh.push_back(next);
    }
    const std::vector<int>& pool = fresh.empty() ? options : fresh;
    LONGMAP_CHECK(!pool.empty());
    const int next =
        pool[static_cast<size_t>(rng.UniformInt(0, static_cast<int>(pool.size()) - 1))];
    taken.insert(StreetOf(node, next));
    nodes.push_back(next);
  }
  std::reverse(nodes.begin(), nodes.end());
  return nodes;
}

Route PlanRoute(const City& city, int session, RouteMode mode, double min_length_m,
                double lateral_offset_m, uint64_t seed) {
  LONGMAP_CHECK(session >= 0);
  if (mode == RouteMode::kOwn) {
    Route route = OffsetRoute(
        city, OwnRouteNodes(city, session, min_length_m, lateral_offset_m, seed), lateral_offset_m);
    route.depot_streets = DepotStreets(city, min_length_m);
    return route;
  }
  // Shared: session 0's walk from a seeded random start (unchanged since the first datasets).
  Rng rng(Hash(seed, 0x20u, uint64_t{0}));
  std::vector<int> nodes = {rng.UniformInt(0, city.num_nodes() - 1)};
  ContinueWalk(city, StopLength(city, min_length_m, lateral_offset_m), &nodes,
               [&](int node, const std::vector<int>& options, const std::set<Street>& walked) {
                 return ChooseWeighted(node, options, walked, &rng);
               });
  return OffsetRoute(city, std::move(nodes), lateral_offset_m);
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

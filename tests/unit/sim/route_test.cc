// Session routes through the street graph: own routes leave from one depot on the same street(s)
// in the same direction and then go their own ways; shared routes coincide. The routes read only
// the street graph, so the tests use the graph of a city without its world (no textures).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "shared/sim/city.h"
#include "shared/sim/route.h"
#include "shared/sim/walk_trajectory.h"

namespace longmap::sim {
namespace {

// The street graph of BuildCity(options, seed): centre lines at multiples of the pitch.
City StreetGraph(int streets_x, int streets_y) {
  City city;
  city.options.streets_x = streets_x;
  city.options.streets_y = streets_y;
  for (int i = 0; i < streets_x; ++i) city.street_x.push_back(i * city.options.block_pitch_m);
  for (int j = 0; j < streets_y; ++j) city.street_y.push_back(j * city.options.block_pitch_m);
  return city;
}

using DirectedStreet = std::pair<int, int>;

std::vector<DirectedStreet> Streets(const Route& route, size_t first = 0) {
  std::vector<DirectedStreet> streets;
  for (size_t k = first; k + 1 < route.nodes.size(); ++k)
    streets.push_back({route.nodes[k], route.nodes[k + 1]});
  return streets;
}

// Length (m) of a 60 s walk at the default speed: 1.25 m/s * 59 s + 4 m of spline margin.
const double kSixtySecondsM = WalkTrajectory::RequiredRouteLength(60.0, WalkOptions{});

TEST(RouteTest, DepotPartIsAQuarterOfTheRouteInWholeStreets) {
  const City city = StreetGraph(3, 3);
  EXPECT_DOUBLE_EQ(kSixtySecondsM, 77.75);
  EXPECT_EQ(DepotStreets(city, kSixtySecondsM), 1);  // ceil(0.25 * 77.75 / 22) = ceil(0.88)
  EXPECT_EQ(DepotStreets(city, 10.0), 1);            // never none
  EXPECT_EQ(DepotStreets(city, 160.0), 2);           // ceil(1.82)
  EXPECT_EQ(DepotStreets(city, 264.0), 3);           // ceil(3.0)
  // The depot part ends at the hub, the 3 x 3 grid's centre (the only node with 4 streets),
  // and is a path without U-turns.
  for (const uint64_t seed : {1u, 7u, 11u}) {
    for (const int streets : {1, 2, 3}) {
      const std::vector<int> depot = DepotNodes(city, streets, seed);
      ASSERT_EQ(depot.size(), static_cast<size_t>(streets + 1));
      EXPECT_EQ(depot.back(), city.NodeIndex(1, 1));
      for (size_t k = 0; k + 1 < depot.size(); ++k) {
        const std::vector<int> next = city.Neighbours(depot[k]);
        EXPECT_NE(std::find(next.begin(), next.end(), depot[k + 1]), next.end());
        if (k + 2 < depot.size()) {
          EXPECT_NE(depot[k], depot[k + 2]) << "U-turn";
        }
      }
    }
  }
}

TEST(RouteTest, OwnRoutesStartAtTheDepotOnTheSameStreetsInTheSameDirection) {
  const City city = StreetGraph(3, 3);
  for (const uint64_t seed : {1u, 7u, 11u}) {
    for (const double min_length_m : {kSixtySecondsM, 160.0}) {
      const int depot_streets = DepotStreets(city, min_length_m);
      const std::vector<int> depot = DepotNodes(city, depot_streets, seed);
      std::vector<Route> routes;
      for (int s = 0; s < 5; ++s) {
        routes.push_back(PlanRoute(city, s, RouteMode::kOwn, min_length_m, 1.2, seed));
        const Route& r = routes.back();
        EXPECT_EQ(r.depot_streets, depot_streets);
        ASSERT_GT(r.nodes.size(), depot.size());
        EXPECT_EQ(std::vector<int>(r.nodes.begin(), r.nodes.begin() + depot_streets + 1), depot)
            << "seed " << seed << " session " << s;
        EXPECT_GE(r.length_m, min_length_m);
        for (size_t k = 0; k + 2 < r.nodes.size(); ++k) EXPECT_NE(r.nodes[k], r.nodes[k + 2]);
        // Every session starts on the same spot, right of the depot street's centre line.
        EXPECT_LT((r.polyline[0] - routes[0].polyline[0]).norm(), 1e-12);
      }
    }
  }
}

TEST(RouteTest, OwnRoutesDifferAfterTheDepot) {
  const City city = StreetGraph(3, 3);
  for (const uint64_t seed : {1u, 7u, 11u}) {
    // The first three streets after the depot street are what a 60 s walk covers (72 m walked,
    // 22 m per street). No two of the four sessions walk the same ones; the fifth, too.
    std::vector<std::vector<DirectedStreet>> after;
    std::set<DirectedStreet> first_after_depot;
    for (int s = 0; s < 5; ++s) {
      const Route r = PlanRoute(city, s, RouteMode::kOwn, kSixtySecondsM, 1.2, seed);
      std::vector<DirectedStreet> streets = Streets(r, static_cast<size_t>(r.depot_streets));
      ASSERT_GE(streets.size(), 3u);
      streets.resize(3);
      after.push_back(streets);
      if (s < 3) first_after_depot.insert(streets[0]);
    }
    for (int a = 0; a < 5; ++a) {
      for (int b = a + 1; b < 5; ++b) {
        EXPECT_NE(after[a], after[b]) << "seed " << seed << ": sessions " << a << " and " << b;
      }
    }
    // The hub has three ways on; the first three sessions prefer streets nobody walked yet.
    EXPECT_EQ(first_after_depot.size(), 3u) << "seed " << seed;
  }
}

TEST(RouteTest, OwnRoutesAreDeterministicAndIndependentOfOtherSessions) {
  const City city = StreetGraph(3, 3);
  const Route r3 = PlanRoute(city, 3, RouteMode::kOwn, kSixtySecondsM, 1.2, 7);
  // Session 3 alone (nothing planned before it) gives the same route as after sessions 0..2.
  for (int s = 0; s < 3; ++s) PlanRoute(city, s, RouteMode::kOwn, kSixtySecondsM, 1.2, 7);
  const Route again = PlanRoute(city, 3, RouteMode::kOwn, kSixtySecondsM, 1.2, 7);
  EXPECT_EQ(r3.nodes, again.nodes);
  ASSERT_EQ(r3.polyline.size(), again.polyline.size());
  for (size_t k = 0; k < r3.polyline.size(); ++k) EXPECT_EQ(r3.polyline[k], again.polyline[k]);
  EXPECT_EQ(r3.length_m, again.length_m);
  // The routes of out/depot5 (`sim city --sessions 5 --duration-s 60`, seed 1), on which issue
  // #7's figures were measured: depot street 5 -> 4 into the hub, then three ways from the hub.
  const std::vector<std::vector<int>> depot5 = {{5, 4, 1, 2, 5, 8},
                                                {5, 4, 3, 0, 1, 4},
                                                {5, 4, 7, 6, 3, 4},
                                                {5, 4, 7, 8, 5, 2},
                                                {5, 4, 3, 6, 7, 8}};
  for (int s = 0; s < 5; ++s) {
    EXPECT_EQ(PlanRoute(city, s, RouteMode::kOwn, kSixtySecondsM, 1.2, 1).nodes, depot5[s]);
  }
  // Another seed, other routes.
  bool differs = false;
  for (int s = 0; s < 4; ++s) {
    differs = differs || PlanRoute(city, s, RouteMode::kOwn, kSixtySecondsM, 1.2, 7).nodes !=
                             PlanRoute(city, s, RouteMode::kOwn, kSixtySecondsM, 1.2, 8).nodes;
  }
  EXPECT_TRUE(differs);
}

TEST(RouteTest, OwnRoutesWorkOnTheSmallestGrid) {
  // 2 x 2: a ring of 4 streets, every node with 2; no U-turns means going round.
  const City city = StreetGraph(2, 2);
  for (int s = 0; s < 3; ++s) {
    const Route r = PlanRoute(city, s, RouteMode::kOwn, 60.0, 1.2, 5);
    EXPECT_GE(r.length_m, 60.0);
    EXPECT_EQ(r.depot_streets, 1);
    for (size_t k = 0; k + 2 < r.nodes.size(); ++k) EXPECT_NE(r.nodes[k], r.nodes[k + 2]);
  }
}

TEST(RouteTest, SharedRoutesCoincideAndAreUnchanged) {
  const City city = StreetGraph(3, 3);
  const Route r0 = PlanRoute(city, 0, RouteMode::kShared, kSixtySecondsM, 1.2, 1);
  // The route of out/shared5 (`sim city --route shared`, seed 1), from before the depot routes.
  EXPECT_EQ(r0.nodes, (std::vector<int>{4, 7, 6, 3, 4, 5}));
  EXPECT_EQ(r0.depot_streets, 0);
  EXPECT_GE(r0.length_m, kSixtySecondsM);
  const Route s0 = PlanRoute(city, 0, RouteMode::kShared, 80.0, 1.2, 7);
  const Route s3 = PlanRoute(city, 3, RouteMode::kShared, 80.0, 1.4, 7);
  EXPECT_EQ(s0.nodes, s3.nodes);
  // 0.2 m more offset moves a point 0.2 m where the route goes straight on and 0.2 sqrt(2) m
  // along the mitre of a right-angle corner.
  for (size_t k = 1; k + 1 < s0.nodes.size(); ++k) {
    const Eigen::Vector2d in = city.NodePosition(s0.nodes[k]) - city.NodePosition(s0.nodes[k - 1]);
    const Eigen::Vector2d out = city.NodePosition(s0.nodes[k + 1]) - city.NodePosition(s0.nodes[k]);
    const bool straight = std::abs(in.normalized().dot(out.normalized())) > 0.5;
    EXPECT_NEAR((s0.polyline[k] - s3.polyline[k]).norm(), straight ? 0.2 : 0.2 * std::sqrt(2.0),
                1e-9);
  }
}

}  // namespace
}  // namespace longmap::sim

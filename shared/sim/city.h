#pragma once

// A procedural city block, the default world of the simulator: a grid of streets (centre lines at
// x = i * pitch and y = j * pitch) between building blocks, closed by a ring of buildings, with
// sidewalks, lane markings, crossings, clutter on the sidewalks (lamp posts, bins, crates,
// bollards, benches) and posters and shop signs on the facades. Every facade has its own texture
// (a repeated texture would make every street look like every other to a place recognizer).
//
// The default 3 x 3 street grid at 22 m pitch has 12 street segments (264 m of street): a 60 s
// walk at 1.25 m/s covers about a third of it, so sessions overlap partially.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "shared/core/status.h"
#include "shared/sim/world.h"

namespace longmap::sim {

struct CityOptions {
  int streets_x = 3;              // streets running along y, at x = 0, pitch, 2 pitch, ...
  int streets_y = 3;              // streets running along x, at y = 0, pitch, ...
  double block_pitch_m = 22.0;    // street centre line to the next
  double street_width_m = 8.0;    // facade to facade
  double sidewalk_width_m = 1.8;  // each side, inside street_width_m
  double outer_depth_m = 8.0;     // depth of the ring of buildings closing the city
  double min_height_m = 7.0;      // building heights, uniform in [min, max]
  double max_height_m = 20.0;
  double facade_texel_m = 0.02;     // texture resolution of facades (0.02 m: bricks resolved)
  double ground_texel_m = 0.017;    // texture resolution of the ground
  double clutter_spacing_m = 5.0;   // mean distance between clutter objects along a sidewalk
  double posters_per_facade = 1.2;  // mean number of posters on a facade
  int num_threads = 2;              // texture generation threads

  core::Status Validate() const;
};

struct City {
  CityOptions options;
  uint64_t seed = 0;
  World world;
  std::vector<double> street_x;  // centre lines of the streets along y
  std::vector<double> street_y;  // centre lines of the streets along x
  int num_facades = 0;
  int num_changeable = 0;  // posters and signs that swap texture with the appearance knob

  double half_width_m() const { return 0.5 * options.street_width_m; }
  // Intersections are nodes (i, j) of the street graph, at (street_x[i], street_y[j]).
  int num_nodes() const { return static_cast<int>(street_x.size() * street_y.size()); }
  int NodeIndex(int i, int j) const { return j * static_cast<int>(street_x.size()) + i; }
  Eigen::Vector2d NodePosition(int node) const;
  // The nodes one street segment away from `node`.
  std::vector<int> Neighbours(int node) const;
};

core::Expected<City> BuildCity(const CityOptions& options, uint64_t seed);

}  // namespace longmap::sim

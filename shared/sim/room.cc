#include "shared/sim/room.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "shared/sim/noise.h"
#include "shared/sim/parallel.h"
#include "shared/sim/texture_generator.h"

namespace longmap::sim {
namespace {

AxisBox MakeBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return AxisBox{
      {static_cast<float>(lo.x()), static_cast<float>(lo.y()), static_cast<float>(lo.z())},
      {static_cast<float>(hi.x()), static_cast<float>(hi.y()), static_cast<float>(hi.z())}};
}

double DistanceToBox(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi) {
  return (p - p.cwiseMax(lo).cwiseMin(hi)).norm();
}

// Floor: tiles with joints, stains and painted lines.
Canvas MakeFloor(double width_m, double depth_m, double texel_m, uint64_t seed) {
  Canvas c(width_m, depth_m, texel_m);
  const double tile = 0.3 + 0.3 * HashToUnit(Hash(seed, 1));
  const CoarseNoise stains(c, 2.0, 4, Hash(seed, 2));
  for (int j = 0; j < c.height(); ++j) {
    for (int i = 0; i < c.width(); ++i) {
      const double x = c.X(i), y = c.Y(j);
      const double tx = x - tile * std::floor(x / tile), ty = y - tile * std::floor(y / tile);
      const bool joint = tx < 0.01 || ty < 0.01;
      const float v = HashToUnitF(Hash(seed, static_cast<uint64_t>(std::floor(x / tile) + 1e5),
                                       static_cast<uint64_t>(std::floor(y / tile) + 1e5)));
      const float base = joint ? 0.25f : 0.45f + 0.15f * (v - 0.5f);
      c.at(i, j) =
          base * (0.75f + 0.5f * stains.At(i, j)) +
          0.05f *
              (HashToUnitF(Hash(seed, static_cast<uint64_t>(j), static_cast<uint64_t>(i))) - 0.5f);
    }
  }
  Rng rng(Hash(seed, 3));
  for (int k = 0; k < static_cast<int>(width_m * depth_m / 20.0) + 2; ++k) {
    const double x = rng.Uniform(0.0, width_m), y = rng.Uniform(0.0, depth_m);
    if (rng.Bernoulli(0.5)) {
      c.FillRect(x, y, x + rng.Uniform(1.0, 4.0), y + 0.08, 0.85f);
    } else {
      c.FillEllipse(x, y, rng.Uniform(0.1, 0.5), rng.Uniform(0.1, 0.4), 0.1f, 0.4f);
    }
  }
  return c;
}

}  // namespace

core::Status RoomOptions::Validate() const {
  if (!(margin_m > 0.3 && floor_below_m > 0.0 && ceiling_above_m > 0.0)) {
    return core::InvalidArgument("room margin_m must be > 0.3 and floor/ceiling distances > 0");
  }
  if (!(clutter_spacing_m > 0.5 && clearance_m >= 0.0 && texel_m > 0.001 &&
        max_texture_texels > 1e5)) {
    return core::InvalidArgument("room clutter_spacing_m > 0.5, clearance_m >= 0, texel_m > 1 mm");
  }
  if (num_threads < 1) return core::InvalidArgument("room num_threads must be >= 1");
  return core::Status::Ok();
}

core::Expected<Room> BuildRoom(const std::vector<Eigen::Vector3d>& path_W,
                               const RoomOptions& options, uint64_t seed) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  if (path_W.empty()) return core::InvalidArgument("room: empty trajectory");
  Eigen::Vector3d lo = path_W.front(), hi = path_W.front();
  for (const Eigen::Vector3d& p : path_W) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  Room room;
  room.lo_W = Eigen::Vector3d(lo.x() - options.margin_m, lo.y() - options.margin_m,
                              lo.z() - options.floor_below_m);
  room.hi_W = Eigen::Vector3d(hi.x() + options.margin_m, hi.y() + options.margin_m,
                              hi.z() + options.ceiling_above_m);
  const Eigen::Vector3d size = room.hi_W - room.lo_W;
  if (size.maxCoeff() > 2000.0) {
    return core::InvalidArgument("room: the trajectory spans " + std::to_string(size.maxCoeff()) +
                                 " m; at most 2 km is supported");
  }
  // Coarsen the texels of a huge room so the walls' textures stay within the budget.
  const double wall_area = 2.0 * (size.x() + size.y()) * size.z();
  const double texel = std::max(options.texel_m, std::sqrt(wall_area / options.max_texture_texels));
  Rng rng(Hash(seed, 0x5003u));

  // Wall segments of 6..12 m, each with its own facade, inside faces pointing into the room.
  struct Job {
    std::function<Canvas()> make;
    AxisBox box;
    int face;
  };
  std::vector<Job> walls;
  const double thickness = 0.5;
  for (int side = 0; side < 4; ++side) {
    const int along = side < 2 ? 0 : 1;  // sides 0, 1: walls along x at y = lo, hi
    const double from = room.lo_W[along], to = room.hi_W[along];
    double s = from;
    while (s < to - 1e-6) {
      double e = std::min(to, s + rng.Uniform(6.0, 12.0));
      if (to - e < 3.0) e = to;
      Eigen::Vector3d blo = room.lo_W, bhi = room.hi_W;
      blo[along] = s;
      bhi[along] = e;
      const int across = 1 - along;
      const bool at_hi = side % 2 == 1;
      blo[across] = at_hi ? room.hi_W[across] : room.lo_W[across] - thickness;
      bhi[across] = at_hi ? room.hi_W[across] + thickness : room.lo_W[across];
      FacadeSpec spec;
      spec.width_m = e - s;
      spec.height_m = size.z();
      spec.texel_m = texel;
      spec.shop_front = rng.Bernoulli(0.5);
      spec.ground_floor_m = std::min(rng.Uniform(3.0, 4.0), 0.8 * size.z());
      spec.style = static_cast<WallStyle>(rng.UniformInt(0, 4));
      const uint64_t wall_seed = Hash(seed, 0x3A11u, walls.size());
      // The face looking into the room: -across at the hi side, +across at the lo side.
      const int face = 2 * across + (at_hi ? 0 : 1);
      walls.push_back(
          {[spec, wall_seed] { return MakeFacade(spec, wall_seed); }, MakeBox(blo, bhi), face});
      s = e;
    }
  }
  std::vector<Canvas> canvases(walls.size() + 3, Canvas(1.0, 1.0, 1.0));
  ParallelFor(static_cast<int>(canvases.size()), options.num_threads, 1, [&](int begin, int end) {
    for (int k = begin; k < end; ++k) {
      if (k < static_cast<int>(walls.size())) {
        canvases[static_cast<size_t>(k)] = walls[static_cast<size_t>(k)].make();
      } else if (k == static_cast<int>(walls.size())) {
        canvases[static_cast<size_t>(k)] =
            MakeFloor(size.x(), size.y(), std::max(0.015, texel), Hash(seed, 7));
      } else if (k == static_cast<int>(walls.size()) + 1) {
        canvases[static_cast<size_t>(k)] =
            MakeSurface(SurfaceKind::kRoof, 8.0, 0.02, Hash(seed, 8));
      } else {
        canvases[static_cast<size_t>(k)] =
            MakeSurface(SurfaceKind::kCrate, 2.56, 0.01, Hash(seed, 9));
      }
    }
  });
  World& world = room.world;
  auto material = [&](size_t canvas, double u0, double v0, bool flip) {
    Material m;
    m.texture = world.AddTexture(canvases[canvas].ToTexture());
    m.u0_m = static_cast<float>(u0);
    m.v0_m = static_cast<float>(v0);
    m.texels_per_m_u = static_cast<float>((flip ? -1.0 : 1.0) * canvases[canvas].texels_per_m_u());
    m.texels_per_m_v = static_cast<float>(canvases[canvas].texels_per_m_v());
    return world.AddMaterial(m);
  };
  const int ceiling = material(walls.size() + 1, 0.0, 0.0, false);
  const int crate = material(walls.size() + 2, 0.0, 0.0, false);
  for (size_t k = 0; k < walls.size(); ++k) {
    const Job& w = walls[k];
    const int axis = w.face / 2;
    const int a = axis == 0 ? 1 : 0;
    // Mirrored faces (-x, +y) run u backwards (city.cc).
    const bool flip = w.face == 0 || w.face == 3;
    const int m = material(k, flip ? w.box.hi[a] : w.box.lo[a], w.box.lo[2], flip);
    std::array<int, kNumBoxFaces> faces;
    faces.fill(ceiling);
    faces[static_cast<size_t>(w.face)] = m;
    world.AddBox(w.box, faces);
  }
  std::array<int, kNumBoxFaces> ceiling_faces;
  ceiling_faces.fill(ceiling);
  world.AddBox(
      MakeBox(Eigen::Vector3d(room.lo_W.x() - thickness, room.lo_W.y() - thickness, room.hi_W.z()),
              Eigen::Vector3d(room.hi_W.x() + thickness, room.hi_W.y() + thickness,
                              room.hi_W.z() + thickness)),
      ceiling_faces);
  world.SetGround(static_cast<float>(room.lo_W.z()),
                  material(walls.size(), room.lo_W.x(), room.lo_W.y(), false));

  // Clutter: pillars and crate stacks on a jittered grid, away from the path.
  std::array<int, kNumBoxFaces> crate_faces;
  crate_faces.fill(crate);
  const double cell = options.clutter_spacing_m;
  for (double y = room.lo_W.y() + 0.5 * cell; y < room.hi_W.y(); y += cell) {
    for (double x = room.lo_W.x() + 0.5 * cell; x < room.hi_W.x(); x += cell) {
      const double cx = x + rng.Uniform(-0.3, 0.3) * cell, cy = y + rng.Uniform(-0.3, 0.3) * cell;
      const bool pillar = rng.Bernoulli(0.25);
      const double w = pillar ? rng.Uniform(0.3, 0.5) : rng.Uniform(0.4, 1.0);
      const double h = pillar ? size.z() : rng.Uniform(0.4, 1.5);
      const Eigen::Vector3d blo(cx - 0.5 * w, cy - 0.5 * w, room.lo_W.z());
      const Eigen::Vector3d bhi(cx + 0.5 * w, cy + 0.5 * w, room.lo_W.z() + h);
      if (blo.x() < room.lo_W.x() + 0.2 || blo.y() < room.lo_W.y() + 0.2 ||
          bhi.x() > room.hi_W.x() - 0.2 || bhi.y() > room.hi_W.y() - 0.2) {
        continue;
      }
      bool clear = true;
      for (const Eigen::Vector3d& p : path_W) {
        if (DistanceToBox(p, blo, bhi) < options.clearance_m) {
          clear = false;
          break;
        }
      }
      if (!clear) continue;
      world.AddBox(MakeBox(blo, bhi), crate_faces);
      ++room.num_clutter;
    }
  }
  world.Finalize(std::clamp(0.1 * std::sqrt(size.x() * size.y()), 1.0, 4.0));
  return room;
}

}  // namespace longmap::sim

#include "shared/sim/city.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "shared/sim/noise.h"
#include "shared/sim/parallel.h"
#include "shared/sim/texture_generator.h"

namespace longmap::sim {
namespace {

// Textures are planned first and generated in parallel; materials refer to them by job index.
struct MaterialPlan {
  int job = 0;
  int variant_job = -1;
  float change_key = 1.0f;
  double u0_m = 0.0;
  double v0_m = 0.0;
  bool flip_u = false;  // mirrored faces (see FaceIsMirrored)
};

struct BoxPlan {
  AxisBox box;
  std::array<int, kNumBoxFaces> materials;
};

// Seen from outside, a face's texture u axis points to the viewer's right on +x and -y faces
// (right = -n x z); on -x and +y faces it would point left, mirroring posters and signs, so those
// faces run u backwards from the face's far end.
bool FaceIsMirrored(int face) { return face == 0 || face == 3; }

class Planner {
 public:
  explicit Planner(const CityOptions& options) : options_(options) {}

  int AddJob(std::function<Canvas()> job) {
    jobs_.push_back(std::move(job));
    return static_cast<int>(jobs_.size()) - 1;
  }
  int AddMaterial(const MaterialPlan& plan) {
    materials_.push_back(plan);
    return static_cast<int>(materials_.size()) - 1;
  }
  void AddBox(const AxisBox& box, const std::array<int, kNumBoxFaces>& materials) {
    boxes_.push_back({box, materials});
  }
  // A material for face `face` of `box` showing texture `job` from the face's corner.
  int FaceMaterial(const AxisBox& box, int face, int job, int variant_job = -1,
                   float change_key = 1.0f) {
    const int axis = face / 2;
    const int a = axis == 0 ? 1 : 0;
    const int b = axis == 2 ? 1 : 2;
    MaterialPlan plan;
    plan.job = job;
    plan.variant_job = variant_job;
    plan.change_key = change_key;
    plan.flip_u = FaceIsMirrored(face);
    plan.u0_m = plan.flip_u ? box.hi[a] : box.lo[a];
    plan.v0_m = box.lo[b];
    return AddMaterial(plan);
  }

  // Runs the jobs and fills `world` with textures, materials and boxes.
  void Build(World* world, int num_threads) {
    std::vector<Canvas> canvases(jobs_.size(), Canvas(1.0, 1.0, 1.0));
    std::vector<MipTexture> textures(jobs_.size());
    ParallelFor(static_cast<int>(jobs_.size()), num_threads, 1, [&](int begin, int end) {
      for (int k = begin; k < end; ++k) {
        canvases[static_cast<size_t>(k)] = jobs_[static_cast<size_t>(k)]();
        textures[static_cast<size_t>(k)] = canvases[static_cast<size_t>(k)].ToTexture();
      }
    });
    for (MipTexture& t : textures) world->AddTexture(std::move(t));
    std::vector<int> material_ids;
    for (const MaterialPlan& plan : materials_) {
      const Canvas& c = canvases[static_cast<size_t>(plan.job)];
      Material m;
      m.texture = plan.job;
      m.variant_texture = plan.variant_job;
      m.change_key = plan.change_key;
      m.u0_m = static_cast<float>(plan.u0_m);
      m.v0_m = static_cast<float>(plan.v0_m);
      m.texels_per_m_u = static_cast<float>(plan.flip_u ? -c.texels_per_m_u() : c.texels_per_m_u());
      m.texels_per_m_v = static_cast<float>(c.texels_per_m_v());
      material_ids.push_back(world->AddMaterial(m));
    }
    for (const BoxPlan& b : boxes_) {
      std::array<int, kNumBoxFaces> ids;
      for (int f = 0; f < kNumBoxFaces; ++f)
        ids[static_cast<size_t>(f)] =
            material_ids[static_cast<size_t>(b.materials[static_cast<size_t>(f)])];
      world->AddBox(b.box, ids);
    }
  }

  const CityOptions& options() const { return options_; }

 private:
  CityOptions options_;
  std::vector<std::function<Canvas()>> jobs_;
  std::vector<MaterialPlan> materials_;
  std::vector<BoxPlan> boxes_;
};

AxisBox MakeBox(double x0, double y0, double z0, double x1, double y1, double z1) {
  return AxisBox{{static_cast<float>(x0), static_cast<float>(y0), static_cast<float>(z0)},
                 {static_cast<float>(x1), static_cast<float>(y1), static_cast<float>(z1)}};
}

// Shared, world-mapped materials.
struct CommonMaterials {
  int plaster, roof, crate, metal, pole;
};

class CityPlanner {
 public:
  CityPlanner(const CityOptions& options, uint64_t seed, City* city)
      : options_(options), seed_(seed), city_(city), planner_(options), rng_(Hash(seed, 0xC17u)) {}

  void Plan() {
    common_ = PlanCommonMaterials();
    PlanBlocks();
    PlanOuterRing();
    PlanClutter();
  }
  Planner& planner() { return planner_; }

 private:
  CommonMaterials PlanCommonMaterials() {
    const double t = options_.facade_texel_m;
    auto surface = [&](SurfaceKind kind, double size, double texel, uint64_t s) {
      const int job = planner_.AddJob([=] { return MakeSurface(kind, size, texel, s); });
      MaterialPlan plan;
      plan.job = job;
      return planner_.AddMaterial(plan);
    };
    CommonMaterials m;
    m.plaster = surface(SurfaceKind::kPlaster, 10.0, t, Hash(seed_, 11));
    m.roof = surface(SurfaceKind::kRoof, 10.0, 2.0 * t, Hash(seed_, 12));
    m.crate = surface(SurfaceKind::kCrate, 2.56, 0.01, Hash(seed_, 13));
    m.metal = surface(SurfaceKind::kMetal, 2.56, 0.01, Hash(seed_, 14));
    m.pole = surface(SurfaceKind::kPole, 2.56, 0.01, Hash(seed_, 15));
    return m;
  }

  // A building box; `street_faces` lists the faces that look onto a street and get facades.
  void PlanBuilding(const AxisBox& box, const std::vector<int>& street_faces) {
    std::array<int, kNumBoxFaces> materials;
    materials.fill(common_.plaster);
    materials[4] = materials[5] = common_.roof;
    const double height = box.hi[2] - box.lo[2];
    for (const int face : street_faces) {
      const int axis = face / 2;
      const int a = axis == 0 ? 1 : 0;
      FacadeSpec spec;
      spec.width_m = box.hi[a] - box.lo[a];
      spec.height_m = height;
      spec.texel_m = options_.facade_texel_m;
      spec.shop_front = rng_.Bernoulli(0.6);
      spec.ground_floor_m = rng_.Uniform(3.6, 4.6);
      spec.style = static_cast<WallStyle>(rng_.UniformInt(0, 4));
      const uint64_t facade_seed = Hash(seed_, 1000 + static_cast<uint64_t>(city_->num_facades));
      const int job = planner_.AddJob([=] { return MakeFacade(spec, facade_seed); });
      materials[static_cast<size_t>(face)] = planner_.FaceMaterial(box, face, job);
      ++city_->num_facades;
      PlanFacadeDecals(box, face, spec, facade_seed);
    }
    planner_.AddBox(box, materials);
  }

  // Posters and a shop sign: thin boxes in front of the facade whose texture changes with the
  // appearance knob (each has its own change_key, uniform in [0, 1)).
  void PlanFacadeDecals(const AxisBox& wall, int face, const FacadeSpec& spec, uint64_t seed) {
    const int axis = face / 2;
    const int a = axis == 0 ? 1 : 0;
    const bool outward_plus = face % 2 == 1;
    const double plane = outward_plus ? wall.hi[axis] : wall.lo[axis];
    auto decal = [&](double a0, double a1, double z0, double z1, double depth, uint64_t s,
                     bool sign) {
      double lo[3], hi[3];
      lo[a] = a0;
      hi[a] = a1;
      lo[2] = z0;
      hi[2] = z1;
      lo[axis] = outward_plus ? plane : plane - depth;
      hi[axis] = outward_plus ? plane + depth : plane;
      const AxisBox box = MakeBox(lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
      const double w = a1 - a0, h = z1 - z0;
      auto make = [=](uint64_t k) {
        return sign ? MakeShopSign(w, h, 0.01, k) : MakePoster(w, h, 0.01, k);
      };
      const int job = planner_.AddJob([=] { return make(Hash(s, 1)); });
      const int variant = planner_.AddJob([=] { return make(Hash(s, 2)); });
      const float key = static_cast<float>(HashToUnit(Hash(s, 3)));
      std::array<int, kNumBoxFaces> materials;
      for (int f = 0; f < kNumBoxFaces; ++f) {
        materials[static_cast<size_t>(f)] = planner_.FaceMaterial(box, f, job, variant, key);
      }
      planner_.AddBox(box, materials);
      ++city_->num_changeable;
    };
    const double W = spec.width_m;
    const double start = wall.lo[a];
    if (spec.shop_front && rng_.Bernoulli(0.8) && W > 3.0) {
      const double sw = std::min(W - 1.0, rng_.Uniform(2.0, 4.5));
      const double s0 = start + rng_.Uniform(0.5, W - 0.5 - sw);
      const double z0 = spec.ground_floor_m - 0.9;
      decal(s0, s0 + sw, z0, z0 + 0.6, 0.06, Hash(seed, 77), true);
    }
    // Poisson-like count with the configured mean.
    int posters = 0;
    double p = rng_.Uniform();
    double threshold = std::exp(-options_.posters_per_facade);
    double prod = p;
    while (prod > threshold && posters < 6) {
      ++posters;
      prod *= rng_.Uniform();
    }
    for (int k = 0; k < posters; ++k) {
      const double pw = rng_.Uniform(0.5, 1.2);
      const double ph = pw * rng_.Uniform(1.2, 1.6);
      if (W < pw + 0.6) break;
      const double p0 = start + rng_.Uniform(0.3, W - 0.3 - pw);
      const double z0 = rng_.Uniform(0.5, 1.0);
      decal(p0, p0 + pw, z0, z0 + ph, 0.01, Hash(seed, 200 + static_cast<uint64_t>(k)), false);
    }
  }

  double Height() { return rng_.Uniform(options_.min_height_m, options_.max_height_m); }

  void PlanBlocks() {
    const double hw = 0.5 * options_.street_width_m;
    const auto& xs = city_->street_x;
    const auto& ys = city_->street_y;
    for (size_t i = 0; i + 1 < xs.size(); ++i) {
      for (size_t j = 0; j + 1 < ys.size(); ++j) {
        const double x0 = xs[i] + hw, x1 = xs[i + 1] - hw;
        const double y0 = ys[j] + hw, y1 = ys[j + 1] - hw;
        const double xm = x0 + (x1 - x0) * rng_.Uniform(0.35, 0.65);
        const double ym = y0 + (y1 - y0) * rng_.Uniform(0.35, 0.65);
        PlanBuilding(MakeBox(x0, y0, 0, xm, ym, Height()), {0, 2});
        PlanBuilding(MakeBox(xm, y0, 0, x1, ym, Height()), {1, 2});
        PlanBuilding(MakeBox(x0, ym, 0, xm, y1, Height()), {0, 3});
        PlanBuilding(MakeBox(xm, ym, 0, x1, y1, Height()), {1, 3});
      }
    }
  }

  // Buildings along [from, to] on one axis, between `inner` and `outer` on the other.
  void PlanBand(int along_axis, double from, double to, double inner, double outer, int face) {
    double s = from;
    while (s < to - 1e-6) {
      double e = std::min(to, s + rng_.Uniform(8.0, 16.0));
      if (to - e < 5.0) e = to;
      const double h = Height();
      const double lo = std::min(inner, outer), hi = std::max(inner, outer);
      const AxisBox box =
          along_axis == 1 ? MakeBox(lo, s, 0, hi, e, h) : MakeBox(s, lo, 0, e, hi, h);
      PlanBuilding(box, {face});
      s = e;
    }
  }

  void PlanOuterRing() {
    const double hw = 0.5 * options_.street_width_m;
    const double d = options_.outer_depth_m;
    const auto& xs = city_->street_x;
    const auto& ys = city_->street_y;
    const double x_in0 = xs.front() - hw, x_in1 = xs.back() + hw;
    const double y_in0 = ys.front() - hw, y_in1 = ys.back() + hw;
    // West and east bands run the full height (they own the corners), south and north between.
    PlanBand(1, y_in0 - d, y_in1 + d, x_in0, x_in0 - d, 1);
    PlanBand(1, y_in0 - d, y_in1 + d, x_in1, x_in1 + d, 0);
    PlanBand(0, x_in0, x_in1, y_in0, y_in0 - d, 3);
    PlanBand(0, x_in0, x_in1, y_in1, y_in1 + d, 2);
  }

  // One clutter object at (along, lateral) of a street along `axis` (0: street along x).
  void PlanClutterObject(int axis, double along, double centre, int side) {
    const double hw = 0.5 * options_.street_width_m;
    const double lateral = centre + side * rng_.Uniform(hw - 1.3, hw - 0.4);
    auto box = [&](double a0, double a1, double l0, double l1, double z0, double z1) {
      return axis == 0 ? MakeBox(a0, l0, z0, a1, l1, z1) : MakeBox(l0, a0, z0, l1, a1, z1);
    };
    auto add = [&](const AxisBox& b, int material) {
      std::array<int, kNumBoxFaces> m;
      m.fill(material);
      planner_.AddBox(b, m);
    };
    const double kind = rng_.Uniform();
    if (kind < 0.25) {  // lamp post with its head reaching over the street
      const double h = rng_.Uniform(3.5, 4.5);
      add(box(along - 0.06, along + 0.06, lateral - 0.06, lateral + 0.06, 0.0, h), common_.pole);
      const double l0 = side > 0 ? lateral - 0.7 : lateral - 0.06;
      const double l1 = side > 0 ? lateral + 0.06 : lateral + 0.7;
      add(box(along - 0.09, along + 0.09, l0, l1, h, h + 0.15), common_.metal);
    } else if (kind < 0.45) {  // bollard
      add(box(along - 0.09, along + 0.09, lateral - 0.09, lateral + 0.09, 0.0, 0.9), common_.pole);
    } else if (kind < 0.65) {  // bin
      add(box(along - 0.28, along + 0.28, lateral - 0.28, lateral + 0.28, 0.0, 0.95),
          common_.metal);
    } else if (kind < 0.85) {  // crates, sometimes stacked
      const double s = rng_.Uniform(0.5, 0.9);
      add(box(along - 0.5 * s, along + 0.5 * s, lateral - 0.5 * s, lateral + 0.5 * s, 0.0, s),
          common_.crate);
      if (rng_.Bernoulli(0.5)) {
        const double t = s * rng_.Uniform(0.5, 0.8);
        const double o = rng_.Uniform(-0.1, 0.1);
        add(box(along - 0.5 * t + o, along + 0.5 * t + o, lateral - 0.5 * t, lateral + 0.5 * t, s,
                s + t),
            common_.crate);
      }
    } else {  // bench along the kerb
      add(box(along - 0.8, along + 0.8, lateral - 0.22, lateral + 0.22, 0.0, 0.45), common_.crate);
    }
  }

  void PlanClutter() {
    const double hw = 0.5 * options_.street_width_m;
    for (int axis = 0; axis < 2; ++axis) {
      // Streets along x sit at street_y and are cut into segments by street_x, and vice versa.
      const auto& centres = axis == 0 ? city_->street_y : city_->street_x;
      const auto& cuts = axis == 0 ? city_->street_x : city_->street_y;
      for (const double centre : centres) {
        for (size_t k = 0; k + 1 < cuts.size(); ++k) {
          for (const int side : {-1, 1}) {
            double s = cuts[k] + hw + 1.0 + rng_.Uniform(0.0, options_.clutter_spacing_m);
            while (s < cuts[k + 1] - hw - 1.0) {
              PlanClutterObject(axis, s, centre, side);
              s += options_.clutter_spacing_m * rng_.Uniform(0.5, 1.5);
            }
          }
        }
      }
    }
  }

  CityOptions options_;
  uint64_t seed_;
  City* city_;
  Planner planner_;
  Rng rng_;
  CommonMaterials common_{};
};

// The ground: asphalt with lane markings, crossings, manholes, patches and cracks on the roads;
// paving tiles and kerbs on the sidewalks.
Canvas MakeGround(const City& city, double x_min, double y_min, double x_max, double y_max,
                  uint64_t seed) {
  const CityOptions& o = city.options;
  Canvas c(x_max - x_min, y_max - y_min, o.ground_texel_m);
  const double hw = 0.5 * o.street_width_m;
  const double road = hw - o.sidewalk_width_m;
  auto nearest = [](const std::vector<double>& v, double x) {
    double best = 1e9;
    for (const double c : v) best = std::min(best, std::abs(x - c));
    return best;
  };
  const uint64_t crossing_seed = Hash(seed, 3);
  // Pattern: the hard-edged part (paint, tiles, kerb), supersampled by the caller.
  auto pattern = [&](double x, double y) -> float {
    const double dx = nearest(city.street_x, x);
    const double dy = nearest(city.street_y, y);
    const bool on_road = dx < road || dy < road;
    if (!on_road && (dx < hw || dy < hw)) {
      const double edge = std::min(dx < hw ? dx - road : 1e9, dy < hw ? dy - road : 1e9);
      if (edge < 0.15) return 0.72f;  // kerb stone
      const double tx = x - 0.4 * std::floor(x / 0.4), ty = y - 0.4 * std::floor(y / 0.4);
      if (tx < 0.012 || ty < 0.012) return 0.28f;
      const float v = HashToUnitF(Hash(seed, static_cast<uint64_t>(std::floor(x / 0.4) + 1e4),
                                       static_cast<uint64_t>(std::floor(y / 0.4) + 1e4)));
      return 0.5f + 0.12f * (v - 0.5f);
    }
    if (!on_road) return 0.4f;  // under buildings, never seen
    float v = -1.0f;
    // Dashed centre lines outside the intersections.
    if (dx < 0.06 && dy > hw + 0.5 && std::fmod(y + 1000.0, 6.0) < 3.0) v = 0.82f;
    if (dy < 0.06 && dx > hw + 0.5 && std::fmod(x + 1000.0, 6.0) < 3.0) v = 0.82f;
    // Zebra crossings on some approaches to an intersection, stop lines on the others.
    if (dx < road && dy > hw + 0.6 && dy < hw + 3.0) {
      const auto j = static_cast<int64_t>(std::lround(y / o.block_pitch_m * 2.0));
      if (HashToUnit(Hash(crossing_seed, static_cast<uint64_t>(j + 100))) < 0.6) {
        if (std::fmod(x + 1000.0, 0.9) < 0.45) v = 0.85f;
      } else if (dy < hw + 0.9) {
        v = 0.8f;
      }
    }
    if (dy < road && dx > hw + 0.6 && dx < hw + 3.0) {
      const auto i = static_cast<int64_t>(std::lround(x / o.block_pitch_m * 2.0));
      if (HashToUnit(Hash(crossing_seed, static_cast<uint64_t>(i + 200))) < 0.6) {
        if (std::fmod(y + 1000.0, 0.9) < 0.45) v = 0.85f;
      } else if (dx < hw + 0.9) {
        v = 0.8f;
      }
    }
    return v;  // < 0: asphalt, shaded with noise below
  };
  const double hu = 0.25 / c.texels_per_m_u(), hv = 0.25 / c.texels_per_m_v();
  const uint64_t asphalt_seed = Hash(seed, 4);
  const CoarseNoise coarse(c, 4.0, 3, asphalt_seed, x_min, y_min);
  const CoarseNoise fine(c, 0.25, 2, asphalt_seed + 1, x_min, y_min);
  ParallelFor(c.height(), o.num_threads, 16, [&](int j0, int j1) {
    for (int j = j0; j < j1; ++j) {
      const double y = y_min + c.Y(j);
      for (int i = 0; i < c.width(); ++i) {
        const double x = x_min + c.X(i);
        const float asphalt =
            0.24f + 0.1f * (coarse.At(i, j) - 0.5f) + 0.08f * (fine.At(i, j) - 0.5f);
        float sum = 0.0f;
        for (const double sx : {-hu, hu}) {
          for (const double sy : {-hv, hv}) {
            const float p = pattern(x + sx, y + sy);
            sum += p < 0.0f ? asphalt : p * (0.9f + 0.2f * (asphalt - 0.19f));
          }
        }
        // Aggregate: grain plus sparse bright stones.
        const float h = HashToUnitF(Hash(seed, static_cast<uint64_t>(j), static_cast<uint64_t>(i)));
        const float grain = 0.07f * (h - 0.5f) + (h > 0.985f ? 0.15f : 0.0f);
        c.at(i, j) = 0.25f * sum + grain;
      }
    }
  });
  // Manholes, patches, cracks and stains on every road segment.
  Rng rng(Hash(seed, 5));
  for (int axis = 0; axis < 2; ++axis) {
    const auto& centres = axis == 0 ? city.street_y : city.street_x;
    const auto& cuts = axis == 0 ? city.street_x : city.street_y;
    for (const double centre : centres) {
      for (size_t k = 0; k + 1 < cuts.size(); ++k) {
        auto at = [&](double along, double lateral, double* x, double* y) {
          *x = (axis == 0 ? along : centre + lateral) - x_min;
          *y = (axis == 0 ? centre + lateral : along) - y_min;
        };
        const double a0 = cuts[k] + hw, a1 = cuts[k + 1] - hw;
        for (int m = rng.UniformInt(1, 2); m > 0; --m) {
          double x, y;
          at(rng.Uniform(a0, a1), rng.Uniform(-road + 0.6, road - 0.6), &x, &y);
          c.FillEllipse(x, y, 0.34, 0.34, 0.42f);
          c.FillEllipse(x, y, 0.3, 0.3, 0.2f);
          for (double g = -0.24; g <= 0.24; g += 0.08) {
            c.FillRect(x + g - 0.015, y - 0.22, x + g + 0.015, y + 0.22, 0.33f);
          }
        }
        for (int m = rng.UniformInt(0, 2); m > 0; --m) {
          double x, y;
          at(rng.Uniform(a0, a1), rng.Uniform(-road, road), &x, &y);
          const double w = rng.Uniform(0.5, 2.5), h = rng.Uniform(0.5, 2.0);
          c.ScaleRect(x, y, x + w, y + h, static_cast<float>(rng.Uniform(0.75, 1.3)));
        }
        for (int m = rng.UniformInt(2, 5); m > 0; --m) {
          double x, y;
          at(rng.Uniform(a0, a1), rng.Uniform(-road, road), &x, &y);
          double heading = rng.Uniform(0.0, 2.0 * M_PI);
          for (int s = rng.UniformInt(20, 60); s > 0; --s) {
            c.FillEllipse(x, y, 0.012, 0.012, 0.08f, 0.8f);
            heading += rng.Uniform(-0.5, 0.5);
            x += 0.03 * std::cos(heading);
            y += 0.03 * std::sin(heading);
          }
        }
        for (int m = rng.UniformInt(1, 3); m > 0; --m) {
          double x, y;
          at(rng.Uniform(a0, a1), rng.Uniform(-road, road), &x, &y);
          c.FillEllipse(x, y, rng.Uniform(0.2, 0.6), rng.Uniform(0.15, 0.4), 0.08f, 0.35f);
        }
      }
    }
  }
  return c;
}

}  // namespace

core::Status CityOptions::Validate() const {
  auto bad = [](const std::string& what) { return core::InvalidArgument("city option " + what); };
  if (streets_x < 2 || streets_y < 2) return bad("streets_x and streets_y must be >= 2");
  if (!(street_width_m > 2.0 * sidewalk_width_m + 2.0)) {
    return bad("street_width_m must exceed 2 * sidewalk_width_m + 2");
  }
  if (!(block_pitch_m > street_width_m + 4.0))
    return bad("block_pitch_m must exceed street_width_m + 4");
  if (!(outer_depth_m > 1.0)) return bad("outer_depth_m must be > 1");
  if (!(min_height_m >= 3.0 && max_height_m >= min_height_m)) {
    return bad("heights must satisfy 3 <= min_height_m <= max_height_m");
  }
  if (!(facade_texel_m > 0.001 && ground_texel_m > 0.001)) return bad("texel sizes must be > 1 mm");
  if (!(clutter_spacing_m > 0.5)) return bad("clutter_spacing_m must be > 0.5");
  if (!(posters_per_facade >= 0.0)) return bad("posters_per_facade must be >= 0");
  if (num_threads < 1) return bad("num_threads must be >= 1");
  return core::Status::Ok();
}

Eigen::Vector2d City::NodePosition(int node) const {
  const int nx = static_cast<int>(street_x.size());
  return {street_x[static_cast<size_t>(node % nx)], street_y[static_cast<size_t>(node / nx)]};
}

std::vector<int> City::Neighbours(int node) const {
  const int nx = static_cast<int>(street_x.size());
  const int ny = static_cast<int>(street_y.size());
  const int i = node % nx, j = node / nx;
  std::vector<int> out;
  if (i > 0) out.push_back(NodeIndex(i - 1, j));
  if (i + 1 < nx) out.push_back(NodeIndex(i + 1, j));
  if (j > 0) out.push_back(NodeIndex(i, j - 1));
  if (j + 1 < ny) out.push_back(NodeIndex(i, j + 1));
  return out;
}

core::Expected<City> BuildCity(const CityOptions& options, uint64_t seed) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  City city;
  city.options = options;
  city.seed = seed;
  for (int i = 0; i < options.streets_x; ++i) city.street_x.push_back(i * options.block_pitch_m);
  for (int j = 0; j < options.streets_y; ++j) city.street_y.push_back(j * options.block_pitch_m);

  CityPlanner planner(options, seed, &city);
  planner.Plan();
  planner.planner().Build(&city.world, options.num_threads);

  const double margin = 0.5 * options.street_width_m + options.outer_depth_m;
  const double x_min = city.street_x.front() - margin, x_max = city.street_x.back() + margin;
  const double y_min = city.street_y.front() - margin, y_max = city.street_y.back() + margin;
  const Canvas ground = MakeGround(city, x_min, y_min, x_max, y_max, Hash(seed, 0x6E0u));
  Material m;
  m.texture = city.world.AddTexture(ground.ToTexture());
  m.u0_m = static_cast<float>(x_min);
  m.v0_m = static_cast<float>(y_min);
  m.texels_per_m_u = static_cast<float>(ground.texels_per_m_u());
  m.texels_per_m_v = static_cast<float>(ground.texels_per_m_v());
  city.world.SetGround(0.0f, city.world.AddMaterial(m));
  city.world.Finalize(2.0f);
  return city;
}

}  // namespace longmap::sim

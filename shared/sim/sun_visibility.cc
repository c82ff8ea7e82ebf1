#include "shared/sim/sun_visibility.h"

#include <algorithm>
#include <cmath>

#include "shared/sim/parallel.h"

namespace longmap::sim {
namespace {

constexpr int kFaceAxisA[3] = {1, 0, 0};
constexpr int kFaceAxisB[3] = {2, 2, 1};

}  // namespace

SunVisibility SunVisibility::Compute(const World& world, const Eigen::Vector3d& sun_W,
                                     double texel_m, int num_threads) {
  SunVisibility v;
  const float s[3] = {static_cast<float>(sun_W.x()), static_cast<float>(sun_W.y()),
                      static_cast<float>(sun_W.z())};
  const auto texel = static_cast<float>(texel_m);
  // Rectangles to sample: every sun-facing box face, then the ground under the boxes' extent.
  struct Job {
    Map map;
    int axis;
    float plane;   // the face's coordinate on its axis
    float normal;  // +-1 along the axis
  };
  std::vector<Job> jobs;
  const std::vector<AxisBox>& boxes = world.boxes();
  v.face_map_.assign(boxes.size() * kNumBoxFaces, -1);
  size_t total = 0;
  auto add_job = [&](float a0, float a1, float b0, float b1, int axis, float plane, float normal) {
    Job job;
    // One texel of margin: lookups near the border interpolate against a real sample.
    job.map.width = std::max(2, static_cast<int>(std::ceil((a1 - a0) / texel)) + 2);
    job.map.height = std::max(2, static_cast<int>(std::ceil((b1 - b0) / texel)) + 2);
    job.map.a0 = a0 - texel;
    job.map.b0 = b0 - texel;
    job.map.inv_texel = 1.0f / texel;
    job.map.offset = total;
    job.axis = axis;
    job.plane = plane;
    job.normal = normal;
    total += static_cast<size_t>(job.map.width) * job.map.height;
    jobs.push_back(job);
  };
  for (size_t b = 0; b < boxes.size(); ++b) {
    for (int face = 0; face < kNumBoxFaces; ++face) {
      const int axis = face / 2;
      const float normal = face % 2 == 0 ? -1.0f : 1.0f;
      if (normal * s[axis] <= 0.0f) continue;
      const int a = kFaceAxisA[axis], bb = kFaceAxisB[axis];
      v.face_map_[b * kNumBoxFaces + static_cast<size_t>(face)] = static_cast<int>(jobs.size());
      add_job(boxes[b].lo[a], boxes[b].hi[a], boxes[b].lo[bb], boxes[b].hi[bb], axis,
              normal > 0.0f ? boxes[b].hi[axis] : boxes[b].lo[axis], normal);
    }
  }
  if (!boxes.empty() && s[2] > 0.0f) {
    float lo[2] = {boxes[0].lo[0], boxes[0].lo[1]}, hi[2] = {boxes[0].hi[0], boxes[0].hi[1]};
    for (const AxisBox& b : boxes) {
      for (int k = 0; k < 2; ++k) {
        lo[k] = std::min(lo[k], b.lo[k]);
        hi[k] = std::max(hi[k], b.hi[k]);
      }
    }
    v.has_ground_ = true;
    add_job(lo[0], hi[0], lo[1], hi[1], 2, world.ground_z(), 1.0f);
  }
  v.samples_.assign(total, 0);
  ParallelFor(static_cast<int>(jobs.size()), num_threads, 1, [&](int begin, int end) {
    for (int k = begin; k < end; ++k) {
      const Job& job = jobs[static_cast<size_t>(k)];
      const int a = kFaceAxisA[job.axis], bb = kFaceAxisB[job.axis];
      for (int j = 0; j < job.map.height; ++j) {
        for (int i = 0; i < job.map.width; ++i) {
          float p[3];
          p[a] = job.map.a0 + (static_cast<float>(i) + 0.5f) * texel;
          p[bb] = job.map.b0 + (static_cast<float>(j) + 0.5f) * texel;
          p[job.axis] = job.plane + 2e-3f * job.normal;
          // The ground test inside Occluded would see the face's own ground contact: a face
          // point below ground level is dark anyway, and the ground itself starts above it.
          const bool lit = p[2] > world.ground_z() && !world.Occluded(p, s, 0.0f, 500.0f);
          v.samples_[job.map.offset + static_cast<size_t>(j) * job.map.width + i] = lit ? 255 : 0;
        }
      }
    }
  });
  for (const Job& job : jobs) v.maps_.push_back(job.map);
  if (v.has_ground_) {
    v.ground_ = v.maps_.back();
    v.maps_.pop_back();
  }
  return v;
}

float SunVisibility::Lookup(const Map& map, float a, float b) const {
  const float x = (a - map.a0) * map.inv_texel - 0.5f;
  const float y = (b - map.b0) * map.inv_texel - 0.5f;
  const float cx = std::clamp(x, 0.0f, static_cast<float>(map.width - 1) - 1e-3f);
  const float cy = std::clamp(y, 0.0f, static_cast<float>(map.height - 1) - 1e-3f);
  const int i = static_cast<int>(cx), j = static_cast<int>(cy);
  const float tx = cx - static_cast<float>(i), ty = cy - static_cast<float>(j);
  const uint8_t* r0 = &samples_[map.offset + static_cast<size_t>(j) * map.width + i];
  const uint8_t* r1 = r0 + map.width;
  const float top = r0[0] + (r0[1] - r0[0]) * tx;
  const float bottom = r1[0] + (r1[1] - r1[0]) * tx;
  return (top + (bottom - top) * ty) * (1.0f / 255.0f);
}

float SunVisibility::At(int object, int face, float a, float b) const {
  if (object == RayHit::kGround) {
    if (!has_ground_) return 0.0f;
    // Beyond the boxes nothing casts a shadow.
    const float x = (a - ground_.a0) * ground_.inv_texel, y = (b - ground_.b0) * ground_.inv_texel;
    if (x < 0.0f || y < 0.0f || x > ground_.width || y > ground_.height) return 1.0f;
    return Lookup(ground_, a, b);
  }
  const int m = face_map_[static_cast<size_t>(object) * kNumBoxFaces + static_cast<size_t>(face)];
  return m < 0 ? 0.0f : Lookup(maps_[static_cast<size_t>(m)], a, b);
}

}  // namespace longmap::sim

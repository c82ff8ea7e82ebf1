#include "mapper/optimization/visual_inertial_optimizer.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <thread>
#include <unordered_map>
#include <unordered_set>

#include <ceres/ceres.h>

#include "mapper/solve/ceres_solve.h"
#include "mapper/optimization/gauge_manifold.h"
#include "mapper/optimization/point_reprojection_factor.h"
#include "shared/core/log.h"
#include "shared/core/time.h"
#include "shared/core/union_find.h"
#include "shared/vio/imu_factor.h"
#include "shared/vio/imu_preintegration.h"
#include "shared/vio/pose_manifold.h"

namespace longmap::optimization {
namespace {

constexpr double kMaxGaugePitchRad = 1.4;  // ~80 deg: the gauge manifold's Euler angles degrade

struct MissionBlock {
  map::MissionId id;
  vio::PoseBlock T_G_M;
  bool base_frame_fixed = true;
  bool anchor = false;
  int component = -1;
  Eigen::Vector3d g_M = Eigen::Vector3d::Zero();
  sensors::ImuNoise noise;
  std::vector<ObservingCamera> cameras;  // by camera index
  std::vector<int> vertices;             // in time order
};

struct VertexBlock {
  map::VertexId id;
  const map::Vertex* vertex = nullptr;  // in the map (node-stable), for the keypoints
  core::TimeNs t_ns = 0;
  int mission = 0;
  vio::PoseBlock pose;
  vio::SpeedBiasBlock speed_bias;
  bool gauge_fixed = false;
  bool has_imu = false;
};

struct LandmarkBlock {
  map::LandmarkId id;
  int mission = 0;
  Eigen::Vector3d p_M = Eigen::Vector3d::Zero();
  std::vector<int> observations;  // indices into BatchState::observations
  bool active = true;
};

// 16 bytes: at 7.3M observations every byte here is 7 MB; the pixel and its sigma are read from
// the map's keypoint.
struct ObservationRef {
  int32_t vertex = 0;
  int32_t landmark = 0;
  int32_t keypoint = 0;
  int16_t camera = 0;
  bool rejected = false;
};

struct ImuLink {
  int from = 0;  // vertex indices, consecutive in one mission
  int to = 0;
  const map::ImuEdge* edge = nullptr;
};

// The optimizer's side table (STYLE.md: algorithms keep their state by id, not on entities): the
// parameter blocks Ceres works on, and the problem's observation and IMU links.
struct BatchState {
  std::vector<MissionBlock> missions;
  std::vector<VertexBlock> vertices;
  std::vector<LandmarkBlock> landmarks;
  std::vector<ObservationRef> observations;
  std::vector<ImuLink> imu_links;

  // The observed point in the IMU frame of the observing vertex, from the current blocks.
  Eigen::Vector3d PointInImu(const ObservationRef& o) const {
    const VertexBlock& v = vertices[o.vertex];
    const LandmarkBlock& l = landmarks[o.landmark];
    Eigen::Vector3d p_V = l.p_M;
    if (l.mission != v.mission) {
      const core::SE3 T_V_L = vio::FromPoseBlock(missions[v.mission].T_G_M.data()).Inverse() *
                              vio::FromPoseBlock(missions[l.mission].T_G_M.data());
      p_V = T_V_L * l.p_M;
    }
    return vio::FromPoseBlock(v.pose.data()).Inverse() * p_V;
  }
  const map::Keypoint& KeypointOf(const ObservationRef& o) const {
    return vertices[o.vertex].vertex->frames[o.camera].keypoints[o.keypoint];
  }
  // Reprojection error in pixels; false when the point cannot be projected.
  bool ErrorPx(const ObservationRef& o, double* error_px) const {
    Eigen::Vector2d uv;
    const ObservingCamera& camera = missions[vertices[o.vertex].mission].cameras[o.camera];
    if (!ProjectFromImu(camera, PointInImu(o), &uv)) return false;
    *error_px = (uv - KeypointOf(o).uv_px).norm();
    return true;
  }
};

class RecordingCallback final : public ceres::IterationCallback {
 public:
  RecordingCallback(int round, double time_offset_s, int iterations_before,
                    std::vector<IterationRecord>* history, core::ProgressReporter* progress)
      : round_(round),
        offset_s_(time_offset_s),
        before_(iterations_before),
        history_(history),
        progress_(progress) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    IterationRecord r;
    r.round = round_;
    r.iteration = s.iteration;
    r.cost = s.cost;
    r.cost_change = s.cost_change;
    r.gradient_max_norm = s.gradient_max_norm;
    r.step_successful = s.step_is_successful;
    r.linear_solver_iterations = s.linear_solver_iterations;
    r.iteration_time_s = s.iteration_time_in_seconds;
    r.cumulative_time_s = offset_s_ + s.cumulative_time_in_seconds;
    history_->push_back(r);
    LONGMAP_LOG_INFO(
        "optimize: round {} iteration {}: cost {:.6e} change {:.3e} |g| {:.3e} {} "
        "({:.2f} s, {} linear iterations)",
        r.round, r.iteration, r.cost, r.cost_change, r.gradient_max_norm,
        r.step_successful ? "accepted" : "rejected", r.iteration_time_s,
        r.linear_solver_iterations);
    if (progress_ != nullptr) progress_->Update(before_ + s.iteration);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  int round_;
  double offset_s_;
  int before_;
  std::vector<IterationRecord>* history_;
  core::ProgressReporter* progress_;
};

core::Status Collect(const map::Map& map, OptimizationReport* report, BatchState* state) {
  std::unordered_map<map::MissionId, int> mission_index;
  std::unordered_map<map::VertexId, int> vertex_index;
  for (const map::MissionId& id : map.mission_ids()) {
    const map::Mission& mission = map.mission(id);
    const std::vector<map::VertexId>& order = map.MissionVertices(id);
    if (!mission.base_frame_known) {
      report->skipped_missions.push_back(id.Hex() + ": base frame unknown");
      continue;
    }
    int imu_edges = 0;
    for (size_t i = 1; i < order.size(); ++i) {
      imu_edges += map.FindEdge(order[i - 1], order[i], map::EdgeType::kImu).valid() ? 1 : 0;
    }
    if (imu_edges == 0) {
      report->skipped_missions.push_back(id.Hex() + ": no IMU edges");
      continue;
    }
    if (const core::Status s = mission.rig.imu.noise.Validate(); !s.ok()) {
      return s.WithContext("mission " + id.Hex() + " IMU noise");
    }
    MissionBlock m;
    m.id = id;
    m.T_G_M = vio::ToPoseBlock(mission.T_G_M);
    m.g_M = Eigen::Vector3d(0.0, 0.0, -mission.rig.imu.gravity_mps2);
    m.noise = mission.rig.imu.noise;
    for (const sensors::RigCamera& c : mission.rig.cameras) {
      m.cameras.push_back(ObservingCamera::FromExtrinsics(&c.camera, c.T_I_C));
    }
    const int mi = static_cast<int>(state->missions.size());
    mission_index[id] = mi;
    for (const map::VertexId& vid : order) {
      const map::Vertex& v = map.vertex(vid);
      VertexBlock b;
      b.id = vid;
      b.vertex = &v;
      b.t_ns = v.t_ns;
      b.mission = mi;
      b.pose = vio::ToPoseBlock(v.T_M_I);
      b.speed_bias << v.v_M, v.gyro_bias, v.accel_bias;
      m.vertices.push_back(static_cast<int>(state->vertices.size()));
      vertex_index[vid] = static_cast<int>(state->vertices.size());
      state->vertices.push_back(b);
    }
    for (size_t i = 1; i < order.size(); ++i) {
      const map::EdgeId e = map.FindEdge(order[i - 1], order[i], map::EdgeType::kImu);
      if (!e.valid()) continue;
      const auto& imu = std::get<map::ImuEdge>(map.edge(e).data);
      if (imu.samples.empty()) continue;  // nothing to integrate: the pair stays visual only
      ImuLink link{vertex_index[order[i - 1]], vertex_index[order[i]], &imu};
      state->vertices[link.from].has_imu = state->vertices[link.to].has_imu = true;
      state->imu_links.push_back(link);
    }
    state->missions.push_back(std::move(m));
  }
  if (state->missions.empty()) {
    return core::FailedPrecondition("no mission with a known base frame and IMU edges to optimize");
  }

  // Good landmarks of included missions, with their observations from included vertices. Sorted
  // by id for a deterministic problem (the map's tables are unordered).
  std::vector<map::LandmarkId> landmark_ids;
  for (const auto& [id, landmark] : map.landmarks()) {
    if (landmark.quality == map::LandmarkQuality::kGood &&
        mission_index.count(landmark.mission_id)) {
      landmark_ids.push_back(id);
    }
  }
  std::sort(landmark_ids.begin(), landmark_ids.end());
  for (const map::LandmarkId& id : landmark_ids) {
    const map::Landmark& landmark = map.landmark(id);
    LandmarkBlock l;
    l.id = id;
    l.mission = mission_index.at(landmark.mission_id);
    l.p_M = landmark.p_M;
    const int li = static_cast<int>(state->landmarks.size());
    for (const map::Observation& o : landmark.observations) {
      const auto v = vertex_index.find(o.vertex_id);
      if (v == vertex_index.end()) continue;
      const map::Keypoint& kp =
          map.vertex(o.vertex_id).frames[o.camera_index].keypoints[o.keypoint_index];
      if (!(kp.uncertainty_px > 0.0) || !std::isfinite(kp.uncertainty_px)) {
        return core::InvalidArgument("vertex " + o.vertex_id.Hex() + " camera " +
                                     std::to_string(o.camera_index) + " keypoint " +
                                     std::to_string(o.keypoint_index) + ": uncertainty_px " +
                                     std::to_string(kp.uncertainty_px) + " is not > 0");
      }
      l.observations.push_back(static_cast<int>(state->observations.size()));
      state->observations.push_back(
          {v->second, li, o.keypoint_index, static_cast<int16_t>(o.camera_index), false});
    }
    if (l.observations.size() < 2) {
      state->observations.resize(state->observations.size() - l.observations.size());
      continue;
    }
    state->landmarks.push_back(std::move(l));
  }
  if (state->landmarks.empty()) {
    return core::FailedPrecondition(
        "no good landmark observed twice in the missions to optimize (run filter-landmarks "
        "first?)");
  }
  return core::Status::Ok();
}

// Components of missions linked by cross-mission observations, their anchors, and which base
// frames and first-vertex gauges are fixed (the rules in the header).
std::string FixGauge(const VisualInertialOptions& options, BatchState* state) {
  const int n = static_cast<int>(state->missions.size());
  core::UnionFind linked(static_cast<size_t>(n));
  for (const ObservationRef& o : state->observations) {
    const int a = state->vertices[o.vertex].mission, b = state->landmarks[o.landmark].mission;
    if (a != b) linked.Union(static_cast<size_t>(a), static_cast<size_t>(b));
  }
  std::unordered_set<int> anchored;
  int free_base_frames = 0, components = 0;
  for (int m = 0; m < n; ++m) {  // map order: the first mission of a component anchors it
    MissionBlock& mission = state->missions[m];
    const int root = static_cast<int>(linked.Find(static_cast<size_t>(m)));
    mission.component = root;
    mission.anchor = anchored.insert(root).second;
    components += mission.anchor ? 1 : 0;
    mission.base_frame_fixed =
        mission.anchor || !options.optimize_base_frames || linked.SetSize(static_cast<size_t>(m)) == 1;
    free_base_frames += mission.base_frame_fixed ? 0 : 1;
    if (mission.anchor || !mission.base_frame_fixed) {
      state->vertices[mission.vertices.front()].gauge_fixed = true;
    }
  }
  return std::to_string(components) +
         " co-observation component(s): each anchor mission's T_G_M and "
         "its first vertex's position and yaw fixed; " +
         std::to_string(free_base_frames) +
         " other base frame(s) optimized (with their first "
         "vertex's position and yaw fixed), the rest fixed";
}

// Observations of active landmarks that can be projected now, per landmark; landmarks left with
// fewer than two sit the round out.
std::vector<int> UsableObservations(const BatchState& state, const LandmarkBlock& l) {
  std::vector<int> usable;
  for (const int oi : l.observations) {
    const ObservationRef& o = state.observations[oi];
    double error_px = 0.0;
    if (!o.rejected && state.ErrorPx(o, &error_px)) usable.push_back(oi);
  }
  return usable;
}

// The factors live in deques owned here, not in the Problem: Ceres keeps a reference-count map
// entry for every cost function it owns (~64 bytes each, 0.5 GB at the paper's scale), and one
// heap block per factor costs its allocator header. Declared before `problem`, so destroyed after.
struct RoundProblem {
  std::deque<PointReprojectionFactor> same_mission_factors;
  std::deque<CrossMissionReprojectionFactor> cross_mission_factors;
  std::deque<vio::ImuFactor> imu_factors;
  std::unique_ptr<ceres::Problem> problem;
  std::unique_ptr<ceres::LossFunction> loss;
  std::shared_ptr<ceres::ParameterBlockOrdering> ordering;
  int64_t landmarks = 0, reprojection_terms = 0, cross_mission_terms = 0, imu_terms = 0;
};

RoundProblem BuildRound(const VisualInertialOptions& options, BatchState* state,
                        ceres::Manifold* pose_manifold, ceres::Manifold* gauge_manifold) {
  RoundProblem round;
  switch (options.loss) {
    case RobustLoss::kCauchy:
      round.loss = std::make_unique<ceres::CauchyLoss>(options.loss_scale);
      break;
    case RobustLoss::kHuber:
      round.loss = std::make_unique<ceres::HuberLoss>(options.loss_scale);
      break;
    case RobustLoss::kNone:
      break;
  }
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  round.problem = std::make_unique<ceres::Problem>(problem_options);
  ceres::Problem& problem = *round.problem;
  round.ordering = std::make_shared<ceres::ParameterBlockOrdering>();

  std::vector<bool> pose_added(state->vertices.size(), false);
  auto add_pose = [&](int vi) {
    if (pose_added[vi]) return;
    pose_added[vi] = true;
    VertexBlock& v = state->vertices[vi];
    problem.AddParameterBlock(v.pose.data(), 7, v.gauge_fixed ? gauge_manifold : pose_manifold);
    round.ordering->AddElementToGroup(v.pose.data(), 1);
  };
  std::vector<bool> base_frame_added(state->missions.size(), false);
  auto add_base_frame = [&](int mi) {
    if (base_frame_added[mi]) return;
    base_frame_added[mi] = true;
    MissionBlock& m = state->missions[mi];
    problem.AddParameterBlock(m.T_G_M.data(), 7, pose_manifold);
    if (m.base_frame_fixed) problem.SetParameterBlockConstant(m.T_G_M.data());
    round.ordering->AddElementToGroup(m.T_G_M.data(), 1);
  };

  for (const ImuLink& link : state->imu_links) {
    VertexBlock& i = state->vertices[link.from];
    VertexBlock& j = state->vertices[link.to];
    const MissionBlock& m = state->missions[i.mission];
    // Preintegrated about the current bias estimate of i (re-done every round).
    vio::ImuPreintegration pre(i.speed_bias.segment<3>(3), i.speed_bias.segment<3>(6), m.noise);
    pre.IntegrateRange(link.edge->samples, i.t_ns, j.t_ns);
    // A span the IMU does not constrain (no sample, or one: its noise has rank 6 of 9, a map
    // recorded across a dropout or a looped replay's seam) gets no factor instead of an abort.
    if (!pre.SqrtInformation().ok()) continue;
    add_pose(link.from);
    add_pose(link.to);
    round.ordering->AddElementToGroup(i.speed_bias.data(), 1);  // idempotent
    round.ordering->AddElementToGroup(j.speed_bias.data(), 1);
    problem.AddResidualBlock(&round.imu_factors.emplace_back(pre, m.g_M), nullptr, i.pose.data(),
                             i.speed_bias.data(), j.pose.data(), j.speed_bias.data());
    ++round.imu_terms;
  }

  for (LandmarkBlock& l : state->landmarks) {
    if (!l.active) continue;
    const std::vector<int> usable = UsableObservations(*state, l);
    if (usable.size() < 2) continue;
    problem.AddParameterBlock(l.p_M.data(), 3);
    round.ordering->AddElementToGroup(l.p_M.data(), 0);
    ++round.landmarks;
    for (const int oi : usable) {
      const ObservationRef& o = state->observations[oi];
      const map::Keypoint& kp = state->KeypointOf(o);
      VertexBlock& v = state->vertices[o.vertex];
      const ObservingCamera* camera = &state->missions[v.mission].cameras[o.camera];
      add_pose(o.vertex);
      if (l.mission == v.mission) {
        problem.AddResidualBlock(&round.same_mission_factors.emplace_back(camera, &kp),
                                 round.loss.get(), v.pose.data(), l.p_M.data());
      } else {
        add_base_frame(v.mission);
        add_base_frame(l.mission);
        problem.AddResidualBlock(&round.cross_mission_factors.emplace_back(camera, &kp),
                                 round.loss.get(), v.pose.data(),
                                 state->missions[v.mission].T_G_M.data(),
                                 state->missions[l.mission].T_G_M.data(), l.p_M.data());
        ++round.cross_mission_terms;
      }
      ++round.reprojection_terms;
    }
  }
  return round;
}

ceres::Solver::Options SolverOptions(const VisualInertialOptions& options, int max_iterations,
                                     size_t num_vertices) {
  // num_threads 0 means every hardware thread.
  const int num_threads = options.num_threads > 0
                              ? options.num_threads
                              : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  ceres::Solver::Options s =
      solve::LevenbergMarquardtOptions(max_iterations, options.function_tolerance, num_threads);
  s.gradient_tolerance = options.gradient_tolerance;
  s.parameter_tolerance = options.parameter_tolerance;
  s.initial_trust_region_radius = 1e5;  // maplab's
  s.max_trust_region_radius = 1e20;
  s.jacobi_scaling = true;
  const bool iterative = options.linear_solver == LinearSolver::kIterativeSchur ||
                         (options.linear_solver == LinearSolver::kAuto &&
                          num_vertices >= static_cast<size_t>(kAutoSparseSchurMaxVertices));
  if (iterative) {
    s.linear_solver_type = ceres::ITERATIVE_SCHUR;
    s.preconditioner_type = ceres::SCHUR_JACOBI;
  } else {
    s.linear_solver_type = ceres::SPARSE_SCHUR;
    s.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  }
  return s;
}

// After a round: unlink outliers from the map, re-evaluate the landmarks that lost observers.
void RejectOutliers(const VisualInertialOptions& options, map::Map* map, BatchState* state,
                    OptimizationReport* report) {
  double error_sum_px = 0.0;
  int64_t kept = 0;
  for (LandmarkBlock& l : state->landmarks) {
    if (!l.active) continue;
    bool lost = false;
    for (const int oi : l.observations) {
      ObservationRef& o = state->observations[oi];
      if (o.rejected) continue;
      double error_px = 0.0;
      if (state->ErrorPx(o, &error_px) && error_px <= options.max_reprojection_error_px) {
        error_sum_px += error_px;
        ++kept;
        continue;
      }
      o.rejected = lost = true;
      const core::Status removed =
          map->RemoveObservation({state->vertices[o.vertex].id, o.camera, o.keypoint});
      LONGMAP_CHECK(removed.ok(), removed.ToString());  // the link was read from this map
      ++report->rejected_observations;
    }
    if (!lost) continue;
    map::Landmark& landmark = map->MutableLandmark(l.id);
    if (landmark_quality::EvaluateLandmarkQuality(*map, landmark, options.quality) !=
        map::LandmarkQuality::kGood) {
      landmark.quality = map::LandmarkQuality::kBad;
      l.active = false;
      ++report->landmarks_marked_bad;
    }
  }
  report->mean_reprojection_error_px = kept > 0 ? error_sum_px / static_cast<double>(kept) : 0.0;
}

void WriteBack(const BatchState& state, map::Map* map) {
  for (const MissionBlock& m : state.missions) {
    if (!m.base_frame_fixed) map->MutableMission(m.id).T_G_M = vio::FromPoseBlock(m.T_G_M.data());
  }
  for (const VertexBlock& b : state.vertices) {
    map::Vertex& v = map->MutableVertex(b.id);
    v.T_M_I = vio::FromPoseBlock(b.pose.data());
    if (!b.has_imu) continue;
    v.v_M = b.speed_bias.head<3>();
    v.gyro_bias = b.speed_bias.segment<3>(3);
    v.accel_bias = b.speed_bias.segment<3>(6);
  }
  for (const LandmarkBlock& l : state.landmarks) map->MutableLandmark(l.id).p_M = l.p_M;
}

double SecondsSince(core::TimeNs start_ns) {
  return core::NsToSeconds(core::MonotonicClock::Instance().NowNs() - start_ns);
}

}  // namespace

const char* RobustLossName(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kCauchy:
      return "cauchy";
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kNone:
      return "none";
  }
  return "unknown";
}

core::Expected<RobustLoss> RobustLossFromName(const std::string& name) {
  for (RobustLoss loss : {RobustLoss::kCauchy, RobustLoss::kHuber, RobustLoss::kNone}) {
    if (name == RobustLossName(loss)) return loss;
  }
  return core::InvalidArgument("expected cauchy, huber or none, got '" + name + "'");
}

const char* LinearSolverName(LinearSolver solver) {
  switch (solver) {
    case LinearSolver::kAuto:
      return "auto";
    case LinearSolver::kSparseSchur:
      return "sparse_schur";
    case LinearSolver::kIterativeSchur:
      return "iterative_schur";
  }
  return "unknown";
}

core::Expected<LinearSolver> LinearSolverFromName(const std::string& name) {
  for (LinearSolver solver :
       {LinearSolver::kAuto, LinearSolver::kSparseSchur, LinearSolver::kIterativeSchur}) {
    if (name == LinearSolverName(solver)) return solver;
  }
  return core::InvalidArgument("expected auto, sparse_schur or iterative_schur, got '" + name +
                               "'");
}

core::Status VisualInertialOptions::Validate() const {
  auto fail = [](const std::string& field, const std::string& what) {
    return core::InvalidArgument("optimize option " + field + ": " + what);
  };
  if (max_iterations < 1)
    return fail("max_iterations", "expected >= 1, got " + std::to_string(max_iterations));
  if (iterations_per_round < 1) {
    return fail("iterations_per_round",
                "expected >= 1, got " + std::to_string(iterations_per_round));
  }
  if (!(max_reprojection_error_px > 0.0)) {
    return fail("max_reprojection_error_px",
                "expected > 0, got " + std::to_string(max_reprojection_error_px));
  }
  if (!(loss_scale > 0.0))
    return fail("loss_scale", "expected > 0, got " + std::to_string(loss_scale));
  if (num_threads < 0)
    return fail("num_threads", "expected >= 0, got " + std::to_string(num_threads));
  if (!(function_tolerance >= 0.0) || !(gradient_tolerance >= 0.0) ||
      !(parameter_tolerance >= 0.0)) {
    return fail("*_tolerance", "expected >= 0");
  }
  return quality.Validate();
}

core::Expected<OptimizationReport> OptimizeVisualInertial(map::Map* map,
                                                          const VisualInertialOptions& options,
                                                          core::ProgressReporter* progress) {
  LONGMAP_CHECK(map != nullptr, "OptimizeVisualInertial: null map");
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  const core::TimeNs start_ns = core::MonotonicClock::Instance().NowNs();
  OptimizationReport report;
  BatchState state;
  LONGMAP_RETURN_IF_ERROR(Collect(*map, &report, &state));
  report.gauge = FixGauge(options, &state);
  for (const VertexBlock& v : state.vertices) {
    if (v.gauge_fixed &&
        std::abs(RollPitchYaw(vio::FromPoseBlock(v.pose.data()).R()).y()) > kMaxGaugePitchRad) {
      return core::FailedPrecondition("vertex " + v.id.Hex() +
                                      ": the gauge vertex is pitched beyond 80 deg (gimbal lock)");
    }
  }
  report.missions = static_cast<int>(state.missions.size());
  report.vertices = static_cast<int64_t>(state.vertices.size());

  vio::PoseManifold pose_manifold;
  PositionYawFixedManifold gauge_manifold;
  int remaining = options.max_iterations;
  double time_offset_s = 0.0;
  while (remaining > 0) {
    const core::TimeNs build_start_ns = core::MonotonicClock::Instance().NowNs();
    RoundProblem round = BuildRound(options, &state, &pose_manifold, &gauge_manifold);
    report.build_seconds += SecondsSince(build_start_ns);
    report.landmarks = round.landmarks;
    report.reprojection_terms = round.reprojection_terms;
    report.cross_mission_terms = round.cross_mission_terms;
    report.imu_terms = round.imu_terms;
    if (round.reprojection_terms == 0) {
      return core::FailedPrecondition("no reprojection term left to optimize");
    }
    ceres::Solver::Options solver_options = SolverOptions(
        options, std::min(remaining, options.iterations_per_round), state.vertices.size());
    solver_options.linear_solver_ordering = round.ordering;
    RecordingCallback callback(report.rounds + 1, time_offset_s, report.iterations, &report.history,
                               progress);
    solver_options.callbacks.push_back(&callback);
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, round.problem.get(), &summary);
    ++report.rounds;
    if (summary.termination_type == ceres::FAILURE) {
      return core::FailedPrecondition("round " + std::to_string(report.rounds) +
                                      ": Ceres failed: " + summary.message);
    }
    const int done = solve::StepsTaken(summary);
    report.iterations += done;
    if (report.rounds == 1) report.initial_cost = summary.initial_cost;
    report.final_cost = summary.final_cost;
    report.solve_seconds += summary.total_time_in_seconds;
    report.minimizer_seconds += summary.minimizer_time_in_seconds;
    report.termination = summary.message;
    time_offset_s += summary.total_time_in_seconds;
    remaining -= std::max(done, 1);

    WriteBack(state, map);
    const int64_t rejected_before = report.rejected_observations;
    RejectOutliers(options, map, &state, &report);
    LONGMAP_LOG_INFO(
        "optimize: round {}: {} iterations, cost {:.6e} -> {:.6e}, {} observations "
        "rejected, mean reprojection error {:.3f} px",
        report.rounds, done, summary.initial_cost, summary.final_cost,
        report.rejected_observations - rejected_before, report.mean_reprojection_error_px);
    const bool converged = summary.termination_type == ceres::CONVERGENCE;
    if (converged && report.rejected_observations == rejected_before) break;
  }
  report.total_seconds = SecondsSince(start_ns);
  return report;
}

}  // namespace longmap::optimization

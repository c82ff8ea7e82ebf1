#include "mapper/ingest/ingest.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>

#include "shared/core/time.h"
#include "shared/eval/ate.h"

namespace longmap::ingest {
namespace {

double MsSince(core::TimeNs start_ns) {
  return core::NsToMilliseconds(core::MonotonicClock::Instance().NowNs() - start_ns);
}
core::TimeNs Now() { return core::MonotonicClock::Instance().NowNs(); }

// The frames to process: (cam0 index, cam1 index or -1).
std::vector<std::pair<size_t, int64_t>> FrameList(const io::AslDataset& dataset, bool stereo,
                                                  int64_t* unpaired) {
  std::vector<std::pair<size_t, int64_t>> frames;
  if (!stereo) {
    for (size_t i = 0; i < dataset.frames(0).size(); ++i) frames.emplace_back(i, -1);
    return frames;
  }
  const io::StereoPairing pairing = dataset.PairFrames(0, 1, 0);
  *unpaired = static_cast<int64_t>(pairing.unpaired_first + pairing.unpaired_second);
  for (const auto& [a, b] : pairing.pairs) frames.emplace_back(a, static_cast<int64_t>(b));
  return frames;
}

// Keypoints of one camera with their BRISK descriptors; a point BRISK cannot describe is left
// out. Appends (track id, keypoint index) of every kept point to `tracks`.
core::Status AddCameraKeypoints(const features::BriskDescriber& brisk, const cv::Mat& image,
                                const std::vector<features::TrackId>& track_ids,
                                const std::vector<cv::Point2f>& points, double sigma_px,
                                map::VisualFrame* frame,
                                std::vector<std::pair<uint64_t, int>>* tracks) {
  LONGMAP_ASSIGN_OR_RETURN(const features::BriskDescriptors d, brisk.Describe(image, points));
  for (size_t i = 0; i < points.size(); ++i) {
    if (!d.valid[i]) continue;
    map::Keypoint kp;
    kp.uv_px = Eigen::Vector2d(points[i].x, points[i].y);
    kp.scale_px = d.size_px[i];
    kp.orientation_rad = d.angle_deg[i] * M_PI / 180.0;
    kp.uncertainty_px = sigma_px;
    tracks->emplace_back(track_ids[i].value(), static_cast<int>(frame->size()));
    frame->AddKeypoint(kp, d.descriptors.ptr<uint8_t>(static_cast<int>(i)),
                       static_cast<int64_t>(track_ids[i].value()));
  }
  return core::Status::Ok();
}

}  // namespace

core::Expected<TrajectoryAccuracy> EvaluateMissionAccuracy(const map::Map& map,
                                                           const map::MissionId& mission_id,
                                                           eval::AlignmentMethod alignment) {
  if (!map.HasMission(mission_id)) {
    return core::InvalidArgument("EvaluateMissionAccuracy: no mission " + mission_id.Hex());
  }
  std::vector<Eigen::Vector3d> p_E, p_W;
  for (const map::VertexId& id : map.MissionVertices(mission_id)) {
    const map::Vertex& v = map.vertex(id);
    if (!v.T_W_I_ground_truth) continue;
    p_E.push_back(v.T_M_I.t());
    p_W.push_back(v.T_W_I_ground_truth->t());
  }
  if (p_E.size() < 3) {
    return core::InvalidArgument("EvaluateMissionAccuracy: mission " + mission_id.Hex() + " has " +
                                 std::to_string(p_E.size()) +
                                 " vertices with ground truth, need >= 3");
  }
  LONGMAP_ASSIGN_OR_RETURN(const eval::Sim3Transform S, eval::Align(p_E, p_W, alignment));
  std::vector<Eigen::Vector3d> aligned;
  aligned.reserve(p_E.size());
  for (const Eigen::Vector3d& p : p_E) aligned.push_back(S * p);
  const eval::AteResult ate = eval::ComputeAte(p_W, aligned);
  TrajectoryAccuracy a;
  a.alignment = alignment;
  a.num_poses = static_cast<int64_t>(p_E.size());
  a.ate_rmse_m = ate.stats_m.rmse;
  a.ate_max_m = ate.stats_m.max;
  for (size_t k = 1; k < p_W.size(); ++k) a.ground_truth_distance_m += (p_W[k] - p_W[k - 1]).norm();
  a.ate_percent =
      a.ground_truth_distance_m > 0.0 ? 100.0 * a.ate_rmse_m / a.ground_truth_distance_m : 0.0;
  a.scale = S.scale;
  return a;
}

core::Expected<IngestResult> IngestDataset(const io::AslDataset& dataset, const sensors::Rig& rig,
                                           const IngestOptions& options,
                                           const std::string& mission_name,
                                           core::ProgressReporter* progress) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  LONGMAP_ASSIGN_OR_RETURN(std::unique_ptr<vio::Odometry> odometry,
                           vio::Odometry::Create(rig, options.vio));
  // The rig the engine runs on (camera 0, plus camera 1 for stereo) is the mission's: a vertex has
  // one frame per camera the engine tracked in.
  const sensors::Rig& vio_rig = odometry->rig();
  const bool stereo = vio_rig.cameras.size() >= 2;
  if (dataset.num_cameras() < vio_rig.cameras.size()) {
    return core::InvalidArgument("ingest: the rig has " + std::to_string(vio_rig.cameras.size()) +
                                 " cameras in use, the dataset '" + dataset.mav0_dir() + "' " +
                                 std::to_string(dataset.num_cameras()));
  }
  const features::BriskDescriber brisk(options.brisk);
  map::IdGenerator ids = options.id_seed != 0 ? map::IdGenerator(options.id_seed)
                                              : map::IdGenerator::FromEntropy();

  IngestResult result;
  map::Mission mission;
  mission.id = ids.Next<map::MissionId>();
  mission.name = mission_name;
  mission.rig = vio_rig;
  result.mission_id = mission.id;
  LONGMAP_RETURN_IF_ERROR(result.map.AddMission(std::move(mission)));

  const std::vector<std::pair<size_t, int64_t>> frames =
      FrameList(dataset, stereo, &result.unpaired_frames);
  const std::vector<sensors::ImuSample>& imu = dataset.imu();
  const core::TimeNs max_gt_gap_ns = core::SecondsToNs(options.max_ground_truth_gap_s);
  TrackCollector tracks;
  size_t next_imu = 0;
  size_t edge_imu_begin = 0;  // first sample of the next IMU edge
  map::VertexId previous_vertex;
  core::TimeNs previous_t_ns = 0;
  bool in_gap = true;
  int segment = -1;
  std::vector<cv::Mat> images(vio_rig.cameras.size());

  for (const auto& [index0, index1] : frames) {
    const core::TimeNs t_ns = dataset.frames(0)[index0].t_ns + rig.time_offset_ns;
    core::TimeNs start = Now();
    LONGMAP_ASSIGN_OR_RETURN(images[0], dataset.LoadImage(0, index0));
    if (stereo) {
      LONGMAP_ASSIGN_OR_RETURN(images[1], dataset.LoadImage(1, static_cast<size_t>(index1)));
    }
    result.timings.decode_ms.push_back(MsSince(start));
    while (next_imu < imu.size() && imu[next_imu].t_ns <= t_ns) {
      LONGMAP_RETURN_IF_ERROR(odometry->AddImu(imu[next_imu]));
      ++next_imu;
    }
    core::Expected<vio::OdometryResult> added = odometry->AddFrame(t_ns, images);
    if (!added.ok()) {
      return added.status().WithContext(
          "ingest: " + dataset.ImagePath(0, index0) +
          (stereo ? " + " + dataset.ImagePath(1, static_cast<size_t>(index1)) : ""));
    }
    const vio::OdometryResult& frame = *added;
    const vio::VioResult& vio = frame.vio;
    result.timings.frame_cpu_ms.push_back(frame.timing.total_cpu_ms());
    result.timings.frontend_ms.push_back(frame.timing.frontend_ms);
    result.timings.vio_ms.push_back(frame.timing.estimator_ms);
    result.timings.frame_ms.push_back(frame.timing.total_ms());
    ++result.frames;
    if (progress != nullptr) progress->Add();
    if (vio.status == vio::VioStatus::kLost) ++result.frames_lost;
    if (vio.status != vio::VioStatus::kTracking) {
      ++result.frames_no_state;
      in_gap = true;
      continue;
    }

    map::Vertex vertex;
    vertex.id = ids.Next<map::VertexId>();
    vertex.mission_id = result.mission_id;
    vertex.t_ns = t_ns;
    vertex.T_M_I = vio.state.T_M_I;
    vertex.v_M = vio.state.v_M;
    vertex.accel_bias = vio.state.accel_bias;
    vertex.gyro_bias = vio.state.gyro_bias;
    vertex.frames.resize(vio_rig.cameras.size());
    if (const auto& gt = dataset.ground_truth()) {
      vertex.T_W_I_ground_truth = io::InterpolatePose(*gt, t_ns, max_gt_gap_ns);
    }
    start = Now();
    std::vector<std::vector<std::pair<uint64_t, int>>> camera_tracks(vio_rig.cameras.size());
    const double sigma_px = options.vio.estimator.default_sigma_px;
    LONGMAP_RETURN_IF_ERROR(AddCameraKeypoints(brisk, images[0], frame.features.track_ids,
                                               frame.features.points_px, sigma_px,
                                               &vertex.frames[0], &camera_tracks[0]));
    if (stereo) {
      LONGMAP_RETURN_IF_ERROR(AddCameraKeypoints(brisk, images[1], frame.stereo.track_ids,
                                                 frame.stereo.points_px, sigma_px,
                                                 &vertex.frames[1], &camera_tracks[1]));
    }
    result.timings.descriptors_ms.push_back(MsSince(start));
    const map::VertexId vertex_id = vertex.id;
    LONGMAP_RETURN_IF_ERROR(result.map.AddVertex(std::move(vertex)));

    if (in_gap) {
      ++segment;
      result.segment_starts.push_back(vertex_id);
      in_gap = false;
    }
    for (size_t c = 0; c < camera_tracks.size(); ++c) {
      for (const auto& [track, keypoint] : camera_tracks[c]) {
        tracks.Add(segment, track, map::Observation{vertex_id, static_cast<int>(c), keypoint});
      }
    }
    if (previous_vertex.valid()) {
      // Every raw sample in [t_prev, t]: the boundary sample belongs to both edges.
      map::ImuEdge edge;
      while (edge_imu_begin < imu.size() && imu[edge_imu_begin].t_ns < previous_t_ns) {
        ++edge_imu_begin;
      }
      for (size_t k = edge_imu_begin; k < imu.size() && imu[k].t_ns <= t_ns; ++k) {
        edge.samples.push_back(imu[k]);
      }
      LONGMAP_RETURN_IF_ERROR(
          result.map.AddEdge(map::Edge{ids.Next<map::EdgeId>(), previous_vertex, vertex_id,
                                       std::move(edge)}));
    }
    previous_vertex = vertex_id;
    previous_t_ns = t_ns;
  }
  result.num_resets = odometry->num_resets();
  if (result.map.num_vertices() == 0) {
    return core::FailedPrecondition("ingest: the VIO produced no state on any of the " +
                                    std::to_string(result.frames) + " frames of '" +
                                    dataset.mav0_dir() + "'");
  }

  LONGMAP_ASSIGN_OR_RETURN(result.landmarks,
                           AddTrackLandmarks(tracks.tracks(), result.mission_id, options.landmarks,
                                             &ids, &result.map));
  const std::vector<map::VertexId>& vertices = result.map.MissionVertices(result.mission_id);
  for (size_t k = 1; k < vertices.size(); ++k) {
    result.distance_m += (result.map.vertex(vertices[k]).T_M_I.t() -
                          result.map.vertex(vertices[k - 1]).T_M_I.t())
                             .norm();
  }
  if (dataset.ground_truth()) {
    const core::Expected<TrajectoryAccuracy> accuracy = EvaluateMissionAccuracy(
        result.map, result.mission_id,
        stereo ? eval::AlignmentMethod::kSe3 : eval::AlignmentMethod::kSim3);
    if (accuracy.ok()) result.accuracy = *accuracy;
  }
  return result;
}

}  // namespace longmap::ingest

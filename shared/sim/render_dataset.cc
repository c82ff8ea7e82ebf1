#include "shared/sim/render_dataset.h"

#include <memory>

#include "shared/core/log.h"
#include "shared/core/progress.h"
#include "shared/io/asl_dataset.h"
#include "shared/io/calibration.h"
#include "shared/io/trajectory.h"
#include "shared/sim/noise.h"
#include "shared/sim/sampled_trajectory.h"
#include "shared/sim/sim_rig.h"

namespace longmap::sim {

core::Expected<RenderDatasetSummary> GenerateRenderedDataset(const std::string& out_dir,
                                                             const RenderDatasetOptions& options,
                                                             bool show_progress) {
  if (!(options.appearance_change >= 0.0 && options.appearance_change <= 1.0)) {
    return core::InvalidArgument("appearance change must be in [0, 1]");
  }
  LONGMAP_ASSIGN_OR_RETURN(const io::TrajectoryFormat format,
                           io::DetectTrajectoryFormat(options.groundtruth_path));
  if (format == io::TrajectoryFormat::kKitti) {
    return core::InvalidArgument(options.groundtruth_path +
                                 ": KITTI poses have no timestamps; give EuRoC or TUM");
  }
  LONGMAP_ASSIGN_OR_RETURN(io::Trajectory given,
                           io::ReadTrajectory(options.groundtruth_path, format));
  sensors::Rig rig = DefaultSimRig(true);
  if (!options.calib_path.empty()) {
    LONGMAP_ASSIGN_OR_RETURN(rig, io::ReadRigCalibration(options.calib_path));
  }
  RenderDatasetSummary summary;

  // Frame poses, IMU and ground truth.
  SessionInput input;
  input.t0_ns = given.poses.empty() ? 0 : given.poses.front().t_ns;
  std::unique_ptr<Trajectory> trajectory;
  if (!options.imu_path.empty()) {
    LONGMAP_ASSIGN_OR_RETURN(InterpolatedTrajectory interpolated,
                             InterpolatedTrajectory::Create(given));
    trajectory = std::make_unique<InterpolatedTrajectory>(std::move(interpolated));
    LONGMAP_ASSIGN_OR_RETURN(const std::vector<sensors::ImuSample> imu,
                             io::ReadAslImuCsv(options.imu_path));
    const core::TimeNs t1 = given.poses.back().t_ns;
    for (const sensors::ImuSample& s : imu) {
      if (s.t_ns >= input.t0_ns && s.t_ns <= t1) input.imu.push_back(s);
    }
    if (input.imu.empty()) {
      return core::InvalidArgument(options.imu_path +
                                   ": no IMU sample inside the trajectory's time span");
    }
    given.source_format = io::TrajectoryFormat::kEuroc;
    input.ground_truth = given;
    summary.imu_copied = true;
  } else {
    LONGMAP_ASSIGN_OR_RETURN(PoseSplineTrajectory spline,
                             PoseSplineTrajectory::Create(given, options.spline_knot_s));
    trajectory = std::make_unique<PoseSplineTrajectory>(std::move(spline));
    ImuData imu =
        SynthesizeImu(*trajectory, rig.imu, input.t0_ns, options.imu, Hash(options.seed, 0x1Eu));
    input.imu = std::move(imu.samples);
    input.ground_truth = ToGroundTruthTrajectory(imu.ground_truth);
  }
  input.trajectory = trajectory.get();

  // The room around every camera position (cameras may sit off the body).
  std::vector<Eigen::Vector3d> path;
  for (double t = 0.0; t <= trajectory->duration_s(); t += 0.1) {
    const core::SE3 T_W_I = trajectory->Evaluate(t).T_W_I;
    for (const sensors::RigCamera& c : rig.cameras) path.push_back((T_W_I * c.T_I_C).t());
  }
  RoomOptions room_options = options.room;
  room_options.num_threads = options.render.num_threads;
  LONGMAP_ASSIGN_OR_RETURN(const Room room, BuildRoom(path, room_options, options.seed));
  summary.room_size_m = room.hi_W - room.lo_W;
  LONGMAP_LOG_INFO("sim render: room {:.1f} x {:.1f} x {:.1f} m, {} clutter objects",
                   summary.room_size_m.x(), summary.room_size_m.y(), summary.room_size_m.z(),
                   room.num_clutter);

  input.appearance = Appearance::FromChange(options.appearance_change, options.seed);
  input.noise_seed = Hash(options.seed, 0x1A6Eu);
  const SessionRenderer renderer(&room.world, rig, options.render);
  std::unique_ptr<core::ProgressReporter> progress;
  if (show_progress) {
    core::ProgressOptions p;
    p.label = "images";
    p.total = static_cast<int64_t>(
        renderer.FrameTimes(input.t0_ns, trajectory->duration_s()).size() * rig.cameras.size());
    progress = std::make_unique<core::ProgressReporter>(p);
  }
  LONGMAP_ASSIGN_OR_RETURN(summary.session,
                           renderer.Write(out_dir, input, options.session, progress.get()));
  if (progress) progress->Finish();
  return summary;
}

}  // namespace longmap::sim

#include "shared/sim/city_dataset.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <utility>

#include "shared/core/log.h"
#include "shared/core/progress.h"
#include "shared/sim/noise.h"
#include "shared/sim/sim_rig.h"

namespace longmap::sim {
namespace {

constexpr core::TimeNs kSessionSpacingNs = 30LL * 24 * 3600 * core::kNsPerSecond;

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

core::Status CityDatasetOptions::Validate() const {
  if (sessions < 1 || sessions > 100) {
    return core::InvalidArgument("sessions must be in [1, 100], got " + std::to_string(sessions));
  }
  if (!(duration_s > 0.0 && duration_s <= 3600.0)) {
    return core::InvalidArgument("duration_s must be in (0, 3600], got " +
                                 std::to_string(duration_s));
  }
  if (!(appearance_change >= 0.0 && appearance_change <= 1.0)) {
    return core::InvalidArgument("appearance change must be in [0, 1], got " +
                                 std::to_string(appearance_change));
  }
  if (start_time_ns < 0) return core::InvalidArgument("start_time_ns must be >= 0");
  LONGMAP_RETURN_IF_ERROR(city.Validate());
  LONGMAP_RETURN_IF_ERROR(walk.Validate());
  LONGMAP_RETURN_IF_ERROR(imu.Validate());
  LONGMAP_RETURN_IF_ERROR(render.Validate());
  return session.Validate();
}

std::string SessionFolderName(int session) {
  char name[32];
  std::snprintf(name, sizeof(name), "session_%02d", session);
  return name;
}

core::Expected<CitySession> MakeCitySession(const City& city, const CityDatasetOptions& options,
                                            int index, const sensors::ImuCalibration& imu) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  if (index < 0 || index >= options.sessions) {
    return core::InvalidArgument(
        "session must be in [0, sessions = " + std::to_string(options.sessions) + "), got " +
        std::to_string(index));
  }
  const int k = index;
  const uint64_t session_seed = Hash(options.seed, 0x5E55u, static_cast<uint64_t>(k));
  const WalkOptions walk = SessionWalkOptions(options.walk, k, options.route, options.seed);
  CitySession session;
  session.index = k;
  session.route = PlanRoute(city, k, options.route,
                            WalkTrajectory::RequiredRouteLength(options.duration_s, walk),
                            SessionLateralOffset(k, options.route, options.seed), options.seed);
  LONGMAP_ASSIGN_OR_RETURN(
      WalkTrajectory trajectory,
      WalkTrajectory::Create(session.route.polyline, options.duration_s, walk, session_seed));
  session.trajectory = std::make_unique<WalkTrajectory>(std::move(trajectory));
  SessionInput& input = session.input;
  input.trajectory = session.trajectory.get();
  input.t0_ns = options.start_time_ns + k * kSessionSpacingNs;
  ImuData imu_data =
      SynthesizeImu(*session.trajectory, imu, input.t0_ns, options.imu, session_seed);
  input.imu = std::move(imu_data.samples);
  input.ground_truth = ToGroundTruthTrajectory(imu_data.ground_truth);
  session.appearance_change =
      options.sessions > 1 ? options.appearance_change * k / (options.sessions - 1) : 0.0;
  input.appearance = Appearance::FromChange(session.appearance_change, options.seed);
  input.noise_seed = Hash(session_seed, 0x1A6Eu);
  return session;
}

core::Expected<CityDatasetSummary> GenerateCityDataset(const std::string& out_dir,
                                                       const CityDatasetOptions& options,
                                                       bool show_progress) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  const double start = WallSeconds();
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return core::IoError("cannot create '" + out_dir + "': " + ec.message());

  CityDatasetSummary summary;
  LONGMAP_LOG_INFO("sim: building the city (seed {})", options.seed);
  LONGMAP_ASSIGN_OR_RETURN(const City city, BuildCity(options.city, options.seed));
  summary.city_seconds = WallSeconds() - start;
  summary.texture_bytes = city.world.TextureMemoryBytes();
  LONGMAP_LOG_INFO(
      "sim: city of {} boxes, {} facades, {} changeable surfaces, {:.0f} MB of "
      "textures in {:.1f} s",
      city.world.boxes().size(), city.num_facades, city.num_changeable,
      static_cast<double>(summary.texture_bytes) / 1e6, summary.city_seconds);

  const SessionRenderer renderer(&city.world, DefaultSimRig(options.stereo), options.render);
  const int64_t frames_per_session =
      static_cast<int64_t>(renderer.FrameTimes(0, options.duration_s).size());
  std::unique_ptr<core::ProgressReporter> progress;
  if (show_progress) {
    core::ProgressOptions p;
    p.label = "images";
    p.total =
        frames_per_session * options.sessions * static_cast<int64_t>(renderer.rig().cameras.size());
    progress = std::make_unique<core::ProgressReporter>(p);
  }

  for (int k = 0; k < options.sessions; ++k) {
    LONGMAP_ASSIGN_OR_RETURN(CitySession session,
                             MakeCitySession(city, options, k, renderer.rig().imu));
    const SessionInput& input = session.input;
    const Route& route = session.route;
    const double change = session.appearance_change;

    CitySessionSummary s;
    s.path = out_dir + "/" + SessionFolderName(k);
    s.appearance_change = change;
    s.route_length_m = route.length_m;
    s.route_nodes = route.nodes;
    LONGMAP_ASSIGN_OR_RETURN(s.session,
                             renderer.Write(s.path, input, options.session, progress.get()));
    LONGMAP_LOG_INFO("sim: {} written: {} frames, {:.1f} m, change {:.2f}, {:.1f} ms/image", s.path,
                     s.session.frames, s.session.distance_m, change, s.session.render_ms_per_image);
    summary.sessions.push_back(std::move(s));
  }
  if (progress) progress->Finish();
  summary.seconds = WallSeconds() - start;
  return summary;
}

}  // namespace longmap::sim

#pragma once

// The multi-session city dataset behind `longmap sim city`: one city, N sessions written to
// DIR/session_00 ... DIR/session_{N-1}, each an ASL folder. Session k walks its route (route.h)
// under appearance change A * k / (N - 1) (session 0 is the reference), starts 30 days after
// session k-1 (timestamps in ns since the epoch, like EuRoC's), and draws its IMU noise and
// image noise from its own seeds. Same options, same bytes.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "shared/core/status.h"
#include "shared/sim/city.h"
#include "shared/sim/imu_synth.h"
#include "shared/sim/renderer.h"
#include "shared/sim/route.h"
#include "shared/sim/session.h"
#include "shared/sim/walk_trajectory.h"

namespace longmap::sim {

struct CityDatasetOptions {
  int sessions = 4;
  uint64_t seed = 1;
  double duration_s = 60.0;
  bool stereo = true;
  double appearance_change = 0.0;  // change of the last session, in [0, 1]
  RouteMode route = RouteMode::kOwn;
  core::TimeNs start_time_ns = 1'500'000'000'000'000'000;  // 2017-07-14, first session
  CityOptions city;
  WalkOptions walk;
  ImuSynthOptions imu;
  RenderOptions render;
  SessionOptions session;

  core::Status Validate() const;
};

struct CitySessionSummary {
  std::string path;
  double appearance_change = 0.0;
  double route_length_m = 0.0;
  std::vector<int> route_nodes;
  SessionSummary session;
};

struct CityDatasetSummary {
  std::vector<CitySessionSummary> sessions;
  double city_seconds = 0.0;  // building the city (textures)
  double seconds = 0.0;       // everything
  size_t texture_bytes = 0;
};

// "session_00" for 0.
std::string SessionFolderName(int session);

// Session `index` of the dataset as data, before rendering: its route, its walk and the input that
// SessionRenderer::Write renders and writes (drivers/sim renders it live from the same data).
// `input.trajectory` points at `*trajectory`, so a CitySession is moved, never copied.
struct CitySession {
  int index = 0;
  double appearance_change = 0.0;
  Route route;
  std::unique_ptr<WalkTrajectory> trajectory;
  SessionInput input;
};

// `imu` is the rig's IMU (its rate sets the samples). Fails on invalid options or an index
// outside [0, options.sessions).
core::Expected<CitySession> MakeCitySession(const City& city, const CityDatasetOptions& options,
                                            int index, const sensors::ImuCalibration& imu);

core::Expected<CityDatasetSummary> GenerateCityDataset(const std::string& out_dir,
                                                       const CityDatasetOptions& options,
                                                       bool show_progress = true);

}  // namespace longmap::sim

// longmapd: the onboard localization daemon (issue #8). Reads a sensor source (or replays a
// dataset), runs VIO and map localization in pinned threads over iceoryx, publishes poses over
// Cyclone DDS, and speaks systemd's notify protocol.
//
//   longmapd --config config/daemon.yaml [--map MAP.loc] [--replay DATASET] [--rate R]
//            [--loops N] [--record-poses FILE.csv] [--report FILE.json]
//
// Signals: SIGTERM / SIGINT stop cleanly (STOPPING=1, report written); SIGHUP reloads the map
// from the same path (the old one stays when the new one fails to load or validate).
// Exit codes: 0 clean stop, 1 bad configuration or input, 2 RouDi not reachable, 3 runtime error
// (including a report or pose recording that could not be written).

#include <signal.h>

#include <cstdio>
#include <ctime>
#include <string>

#include <CLI/CLI.hpp>

#include "daemon/daemon_options.h"
#include "daemon/ipc.h"
#include "daemon/notifier.h"
#include "daemon/pipeline.h"
#include "daemon/thread_setup.h"
#include "shared/core/atomic_file.h"
#include "shared/core/log.h"
#include "shared/core/resource_usage.h"
#include "shared/core/time.h"
#include "shared/loc/localization_map_handle.h"

namespace longmap::daemon {
namespace {

int Fail(const std::string& message, int code = 1) {
  std::fprintf(stderr, "longmapd: %s\n", message.c_str());
  return code;
}

// Every thread inherits this mask, so the signals reach only the main loop's sigtimedwait.
sigset_t BlockHandledSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return set;
}

// 0 on timeout.
int WaitSignal(const sigset_t& set, int timeout_ms) {
  timespec timeout{timeout_ms / 1000, (timeout_ms % 1000) * 1'000'000L};
  const int signal = sigtimedwait(&set, nullptr, &timeout);
  return signal > 0 ? signal : 0;
}

int Run(int argc, char** argv) {
  const core::TimeNs start_ns = core::MonotonicClock::Instance().NowNs();
  const auto seconds_since_start = [start_ns] {
    return core::NsToSeconds(core::MonotonicClock::Instance().NowNs() - start_ns);
  };
  CLI::App app{"longmapd: real-time visual-inertial localization daemon", "longmapd"};
  std::string config_path;
  std::string map_path;
  std::string replay_path;
  std::optional<double> rate;
  std::optional<int> loops;
  std::string record_poses;
  std::string report_path;
  std::string log_level = "info";
  uint64_t stall_after_frames = 0;
  app.add_option("--config", config_path, "daemon config (config/daemon.yaml)")->required();
  app.add_option("--map", map_path, "localization map (longmap export-loc); overrides 'map'");
  app.add_option("--replay", replay_path, "replay this ASL dataset instead of the source config");
  app.add_option("--rate", rate, "replay speed: 1 = real time, 0 = as fast as the pipeline takes");
  app.add_option("--loops", loops, "replay: play the dataset N times, time shifted to increase");
  app.add_option("--record-poses", record_poses,
                 "stream the published poses to this EuRoC csv (map frame; odom poses to the "
                 "same name with .odom before the extension); overrides 'record_poses'");
  app.add_option("--report", report_path, "write the run's JSON report here on exit");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->capture_default_str();
  // Test hook (not for production): makes the VIO thread stop taking frames after N frames.
  app.add_option("--test-stall-vio-after-frames", stall_after_frames)->group("");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  const sigset_t signals = BlockHandledSignals();
  if (core::Status s = core::SetLogLevel(log_level); !s.ok()) return Fail(s.ToString());

  auto loaded = LoadDaemonOptions(config_path);
  if (!loaded.ok()) return Fail(loaded.status().ToString());
  DaemonOptions options = std::move(loaded).value();
  if (!map_path.empty()) options.map = map_path;
  if (!replay_path.empty()) {
    options.replay = replay_path;
    options.source.clear();
  }
  if (rate) options.replay_rate = *rate;
  if (loops) options.replay_loops = *loops;
  if (!record_poses.empty()) options.record_poses = record_poses;
  if (core::Status s = options.Validate(); !s.ok()) return Fail(config_path + ": " + s.message());

  if (!report_path.empty()) {
    // A report is written atomically at exit; a daemon killed while writing one left a temporary.
    if (auto removed = core::RemoveStaleTemporaries(report_path); !removed.ok()) {
      LONGMAP_LOG_WARN("{}", removed.status().ToString());
    }
  }

  Notifier notifier;
  if (options.lock_memory) {
    if (core::Status s = LockMemory(); !s.ok()) LONGMAP_LOG_WARN("{}", s.message());
  }
  if (core::Status s = WaitForRoudi(options.roudi); !s.ok()) return Fail(s.message(), 2);
  InitIceoryxRuntime(options.roudi.runtime_name);

  std::optional<loc::LocalizationMapHandle> map;
  double map_load_s = 0.0;
  if (!options.map.empty()) {
    const double load_start_s = seconds_since_start();
    auto handle = loc::LoadLocalizationMapHandle(options.map);
    map_load_s = seconds_since_start() - load_start_s;
    if (!handle.ok()) return Fail(handle.status().ToString());
    LONGMAP_LOG_INFO("map: {}", handle->description);
    map = std::move(handle).value();
  }
  auto created = Pipeline::Create(options, &notifier, std::move(map));
  if (!created.ok()) return Fail(created.status().ToString());
  std::unique_ptr<Pipeline> pipeline = std::move(created).value();
  if (stall_after_frames > 0) pipeline->StallVioAfterFrames(stall_after_frames);
  if (core::Status s = pipeline->Start(); !s.ok()) {
    pipeline->Stop();
    return Fail(s.ToString(), 3);
  }

  std::string exit_reason;
  bool ready = false;
  double ready_s = 0.0;
  while (exit_reason.empty()) {
    const int signal = WaitSignal(signals, 20);
    if (signal == SIGTERM || signal == SIGINT) {
      exit_reason = signal == SIGTERM ? "sigterm" : "sigint";
    } else if (signal == SIGHUP) {
      notifier.Reloading();
      LONGMAP_LOG_INFO("SIGHUP: reloading the localization map {}", options.map);
      core::Status status =
          options.map.empty() ? core::FailedPrecondition("no map configured") : core::Status::Ok();
      if (status.ok()) {
        auto handle = loc::LoadLocalizationMapHandle(options.map);
        status = handle.ok() ? pipeline->ReloadMap(std::move(handle).value()) : handle.status();
      }
      pipeline->RecordMapReload(status.ok());
      if (!status.ok()) {
        LONGMAP_LOG_ERROR("map reload rejected, keeping the current map: {}", status.ToString());
      }
      notifier.Ready(status.ok() ? "map reloaded" : "map reload rejected: " + status.message());
    }
    if (!ready && pipeline->Streaming()) {
      ready = true;
      ready_s = seconds_since_start();
      notifier.Ready(std::string(pipeline->has_localization() ? "map loaded, " : "no map, ") +
                     "sensors streaming");
      LONGMAP_LOG_INFO("ready");
    }
    if (options.exit_at_end && pipeline->Finished()) exit_reason = "end_of_replay";
  }
  notifier.Stopping("stopping: " + exit_reason);
  LONGMAP_LOG_INFO("stopping ({})", exit_reason);
  pipeline->Stop();
  DaemonReport report = pipeline->Report(exit_reason);
  report.ready_s = ready_s;
  report.map_load_s = map_load_s;
  report.peak_rss_mb = core::PeakRssMb();
  if (!report_path.empty()) {
    if (core::Status s = WriteReport(report_path, report); !s.ok()) return Fail(s.ToString(), 3);
  }
  if (!pipeline->recording_status().ok()) return Fail(pipeline->recording_status().ToString(), 3);
  LONGMAP_LOG_INFO(
      "{} frames in, {} processed, {} dropped, {} poses, localized {:.1f}%, latency "
      "p50 {:.2f} ms p99 {:.2f} ms",
      report.frames_in, report.frames_processed, report.frames_dropped, report.poses_published,
      100.0 * report.localized_fraction(), report.latency.p50_ms, report.latency.p99_ms);
  return 0;
}

}  // namespace
}  // namespace longmap::daemon

int main(int argc, char** argv) { return longmap::daemon::Run(argc, argv); }

// longmap record: records any sensor source (live V4L2 cameras + ZR300 IMU, or a replayed ASL
// folder or ROS1 bag) to an ASL dataset folder, the "collecting data" step of the paper. The
// folder appears only when the recording is complete (io::AslDatasetWriter renames it into place).

#include <signal.h>

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "drivers/replay/dataset_recorder.h"
#include "drivers/source_config.h"
#include "mapper/cli/command.h"
#include "shared/core/log.h"

namespace longmap::cli {
namespace {

using drivers::replay::DatasetRecorder;
using drivers::OpenedSource;
using drivers::replay::RecorderStats;

nlohmann::json StreamJson(const drivers::StreamStatus& s) {
  return {{"name", s.name},
          {"health", drivers::StreamHealthName(s.health)},
          {"frames", s.counters.frames},
          {"drops", s.counters.drops},
          {"sequence_gaps", s.counters.sequence_gaps},
          {"errors", s.counters.errors},
          {"reconnects", s.counters.reconnects},
          {"last_error", s.last_error}};
}

// Blocks SIGINT/SIGTERM in this thread and so in every thread started after it; the main loop
// takes them with sigtimedwait, so Ctrl-C ends the recording cleanly instead of killing it.
sigset_t BlockStopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return set;
}

}  // namespace

int RunRecord(int argc, char** argv) {
  CLI::App app{"Records a sensor source to an ASL / EuRoC dataset folder (mav0/camN images and "
               "data.csv, imu0/data.csv, sensor.yaml calibrations). The source config names the "
               "source: live (V4L2 cameras + ZR300 motion module), asl or rosbag replay, or sim (the "
               "simulated city, drivers/sim); see "
               "drivers/source_config.h for its keys. Runs until the data ends, "
               "--duration-s is reached, or Ctrl-C; reports drops.",
               "longmap record"};
  std::string config_path;
  std::string out;
  double duration_s = 0.0;
  int queue_frames = 64;
  bool json = false;
  app.add_option("--source", config_path, "source config (yaml)")->required();
  app.add_option("-o,--out", out, "dataset folder to create")->required();
  app.add_option("--duration-s", duration_s,
                 "seconds of data to record from the first datum (0: until the end or Ctrl-C)")
      ->capture_default_str();
  app.add_option("--queue-frames", queue_frames, "camera frames buffered for the disk writer")
      ->capture_default_str();
  app.add_flag("--json", json, "print one JSON object as the last line of stdout");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (!(duration_s >= 0.0)) return Fail("record", "--duration-s must be >= 0");

  const core::Expected<drivers::SourceConfig> config =
      drivers::ReadSourceConfig(config_path);
  if (!config.ok()) return Fail("record", config.status().ToString());
  core::Expected<std::unique_ptr<OpenedSource>> opened = drivers::OpenSource(*config);
  if (!opened.ok()) return Fail("record", opened.status().ToString());
  OpenedSource& source = **opened;
  // A replay (or the simulator at rate 0) waits for the disk, so nothing is lost; a live device
  // and the simulator in real time must never be held up.
  const bool may_block = source.replay() != nullptr || source.paced_by_sink();
  // Sources that end by themselves (replay, simulator) run to their end, not to a wall-clock cut.
  const bool finite = source.replay() != nullptr || source.sim() != nullptr;

  drivers::replay::RecorderOptions options;
  options.when_full = may_block ? drivers::replay::QueueFullPolicy::kBlock
                                : drivers::replay::QueueFullPolicy::kDrop;
  options.max_queued_frames = queue_frames;
  options.duration_ns = core::SecondsToNs(duration_s);
  core::Expected<std::unique_ptr<DatasetRecorder>> recorder =
      DatasetRecorder::Create(out, source.rig(), options);
  if (!recorder.ok()) return Fail("record", recorder.status().ToString());

  const sigset_t stop_signals = BlockStopSignals();
  const core::TimeNs start_ns = core::MonotonicClock::Instance().NowNs();
  LONGMAP_LOG_INFO("record: {} -> {}", source.Describe(), out);
  const core::Status started = source.source().Start(recorder->get());
  if (!started.ok()) return Fail("record", started.ToString());

  bool interrupted = false;
  core::TimeNs last_report_ns = start_ns;
  while (true) {
    const timespec wait{0, 100 * core::kNsPerMillisecond};
    if (sigtimedwait(&stop_signals, nullptr, &wait) > 0) {
      interrupted = true;
      break;
    }
    if (source.finished()) break;
    if ((*recorder)->duration_reached() || !(*recorder)->error().ok()) break;
    const core::TimeNs now_ns = core::MonotonicClock::Instance().NowNs();
    // A live device that sends nothing must not keep us waiting past the duration.
    if (!finite && options.duration_ns > 0 && now_ns - start_ns > options.duration_ns) {
      break;
    }
    if (now_ns - last_report_ns >= 5 * core::kNsPerSecond) {
      last_report_ns = now_ns;
      const RecorderStats s = (*recorder)->stats();
      uint64_t images = 0;
      for (uint64_t n : s.images) images += n;
      LONGMAP_LOG_INFO("record: {:.0f} s, {} images, {} IMU samples, {} drops",
                       core::NsToSeconds(now_ns - start_ns), images, s.imu_samples,
                       s.total_drops());
    }
  }
  source.source().Stop();
  const std::vector<drivers::StreamStatus> streams = source.source().Status();
  if ((*recorder)->stats().accepted == 0) {
    // An empty dataset would only hide the problem; the recorder removes its temporary folder.
    std::string why;
    for (const drivers::StreamStatus& s : streams) {
      if (!s.last_error.empty()) why += "; " + s.name + ": " + s.last_error;
    }
    return Fail("record", "nothing was recorded from " + source.Describe() +
                              (interrupted ? " before the interrupt" : "") + why);
  }
  const core::Status finished = (*recorder)->Finish();
  const RecorderStats stats = (*recorder)->stats();
  if (!finished.ok()) return Fail("record", finished.ToString());

  uint64_t images = 0;
  for (uint64_t n : stats.images) images += n;
  uint64_t source_drops = 0;
  for (const drivers::StreamStatus& s : streams) source_drops += s.counters.drops;
  const double span_s = core::NsToSeconds(stats.last_t_ns - stats.first_t_ns);
  std::printf("%s: %llu images, %llu IMU samples, %.2f s of data from %s%s\n", out.c_str(),
              static_cast<unsigned long long>(images),
              static_cast<unsigned long long>(stats.imu_samples), span_s,
              source.Describe().c_str(), interrupted ? " (interrupted)" : "");
  for (const drivers::StreamStatus& s : streams) {
    std::printf("  %-6s %-9s %llu delivered, %llu dropped, %llu gaps, %llu errors%s%s\n",
                s.name.c_str(), drivers::StreamHealthName(s.health),
                static_cast<unsigned long long>(s.counters.frames),
                static_cast<unsigned long long>(s.counters.drops),
                static_cast<unsigned long long>(s.counters.sequence_gaps),
                static_cast<unsigned long long>(s.counters.errors),
                s.last_error.empty() ? "" : ": ", s.last_error.c_str());
  }
  std::printf("  drops: %llu at the source, %llu in the recorder (queue full %llu, out of order "
              "%llu, bad frame %llu, IMU merge %llu)\n",
              static_cast<unsigned long long>(source_drops),
              static_cast<unsigned long long>(stats.total_drops()),
              static_cast<unsigned long long>(stats.dropped_queue_full),
              static_cast<unsigned long long>(stats.dropped_out_of_order),
              static_cast<unsigned long long>(stats.dropped_bad_frame),
              static_cast<unsigned long long>(stats.total_drops() - stats.dropped_queue_full -
                                              stats.dropped_out_of_order -
                                              stats.dropped_bad_frame -
                                              stats.dropped_after_error));
  if (json) {
    nlohmann::json stream_json = nlohmann::json::array();
    for (const drivers::StreamStatus& s : streams) stream_json.push_back(StreamJson(s));
    nlohmann::json summary = {
        {"command", "record"},
        {"out", out},
        {"source", drivers::SourceTypeName(config->type)},
        {"source_description", source.Describe()},
        {"images", stats.images},
        {"imu_samples", stats.imu_samples},
        {"span_s", span_s},
        {"interrupted", interrupted},
        {"source_drops", source_drops},
        {"recorder_drops", stats.total_drops()},
        {"dropped_queue_full", stats.dropped_queue_full},
        {"dropped_out_of_order", stats.dropped_out_of_order},
        {"dropped_bad_frame", stats.dropped_bad_frame},
        {"after_duration", stats.after_duration},
        {"streams", stream_json}};
    if (const drivers::replay::ReplaySource* replay = source.replay();
        replay != nullptr && replay->options().rate > 0.0) {
      const drivers::replay::ReplayTiming timing = replay->timing();
      summary["replay_mean_lateness_ms"] = timing.mean_lateness_ns * 1e-6;
      summary["replay_max_lateness_ms"] = core::NsToMilliseconds(timing.max_lateness_ns);
      summary["replay_late"] = timing.late;
      summary["replay_prefetch_stalls"] = timing.prefetch_stalls;
    }
    if (const drivers::sim::SimSource* sim = source.sim(); sim != nullptr) {
      const drivers::sim::SimTiming timing = sim->timing();
      summary["sim_frames_rendered"] = timing.frames_rendered;
      summary["sim_frames_not_ready"] = timing.frames_not_ready;  // dropped at rate > 0
      summary["sim_mean_render_ms"] = timing.mean_render_ms;
    }
    PrintJsonLine(summary);
  }
  return 0;
}

}  // namespace longmap::cli

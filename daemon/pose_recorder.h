#pragma once

// `longmapd --record-poses FILE` (config key record_poses): the poses the daemon publishes go to
// files as they are published, so a run is scored after the fact (`longmap eval-traj`) and the
// daemon itself keeps none of them (DESIGN.md, Engines: evaluation never rides in the runtime).
//   FILE             the map-frame poses T_G_I: every pose rt/longmap/pose carries in frame "map"
//                    (from the first localization on)
//   OdomPath(FILE)   every VIO pose T_M_I, frame "odom" (rt/longmap/odom): ".odom" before the
//                    extension, poses.csv -> poses.odom.csv
// Both are EuRoC csv in the 8-field form ("timestamp [ns], p_x, p_y, p_z, q_w, q_x, q_y, q_z",
// io/trajectory.h), which eval-traj reads as it reads a dataset's ground truth.
//
// Stamps are on the source's own clock when it has one (replay: the recording's, sim: the
// session's; the clock of the ground truth), so a file scores against the dataset directly. A
// pose stamp t is a camera time on the host clock plus the rig's time offset (the IMU clock), and
// the source's schedule maps camera times: t is written as SourceTime(t - offset) + offset.
// Without a source clock (live sensors) stamps are written as published (host CLOCK_MONOTONIC).
//
// Off the latency path. Record() copies the pose into a fixed ring under a short lock: no
// allocation, no I/O, no wake-up call. A writer thread drains the ring every kDrainPeriodMs,
// maps the stamps, formats and writes. A full ring (the disk stalled for kCapacity poses) drops
// the pose and counts it: the pose stream never waits for the disk.
//
// Crash safety (DESIGN.md: every writer is atomic). Both files are written to temporaries beside
// them (core::AtomicFileWriter) and renamed over FILE by Finish(), at a clean exit. A daemon that
// dies leaves only temporaries, which the next Create removes; under its final name a file is
// always whole.

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "shared/core/atomic_file.h"
#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace longmap::daemon {

// A delivered host stamp -> the source's own time (the clock of its ground truth), or nullopt.
using SourceTimeFn = std::function<std::optional<core::TimeNs>(core::TimeNs)>;

enum class PoseFrame : uint8_t { kMap, kOdom };

struct PoseRecorderCounters {
  uint64_t map_poses = 0;   // written to FILE
  uint64_t odom_poses = 0;  // written to the odom file
  uint64_t dropped = 0;     // ring full (or recorded after Finish): not written
  uint64_t unmapped = 0;    // no source time for the stamp: not written
};

class PoseRecorder {
 public:
  static constexpr size_t kCapacity = 1024;  // poses waiting for the writer (count)
  static constexpr int kDrainPeriodMs = 50;  // the writer's wake-up period (ms)

  // Removes stale temporaries of both files, opens new ones and starts the writer. An empty
  // `source_time` writes stamps as they come. Fails when a temporary cannot be created (the
  // message names the file).
  static core::Expected<std::unique_ptr<PoseRecorder>> Create(const std::string& path,
                                                              SourceTimeFn source_time,
                                                              core::TimeNs time_offset_ns);
  // Without Finish: stops the writer and removes the temporaries (no final file appears).
  ~PoseRecorder();

  // "poses.csv" -> "poses.odom.csv", "poses" -> "poses.odom".
  static std::string OdomPath(const std::string& path);

  // From one thread (the output thread); never blocks on the writer's I/O.
  void Record(PoseFrame frame, core::TimeNs t_ns, const core::SE3& pose);
  // Drains the ring, writes the rest and renames both files into place. Once; the first write
  // error, if any, is returned here (and the files are then not renamed).
  core::Status Finish();

  PoseRecorderCounters counters() const;
  const std::string& path() const { return map_file_.path(); }
  const std::string& odom_path() const { return odom_file_.path(); }

 private:
  struct Item {
    PoseFrame frame = PoseFrame::kMap;
    core::TimeNs t_ns = 0;
    core::SE3 pose;
  };

  PoseRecorder(core::AtomicFileWriter map_file, core::AtomicFileWriter odom_file,
               SourceTimeFn source_time, core::TimeNs time_offset_ns);
  void WriterLoop();
  // Maps, formats and writes a batch (writer thread, or Finish after it stopped).
  void WriteBatch(const std::vector<Item>& batch);
  void StopWriter();

  core::AtomicFileWriter map_file_;
  core::AtomicFileWriter odom_file_;
  const SourceTimeFn source_time_;
  const core::TimeNs time_offset_ns_;

  mutable std::mutex mutex_;  // guards the ring, stop_, finished_ and counters_
  std::condition_variable stop_requested_;
  std::vector<Item> ring_;  // kCapacity slots
  size_t head_ = 0;         // oldest waiting item
  size_t size_ = 0;
  bool stop_ = false;
  bool finished_ = false;
  PoseRecorderCounters counters_;

  // Writer thread only (and Finish once it has joined).
  core::Status write_status_;
  std::string map_text_;
  std::string odom_text_;
  std::thread writer_;
};

}  // namespace longmap::daemon

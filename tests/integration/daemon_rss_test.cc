// longmapd's memory is flat for as long as it runs (DESIGN.md, Engines: the daemon publishes and
// forgets). A 60 s simulated stereo session (1200 frames, rendered once per build tree) is
// replayed looped kLoops times (--loops: 12000 frames, 75 times the other daemon tests' 8 s
// sessions) at rate 0 (as fast as the pipeline takes it, every frame processed), with and
// without --record-poses, while the test samples the daemon's resident memory every kSampleMs
// (/proc/PID/status): RssAnon, its heap and stacks, where any history would live, and VmRSS for
// the record (it adds file-backed pages, code paged in lazily the first time a path runs, and
// shared memory, both bounded by their files and pools). After warm-up (the first
// kWarmUpFraction of the run: VIO's and the allocator's working sets) and before the stop, the
// slope of RssAnon over time (Theil-Sen: robust to the allocator's occasional steps) must stay
// under a quarter of what a per-frame history would add at the run's own frame rate:
//   what the daemon kept per frame before: two io::StampedPose (map and odom trajectories, 160 B
//   each) + five latency samples (8 B each) = 360 B, i.e. 422 KB/min at 20 Hz, and more at
//   rate 0 (the bound scales with the measured frames per second).
// A vector growing that fast breaks the bound 4x over; a flat daemon sits near 0 (the allocator
// still steps up by 100-700 KB once or twice a run, at times that depend on the machine's load;
// the steps are printed). The slope (KB/min and KB per 1000 frames) is printed for the record. A
// case takes a few minutes on the 2-core machine and the first run renders the session (minutes), so
// it is labelled "long" (make test-long), not part of the default ctest.

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/integration/daemon_test_support.h"

namespace longmap {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using daemon_testing::BinDir;
using daemon_testing::Child;
using daemon_testing::ReadFile;
using daemon_testing::Spawn;

constexpr int kDomain = 24;  // DDS domain of this test
constexpr double kSessionS = 60.0;
constexpr int kLoops = 10;
constexpr int kSampleMs = 100;
constexpr double kWarmUpFraction = 0.2;
// The end of the run left out too: stopping (drain, report) allocates once, and a least-squares
// line turns a step at its end into a slope.
constexpr double kStopFraction = 0.05;
// Per frame, what the daemon's history held before (see the header).
constexpr double kHistoryBytesPerFrame = 2 * 160.0 + 5 * 8.0;
// The slope must stay under this share of the history's growth.
constexpr double kMaxShareOfHistoryGrowth = 0.25;

struct Sample {
  double t_s = 0.0;
  double rss_kb = 0.0;  // RssAnon
  double vm_rss_kb = 0.0;
};

// The value (kB) of /proc/PID/status's `key` ("RssAnon:"), or a negative value once the process
// is gone (a zombie, exited but not reaped, has no memory lines either).
double StatusKb(pid_t pid, const std::string& key) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) == 0) return std::stod(line.substr(key.size()));
  }
  return -1.0;
}

// Least-squares slope of RssAnon over time (kB/s).
double LeastSquaresSlope(const std::vector<Sample>& samples) {
  double mean_t = 0.0, mean_y = 0.0;
  for (const Sample& s : samples) {
    mean_t += s.t_s / static_cast<double>(samples.size());
    mean_y += s.rss_kb / static_cast<double>(samples.size());
  }
  double stt = 0.0, sty = 0.0;
  for (const Sample& s : samples) {
    stt += (s.t_s - mean_t) * (s.t_s - mean_t);
    sty += (s.t_s - mean_t) * (s.rss_kb - mean_y);
  }
  return stt > 0.0 ? sty / stt : 0.0;
}

// Theil-Sen slope (kB/s): the median of the slopes of all sample pairs. A history grows every
// pair by its rate, so this is its rate; the allocator's occasional step of a few 100 KB (a new
// high-water mark of some working set) moves only the pairs that straddle it, at most half of
// them, where a least-squares line would tilt by step / window.
double TheilSenSlope(const std::vector<Sample>& samples) {
  std::vector<double> slopes;
  for (size_t i = 0; i < samples.size(); ++i) {
    for (size_t j = i + 1; j < samples.size(); ++j) {
      const double dt_s = samples[j].t_s - samples[i].t_s;
      if (dt_s > 0.0) slopes.push_back((samples[j].rss_kb - samples[i].rss_kb) / dt_s);
    }
  }
  if (slopes.empty()) return 0.0;
  const auto median = slopes.begin() + static_cast<std::ptrdiff_t>(slopes.size() / 2);
  std::nth_element(slopes.begin(), median, slopes.end());
  return *median;
}

// "t/T:+dkB" for every change of at least 64 kB between consecutive samples, for the record.
std::string Steps(const std::vector<Sample>& samples) {
  std::string out;
  char item[48];
  for (size_t i = 1; i < samples.size(); ++i) {
    const double d_kb = samples[i].rss_kb - samples[i - 1].rss_kb;
    if (std::abs(d_kb) < 64.0) continue;
    std::snprintf(item, sizeof(item), " %.2f:%+.0f", samples[i].t_s / samples.back().t_s, d_kb);
    out += item;
  }
  return out.empty() ? " none" : out;
}

class DaemonRssTest : public ::testing::TestWithParam<bool> {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("longmap_daemon_rss_" + std::to_string(getpid())));
    fs::create_directories(*dir_);
    std::string error;
    data_ = new std::string(daemon_testing::SimulatedCity(
        "daemon_city1_60s", "--sessions 1 --duration-s 60 --seed 5", &error));
    ASSERT_FALSE(data_->empty()) << error;
    roudi_ = new Child(daemon_testing::StartRoudi((*dir_ / "roudi").string()));
    ASSERT_GT(roudi_->pid, 0) << "iox-roudi did not start: " << roudi_->err();
    // Rate 0 blocks the replay on VIO, so nothing is dropped: memory sees every frame.
    std::ofstream(*dir_ / "daemon.yaml")
        << "dds: {domain: " << kDomain << "}\nroudi: {wait_timeout_s: 3.0}\n";
  }
  static void TearDownTestSuite() {
    daemon_testing::StopRoudi(roudi_);
    delete roudi_;
    fs::remove_all(*dir_);
    delete dir_;
    delete data_;
  }
  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }

  static fs::path* dir_;
  static std::string* data_;
  static Child* roudi_;
};
fs::path* DaemonRssTest::dir_ = nullptr;
std::string* DaemonRssTest::data_ = nullptr;
Child* DaemonRssTest::roudi_ = nullptr;

TEST_P(DaemonRssTest, ResidentMemoryStaysFlatOverALongLoopedReplay) {
  const bool record = GetParam();
  const std::string name = record ? "recording" : "plain";
  std::vector<std::string> args = {BinDir() + "/longmapd", "--config", Path("daemon.yaml")};
  for (const std::string& arg :
       {std::string("--replay"), *data_ + "/city/session_00", std::string("--rate"),
        std::string("0"), std::string("--loops"), std::to_string(kLoops), std::string("--report"),
        Path(name + ".json")}) {
    args.push_back(arg);
  }
  if (record) {
    args.push_back("--record-poses");
    args.push_back(Path(name + "_poses.csv"));
  }
  const std::string cyclone =
      "CYCLONEDDS_URI=file://" + std::string(LONGMAP_SOURCE_DIR) + "/config/cyclonedds.xml";
  const auto start = Clock::now();
  Child daemon = Spawn(args, {cyclone}, Path("daemon_" + name));
  std::vector<Sample> samples;
  while (true) {
    const double rss_kb = StatusKb(daemon.pid, "RssAnon:");
    const double vm_rss_kb = StatusKb(daemon.pid, "VmRSS:");
    if (rss_kb < 0.0 || vm_rss_kb < 0.0) break;
    samples.push_back(
        {std::chrono::duration<double>(Clock::now() - start).count(), rss_kb, vm_rss_kb});
    std::this_thread::sleep_for(std::chrono::milliseconds(kSampleMs));
  }
  ASSERT_EQ(daemon.Wait(/*timeout_s=*/600.0), 0) << daemon.err();
  const nlohmann::json report = nlohmann::json::parse(ReadFile(Path(name + ".json")));
  EXPECT_EQ(report["exit_reason"], "end_of_replay");
  EXPECT_EQ(report["frames_dropped"], 0);  // rate 0: lossless
  EXPECT_EQ(report["replay"]["loops"], kLoops);
  const double frames = report["frames_processed"].get<double>();
  const double duration_s = report["duration_s"].get<double>();
  EXPECT_GE(frames, kLoops * kSessionS * 20.0);  // 20 Hz
  if (record) {
    EXPECT_EQ(report["pose_record"]["odom_poses"], report["poses_published"]);
    EXPECT_EQ(report["pose_record"]["dropped"], 0);
  }

  // Warm-up and stop left out; at least a hundred samples remain for the fit.
  std::vector<Sample> steady;
  for (const Sample& s : samples) {
    const double run_s = samples.back().t_s;
    if (s.t_s >= kWarmUpFraction * run_s && s.t_s <= (1.0 - kStopFraction) * run_s) {
      steady.push_back(s);
    }
  }
  ASSERT_GE(steady.size(), 100u) << "too short a run to fit a slope";
  const double slope_kb_per_min = 60.0 * TheilSenSlope(steady);
  const double frames_per_s = frames / duration_s;
  const double history_kb_per_min = kHistoryBytesPerFrame * frames_per_s * 60.0 / 1024.0;
  std::printf(
      "longmapd%s, %d loops of a %.0f s session: %.0f frames in %.1f s (%.1f frames/s), %s VIO "
      "resets, latency p50 %.2f ms p99 %.2f ms\n"
      "  RssAnon %.0f -> %.0f kB; after warm-up, before the stop %.0f -> %.0f kB: slope %.1f "
      "KB/min = %.2f KB per 1000 frames (least squares %.1f KB/min); steps of the run (t/T:kB):%s\n"
      "  VmRSS %.0f -> %.0f kB; a per-frame history would grow %.0f KB/min (%.0f KB per 1000 "
      "frames), the bound is %.0f KB/min\n",
      record ? " --record-poses" : "", kLoops, kSessionS, frames, duration_s, frames_per_s,
      report["vio"]["resets"].dump().c_str(), report["latency_ms"]["p50"].get<double>(),
      report["latency_ms"]["p99"].get<double>(), samples.front().rss_kb, samples.back().rss_kb,
      steady.front().rss_kb, steady.back().rss_kb, slope_kb_per_min,
      slope_kb_per_min / 60.0 / frames_per_s * 1000.0, 60.0 * LeastSquaresSlope(steady),
      Steps(samples).c_str(), samples.front().vm_rss_kb, samples.back().vm_rss_kb,
      history_kb_per_min, kHistoryBytesPerFrame * 1000.0 / 1024.0,
      kMaxShareOfHistoryGrowth * history_kb_per_min);
  RecordProperty("rss_anon_slope_kb_per_min", std::to_string(slope_kb_per_min));
  EXPECT_LT(slope_kb_per_min, kMaxShareOfHistoryGrowth * history_kb_per_min);
}

INSTANTIATE_TEST_SUITE_P(WithAndWithoutRecordPoses, DaemonRssTest, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? std::string("RecordPoses") : std::string("Plain");
                         });

}  // namespace
}  // namespace longmap

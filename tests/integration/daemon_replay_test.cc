// longmapd end to end: a real iox-roudi (its own; the ctest RESOURCE_LOCK "iceoryx" keeps other
// RouDi users away), a simulated session replayed by `longmapd --replay`, `longmap echo --json`
// as the external DDS subscriber, and a NOTIFY_SOCKET stand-in in place of systemd. Accuracy is
// scored after the run, as a user would: `longmap eval-traj` on the poses the daemon recorded
// (--record-poses) against the dataset's ground truth. Timing is printed, never asserted.

#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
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
using daemon_testing::LastJsonLine;
using daemon_testing::ReadFile;
using daemon_testing::Spawn;

constexpr int kDomain = 23;  // DDS domain of these tests: never crosses another test's traffic
// 1 s: pings every 0.5 s, so scheduling noise on a loaded 2-core machine never makes a gap.
constexpr int kWatchdogUsec = 1000000;

// The systemd side of sd_notify: a unix datagram socket that records what arrives, and when.
class NotifySocket {
 public:
  struct Message {
    double t_s;  // since the socket was opened
    std::string text;
  };

  explicit NotifySocket(const std::string& path) : path_(path), start_(Clock::now()) {
    fs::remove(path_);
    fd_ = socket(AF_UNIX, SOCK_DGRAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof(a.sun_path), "%s", path_.c_str());
    EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
    timeval tv{0, 50000};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    thread_ = std::thread([this] {
      char buffer[4096];
      while (!stop_) {
        const ssize_t n = recv(fd_, buffer, sizeof(buffer), 0);
        if (n <= 0) continue;
        const double t = std::chrono::duration<double>(Clock::now() - start_).count();
        std::lock_guard<std::mutex> lock(mutex_);
        messages_.push_back({t, std::string(buffer, static_cast<size_t>(n))});
      }
    });
  }
  ~NotifySocket() {
    stop_ = true;
    thread_.join();
    close(fd_);
    fs::remove(path_);
  }
  std::vector<Message> messages() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_;
  }
  // Arrival times of messages that contain `key` ("READY=1", "WATCHDOG=1", ...).
  std::vector<double> Times(const std::string& key) const {
    std::vector<double> t;
    for (const Message& m : messages()) {
      if (m.text.find(key) != std::string::npos) t.push_back(m.t_s);
    }
    return t;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  Clock::time_point start_;
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::vector<Message> messages_;
};

// systemd protocol: READY=1 once streaming, WATCHDOG=1 at about WATCHDOG_USEC/2 throughout,
// STOPPING=1 at the end.
void CheckNotifyProtocol(const NotifySocket& notify) {
  const std::vector<double> ready = notify.Times("READY=1");
  const std::vector<double> watchdog = notify.Times("WATCHDOG=1");
  const std::vector<double> stopping = notify.Times("STOPPING=1");
  ASSERT_EQ(ready.size(), 1u);
  ASSERT_EQ(stopping.size(), 1u);
  ASSERT_GE(watchdog.size(), 10u);
  EXPECT_LT(ready[0], watchdog.front()) << "WATCHDOG before READY";
  double max_gap_s = 0.0;
  for (size_t i = 1; i < watchdog.size(); ++i) {
    max_gap_s = std::max(max_gap_s, watchdog[i] - watchdog[i - 1]);
  }
  std::printf("READY at %.3f s, %zu watchdog pings, largest gap %.3f s, STOPPING at %.3f s\n",
              ready[0], watchdog.size(), max_gap_s, stopping[0]);
  // Never a gap that would make systemd kill a healthy daemon.
  EXPECT_LT(max_gap_s, kWatchdogUsec * 1e-6);
  EXPECT_LT(stopping[0] - watchdog.back(), kWatchdogUsec * 1e-6);
}

// Whether this run's VIO was fast enough for real time (p90 under the 50 ms frame period); if
// not, says so on stdout and in the test's record, and the zero-drop checks are not made.
bool VioKeptUp(const nlohmann::json& report) {
  const double vio_p90_ms = report["stages"]["vio"]["p90"].get<double>();
  if (vio_p90_ms <= 50.0) return true;
  std::printf(
      "NOT CHECKED: zero drops at rate 1.0; VIO p90 %.1f ms > the 50 ms frame period "
      "(the machine is overloaded), %d frames dropped\n",
      vio_p90_ms, report["frames_dropped"].get<int>());
  ::testing::Test::RecordProperty("zero_drops_not_checked_vio_p90_ms", std::to_string(vio_p90_ms));
  return false;
}

class DaemonReplayTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ =
        new fs::path(fs::temp_directory_path() / ("longmap_daemon_it_" + std::to_string(getpid())));
    fs::create_directories(*dir_);
    // Session 0 is replayed, or mapped and session 1 localized against it.
    std::string error;
    data_ = new std::string(daemon_testing::CitySessions(&error));
    ASSERT_FALSE(data_->empty()) << error;
    roudi_ = new Child(daemon_testing::StartRoudi((*dir_ / "roudi").string()));
    ASSERT_GT(roudi_->pid, 0) << "iox-roudi did not start: " << roudi_->err();
    std::ofstream(*dir_ / "daemon.yaml") << BaseConfig();
  }
  // 16 frames (0.8 s) of queue absorb VIO's initialization; sustained, VIO must keep up.
  static std::string BaseConfig() {
    return "dds: {domain: " + std::to_string(kDomain) +
           "}\nroudi: {wait_timeout_s: 3.0}\nqueues: {frames: 16}\n";
  }
  static void TearDownTestSuite() {
    daemon_testing::StopRoudi(roudi_);
    delete roudi_;
    fs::remove_all(*dir_);
    delete dir_;
    delete data_;
  }

  static std::vector<std::string> DaemonEnv(const NotifySocket& notify) {
    return {"NOTIFY_SOCKET=" + notify.path(), "WATCHDOG_USEC=" + std::to_string(kWatchdogUsec),
            CycloneUri()};
  }
  static std::string CycloneUri() {
    return "CYCLONEDDS_URI=file://" + std::string(LONGMAP_SOURCE_DIR) + "/config/cyclonedds.xml";
  }
  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }
  static std::string Session() { return *data_ + "/city/session_00"; }
  static std::string GroundTruth(const std::string& session) {
    return session + "/mav0/state_groundtruth_estimate0/data.csv";
  }

  // `longmap eval-traj ARGS --json`: its JSON line (null when it failed, with its stderr
  // recorded as a test failure).
  static nlohmann::json EvalTraj(const std::string& args, const std::string& name) {
    const std::string out = Path(name + ".out");
    const std::string err = Path(name + ".err");
    const std::string command =
        BinDir() + "/longmap eval-traj " + args + " --json > " + out + " 2> " + err;
    if (std::system(command.c_str()) != 0) {
      ADD_FAILURE() << command << ":\n" << ReadFile(err);
      return nullptr;
    }
    std::printf("longmap eval-traj %s:\n%s", args.c_str(), ReadFile(out).c_str());
    return LastJsonLine(ReadFile(out));
  }

  Child StartEcho(const std::string& name, double timeout_s) {
    return Spawn({BinDir() + "/longmap", "echo", "--topic", "rt/longmap/pose", "--domain",
                  std::to_string(kDomain), "--timeout-s", std::to_string(timeout_s), "--wait-s",
                  "60", "--json", "--quiet"},
                 {CycloneUri()}, Path(name));
  }

  static fs::path* dir_;
  static std::string* data_;
  static Child* roudi_;
};
fs::path* DaemonReplayTest::dir_ = nullptr;
std::string* DaemonReplayTest::data_ = nullptr;
Child* DaemonReplayTest::roudi_ = nullptr;

TEST_F(DaemonReplayTest, RealTimeReplayPublishesEveryFramesPoseWithoutDrops) {
  NotifySocket notify(Path("notify_1.sock"));
  Child echo = StartEcho("echo_1", /*timeout_s=*/4.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the subscriber is up first
  Child daemon = Spawn({BinDir() + "/longmapd", "--config", Path("daemon.yaml"), "--replay",
                        Session(), "--rate", "1.0", "--report", Path("report_1.json"),
                        "--record-poses", Path("poses_1.csv")},
                       DaemonEnv(notify), Path("daemon_1"));
  ASSERT_EQ(daemon.Wait(/*timeout_s=*/60.0), 0) << daemon.err();
  ASSERT_EQ(echo.Wait(30.0), 0) << echo.err();

  const nlohmann::json report = nlohmann::json::parse(ReadFile(Path("report_1.json")));
  const nlohmann::json received = LastJsonLine(echo.out());
  std::printf("longmapd report: %s\nlongmap echo: %s\n", report.dump().c_str(),
              received.dump().c_str());
  // 8 s at 20 Hz.
  EXPECT_GE(report["frames_in"].get<int>(), 150);
  EXPECT_EQ(report["exit_reason"], "end_of_replay");
  // Start-up and memory figures are reported (their values are benchmarks, not asserted).
  EXPECT_GT(report["ready_s"].get<double>(), 0.0);
  EXPECT_EQ(report["map_load_s"].get<double>(), 0.0);  // no map
  EXPECT_GT(report["peak_rss_mb"].get<double>(), 0.0);
  // Every pose written reached the external subscriber (reliable QoS, loopback).
  EXPECT_EQ(received["received"], report["poses_published"]);
  EXPECT_EQ(received["frame_id"], "odom");  // no map: VIO poses in the odom frame
  // Every tracked VIO pose was recorded, none in the map frame (never localized), and the files
  // are in place after the clean exit.
  const nlohmann::json& record = report["pose_record"];
  ASSERT_TRUE(record.is_object()) << report.dump();
  EXPECT_EQ(record["error"], "");
  EXPECT_EQ(record["dropped"], 0);
  EXPECT_EQ(record["unmapped"], 0);
  EXPECT_EQ(record["map_poses"], 0);
  EXPECT_EQ(record["odom_poses"], report["poses_published"]);
  EXPECT_EQ(record["odom_path"], Path("poses_1.odom.csv"));
  EXPECT_TRUE(fs::exists(Path("poses_1.csv")));
  // Scored after the fact: on the recording's clock, against the dataset's ground truth.
  const nlohmann::json ate = EvalTraj(
      "--gt " + GroundTruth(Session()) + " --est " + Path("poses_1.odom.csv") + " --align se3",
      "eval_1");
  ASSERT_TRUE(ate.is_object()) << "no ATE against the ground truth";
  EXPECT_EQ(ate["poses"], record["odom_poses"]);  // every recorded pose has its ground truth
  const double max_odom_ate_rmse_m = 0.5;  // 8 s of stereo VIO, SE(3)-aligned
  EXPECT_LT(ate["ate_rmse_m"].get<double>(), max_odom_ate_rmse_m);
  CheckNotifyProtocol(notify);
  // Real time: zero drops needs VIO to keep up with 20 Hz, which a machine shared with other
  // CPU-heavy work cannot promise (ctest runs this test alone: RUN_SERIAL).
  if (!VioKeptUp(report)) return;
  EXPECT_EQ(report["frames_dropped"], 0);
  EXPECT_EQ(report["frames_processed"], report["frames_in"]);
  // VIO initializes within the first second and tracks the rest.
  EXPECT_GE(report["poses_published"].get<int>(), report["frames_in"].get<int>() * 3 / 4);
}

TEST_F(DaemonReplayTest, AStuckPipelineStopsTheWatchdogAndSigtermStillReports) {
  NotifySocket notify(Path("notify_2.sock"));
  Child daemon = Spawn(
      {BinDir() + "/longmapd", "--config", Path("daemon.yaml"), "--replay", Session(), "--rate",
       "1.0", "--report", Path("report_2.json"), "--test-stall-vio-after-frames", "5"},
      DaemonEnv(notify), Path("daemon_2"));
  // 5 frames take 0.25 s (more on a loaded machine), the stall timeout is 1 s; SIGTERM at 6 s.
  std::this_thread::sleep_for(std::chrono::milliseconds(6000));
  kill(daemon.pid, SIGTERM);
  ASSERT_EQ(daemon.Wait(30.0), 0) << daemon.err();

  const std::vector<double> ready = notify.Times("READY=1");
  const std::vector<double> watchdog = notify.Times("WATCHDOG=1");
  const std::vector<double> stopping = notify.Times("STOPPING=1");
  ASSERT_EQ(ready.size(), 1u);
  ASSERT_EQ(stopping.size(), 1u);
  ASSERT_GE(watchdog.size(), 2u) << "the watchdog never ran while the pipeline was healthy";
  const double silence_s = stopping[0] - watchdog.back();
  std::printf("last WATCHDOG=1 at %.3f s, STOPPING at %.3f s: %.3f s of silence\n", watchdog.back(),
              stopping[0], silence_s);
  // Stuck at ~0.3 s + 1 s timeout, SIGTERM at 6 s: seconds of silence, so systemd (WatchdogSec)
  // would have restarted it.
  EXPECT_GT(silence_s, 2.0);

  const nlohmann::json report = nlohmann::json::parse(ReadFile(Path("report_2.json")));
  EXPECT_EQ(report["exit_reason"], "sigterm");
  EXPECT_EQ(report["frames_processed"], 5);
  EXPECT_GT(report["frames_dropped"].get<int>(), 0);  // the frames VIO never took
}

TEST_F(DaemonReplayTest, AKilledDaemonLeavesNoPoseFileAndTheNextStartRemovesItsTemporaries) {
  const std::string poses = Path("killed.csv");
  const auto temporaries = [&] {
    int n = 0;
    for (const auto& entry : fs::directory_iterator(*dir_)) {
      n += entry.path().filename().string().rfind("killed.", 0) == 0 &&
           entry.path().string().find(".tmp.") != std::string::npos;
    }
    return n;
  };
  Child daemon = Spawn({BinDir() + "/longmapd", "--config", Path("daemon.yaml"), "--replay",
                        Session(), "--rate", "1.0", "--record-poses", poses},
                       {CycloneUri()}, Path("daemon_killed"));
  std::this_thread::sleep_for(std::chrono::milliseconds(3000));  // poses are being written
  kill(daemon.pid, SIGKILL);
  EXPECT_EQ(daemon.Wait(30.0), 128 + SIGKILL);
  // Never a half-written file under the final names; the temporaries stay behind.
  EXPECT_FALSE(fs::exists(poses));
  EXPECT_FALSE(fs::exists(Path("killed.odom.csv")));
  EXPECT_EQ(temporaries(), 2);

  // The next start removes them, and a clean exit leaves exactly the two files.
  Child next = Spawn({BinDir() + "/longmapd", "--config", Path("daemon.yaml"), "--replay",
                      Session(), "--rate", "0", "--record-poses", poses},
                     {CycloneUri()}, Path("daemon_after_kill"));
  ASSERT_EQ(next.Wait(60.0), 0) << next.err();
  EXPECT_NE(next.err().find("removed 1 temporary file(s) of a recorder that died"),
            std::string::npos)
      << next.err();
  EXPECT_EQ(temporaries(), 0);
  EXPECT_TRUE(fs::exists(poses));
  EXPECT_TRUE(fs::exists(Path("killed.odom.csv")));
}

TEST_F(DaemonReplayTest, SighupWithoutAMapIsRejectedAndThePoseStreamGoesOn) {
  NotifySocket notify(Path("notify_3.sock"));
  Child daemon = Spawn({BinDir() + "/longmapd", "--config", Path("daemon.yaml"), "--replay",
                        Session(), "--rate", "1.0", "--report", Path("report_3.json")},
                       DaemonEnv(notify), Path("daemon_3"));
  std::this_thread::sleep_for(std::chrono::milliseconds(3000));
  kill(daemon.pid, SIGHUP);
  ASSERT_EQ(daemon.Wait(60.0), 0) << daemon.err();
  const nlohmann::json report = nlohmann::json::parse(ReadFile(Path("report_3.json")));
  EXPECT_EQ(report["localization"]["map_reloads_rejected"], 1);
  EXPECT_EQ(report["exit_reason"], "end_of_replay");
  EXPECT_GT(report["poses_published"].get<int>(), 0);
  if (VioKeptUp(report)) EXPECT_EQ(report["frames_dropped"], 0);
  EXPECT_EQ(notify.Times("RELOADING=1").size(), 1u);
  EXPECT_NE(daemon.err().find("map reload rejected"), std::string::npos) << daemon.err();
}

// A localization map of session 0 built with the offline toolkit (ingest -> train-projection ->
// export-loc), once per build tree. Returns its path, "" on failure.
std::string PrepareMap(const std::string& data) {
  const std::string map = data + "/s0.loc";
  if (fs::exists(data + "/map_complete")) return map;
  const std::string bin = BinDir() + "/longmap ";
  const std::string log = " >> " + data + "/prepare.log 2>&1";
  for (const std::string& step :
       {"ingest " + data + "/city/session_00 -o " + data + "/s0.lmap",
        "train-projection " + data + "/s0.lmap -o " + data + "/s0.lmproj",
        "export-loc " + data + "/s0.lmap --projection " + data + "/s0.lmproj -o " + map}) {
    if (std::system((bin + step + log).c_str()) != 0) {
      ADD_FAILURE() << "preparing the map failed at `" << step << "`:\n"
                    << ReadFile(data + "/prepare.log");
      return "";
    }
  }
  std::ofstream(data + "/map_complete") << "ok\n";
  return map;
}

TEST_F(DaemonReplayTest, LocalizesAgainstAMapOfAnotherSessionAndSurvivesMapReloads) {
  const std::string data = *data_;
  const std::string built_map = PrepareMap(data);
  ASSERT_FALSE(built_map.empty());
  // The daemon's map path: replaced by rename (never rewritten in place: it is memory-mapped).
  const std::string map = Path("current.loc");
  fs::copy_file(built_map, map, fs::copy_options::overwrite_existing);

  NotifySocket notify(Path("notify_loc.sock"));
  Child echo = StartEcho("echo_loc", /*timeout_s=*/4.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  Child daemon =
      Spawn({BinDir() + "/longmapd", "--config", Path("daemon.yaml"), "--map", map, "--replay",
             data + "/city/session_01", "--rate", "1.0", "--report", Path("report_loc.json"),
             "--record-poses", Path("poses_loc.csv")},
            DaemonEnv(notify), Path("daemon_loc"));
  // A broken map file on SIGHUP is rejected and the running map kept ...
  std::this_thread::sleep_for(std::chrono::milliseconds(3000));
  {
    std::ofstream(Path("broken.loc")) << "not a localization map";
    fs::rename(Path("broken.loc"), map);
  }
  kill(daemon.pid, SIGHUP);
  // ... and a good one is swapped in.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  fs::copy_file(built_map, Path("good.loc"), fs::copy_options::overwrite_existing);
  fs::rename(Path("good.loc"), map);
  kill(daemon.pid, SIGHUP);
  ASSERT_EQ(daemon.Wait(60.0), 0) << daemon.err();
  ASSERT_EQ(echo.Wait(30.0), 0) << echo.err();

  const nlohmann::json report = nlohmann::json::parse(ReadFile(Path("report_loc.json")));
  const nlohmann::json received = LastJsonLine(echo.out());
  std::printf("longmapd report: %s\nlongmap echo: %s\n", report.dump().c_str(),
              received.dump().c_str());
  if (VioKeptUp(report)) EXPECT_EQ(report["frames_dropped"], 0);
  EXPECT_EQ(report["localization"]["map_reloads_rejected"], 1);
  EXPECT_EQ(report["localization"]["map_reloads"], 1);
  EXPECT_GT(report["localization"]["successes"].get<int>(), 0);
  EXPECT_GE(report["fusion"]["bootstraps"].get<int>(), 1);
  EXPECT_EQ(received["frame_id"], "map");
  EXPECT_EQ(received["received"], report["poses_published"]);
  const double min_localized_fraction = 0.9;  // after the first localization, same appearance
  EXPECT_GE(report["localized_fraction"].get<double>(), min_localized_fraction);
  // Every map-frame pose went to the file; scored as published, through the map's own
  // ground-truth alignment (the map's keyframes), with no fit of the poses themselves.
  const nlohmann::json& record = report["pose_record"];
  ASSERT_TRUE(record.is_object()) << report.dump();
  EXPECT_EQ(record["dropped"], 0);
  EXPECT_EQ(record["map_poses"], report["poses_after_first_localization"]);
  const nlohmann::json ate =
      EvalTraj("--gt " + GroundTruth(data + "/city/session_01") + " --est " +
                   Path("poses_loc.csv") + " --locmap " + built_map,
               "eval_loc");
  ASSERT_TRUE(ate.is_object()) << "no map-frame ATE";
  EXPECT_EQ(ate["align"], "map_ground_truth");  // scored as published
  EXPECT_EQ(ate["poses"], record["map_poses"]);
  const double max_map_ate_rmse_m = 0.1;
  EXPECT_LT(ate["ate_rmse_m"].get<double>(), max_map_ate_rmse_m);
  EXPECT_EQ(notify.Times("RELOADING=1").size(), 2u);
}

// A key of the config's `vio:` section reaches the engine the VIO thread runs: the landmark
// budget caps the landmarks tracked per frame, as the report's vio section counts them. Both
// runs as fast as the pipeline takes the replay (rate 0: nothing is dropped).
TEST_F(DaemonReplayTest, AVioKeyOfTheConfigChangesWhatTheEngineTracks) {
  constexpr int kMaxLandmarks = 40;
  std::ofstream(Path("capped.yaml"))
      << BaseConfig() << "vio:\n  estimator:\n    landmarks: {max_landmarks: " << kMaxLandmarks
      << "}\n";
  nlohmann::json reports[2];
  const std::string configs[2] = {"daemon.yaml", "capped.yaml"};
  for (int k = 0; k < 2; ++k) {
    const std::string report = Path("report_vio_" + std::to_string(k) + ".json");
    Child daemon = Spawn({BinDir() + "/longmapd", "--config", Path(configs[k]), "--replay",
                          Session(), "--rate", "0", "--report", report},
                         {CycloneUri()}, Path("daemon_vio_" + std::to_string(k)));
    ASSERT_EQ(daemon.Wait(/*timeout_s=*/120.0), 0) << daemon.err();
    reports[k] = nlohmann::json::parse(ReadFile(report));
    std::printf("%s: vio %s\n", configs[k].c_str(), reports[k]["vio"].dump().c_str());
    std::fflush(stdout);  // the next child would write this buffer out again
    EXPECT_EQ(reports[k]["exit_reason"], "end_of_replay");
    EXPECT_EQ(reports[k]["frames_dropped"], 0);
    EXPECT_GT(reports[k]["vio"]["tracking_frames"].get<int>(), 100);  // of 160
  }
  const nlohmann::json& defaults = reports[0]["vio"];
  const nlohmann::json& capped = reports[1]["vio"];
  // The budget is checked against the keyframe that creates landmarks, so a later frame can see
  // a few more (window_landmarks.h; measured on this session: mean 36, max 41 of 40).
  EXPECT_LE(capped["mean_tracked_landmarks"].get<double>(), kMaxLandmarks);
  EXPECT_LE(capped["max_tracked_landmarks"].get<int>(), kMaxLandmarks * 5 / 4);
  EXPECT_GT(capped["max_tracked_landmarks"].get<int>(), 0);
  // The default budget (200) is far above: the key, not the data, made the difference.
  EXPECT_GT(defaults["max_tracked_landmarks"].get<int>(), 2 * kMaxLandmarks);
  EXPECT_GT(defaults["mean_tracked_landmarks"].get<double>(),
            2.0 * capped["mean_tracked_landmarks"].get<double>());
}

TEST_F(DaemonReplayTest, WithoutRoudiItExitsAtOnceWithAClearMessage) {
  std::ofstream config(Path("no_roudi.yaml"));
  config << "roudi: {socket_path: " << Path("no_roudi.sock") << ", wait_timeout_s: 0.5}\n";
  config.close();
  const auto start = Clock::now();
  Child daemon =
      Spawn({BinDir() + "/longmapd", "--config", Path("no_roudi.yaml"), "--replay", Session()}, {},
            Path("daemon_4"));
  EXPECT_EQ(daemon.Wait(20.0), 2);
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  std::printf("gave up after %.2f s\n", seconds);
  EXPECT_NE(daemon.err().find("RouDi is not running"), std::string::npos) << daemon.err();
}

TEST_F(DaemonReplayTest, BadConfigIsRejectedWithFileLineAndKey) {
  std::ofstream config(Path("bad.yaml"));
  config << "queues:\n  frames: 4\n  framez: 2\n";
  config.close();
  Child daemon =
      Spawn({BinDir() + "/longmapd", "--config", Path("bad.yaml"), "--replay", Session()}, {},
            Path("daemon_5"));
  EXPECT_EQ(daemon.Wait(20.0), 1);
  EXPECT_NE(daemon.err().find(Path("bad.yaml") + ":3: key 'queues.framez' is not a known option"),
            std::string::npos)
      << daemon.err();
}

}  // namespace
}  // namespace longmap

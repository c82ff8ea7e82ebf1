// longmap echo: a DDS subscriber for longmapd's outputs. Prints each pose (or odometry, or
// status) as it arrives; with --json, one summary line at the end including the receive latency
// (receive time - header stamp) p50/p99/max. The stamps are the image times on the daemon's
// CLOCK_MONOTONIC, so the latency is meaningful on the same host only.

#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "ros_dds/dds_io.h"
#include "shared/core/resource_usage.h"
#include "shared/core/time.h"

namespace longmap::cli {
namespace {

dds::TopicType TypeOfTopic(const std::string& topic) {
  if (topic.find("odom") != std::string::npos) return dds::TopicType::kOdometry;
  if (topic.find("status") != std::string::npos) return dds::TopicType::kStatus;
  return dds::TopicType::kPoseStamped;
}

void PrintSample(const dds::ReceivedSample& s, double latency_ms) {
  if (s.type == dds::TopicType::kStatus) {
    const dds::StatusData& st = s.status;
    std::printf("status %.6f %s frames %llu/%llu dropped %llu poses %llu p50 %.2f ms\n",
                core::NsToSeconds(st.stamp_ns), st.localization_state_name.c_str(),
                static_cast<unsigned long long>(st.frames_processed),
                static_cast<unsigned long long>(st.frames_in),
                static_cast<unsigned long long>(st.frames_dropped),
                static_cast<unsigned long long>(st.poses_published), st.latency_p50_ms);
    return;
  }
  const dds::PoseStampedData& p = s.pose;
  std::printf("%.6f %s %.4f %.4f %.4f %.5f %.5f %.5f %.5f", core::NsToSeconds(p.stamp_ns),
              p.frame_id.c_str(), p.pose.t().x(), p.pose.t().y(), p.pose.t().z(), p.pose.q().x(),
              p.pose.q().y(), p.pose.q().z(), p.pose.q().w());
  if (s.type == dds::TopicType::kOdometry) {
    // 1-sigma of position (m) and rotation (rad) from the pose covariance's diagonal.
    const Eigen::Matrix<double, 6, 1> sigma = s.odometry.pose_covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
    std::printf(" sigma xyz %.4f %.4f %.4f rpy %.5f %.5f %.5f", sigma[0], sigma[1], sigma[2],
                sigma[3], sigma[4], sigma[5]);
  }
  std::printf(" (%.2f ms)\n", latency_ms);
}

// {"count", "p50", "p90", "p99", "max", "mean"} in ms, nearest-rank percentiles (core::Percentile:
// each one a latency that occurred); all 0 when nothing arrived.
nlohmann::json LatencyJson(const std::vector<double>& latencies_ms) {
  const double mean_ms =
      latencies_ms.empty() ? 0.0
                           : std::accumulate(latencies_ms.begin(), latencies_ms.end(), 0.0) /
                                 static_cast<double>(latencies_ms.size());
  return {{"count", latencies_ms.size()},
          {"p50", core::Percentile(latencies_ms, 0.50)},
          {"p90", core::Percentile(latencies_ms, 0.90)},
          {"p99", core::Percentile(latencies_ms, 0.99)},
          {"max", core::Percentile(latencies_ms, 1.0)},
          {"mean", mean_ms}};
}

}  // namespace

int RunEcho(int argc, char** argv) {
  CLI::App app{
      "Subscribe to a longmapd DDS topic and print what arrives (CYCLONEDDS_URI selects "
      "the network, config/cyclonedds.xml: loopback).",
      "longmap echo"};
  std::string topic = "rt/longmap/pose";
  int64_t count = 0;
  double timeout_s = 10.0;
  double wait_s = 30.0;
  int domain = 0;
  bool json = false;
  bool quiet = false;
  app.add_option("--topic", topic, "rt/longmap/pose, rt/longmap/odom or rt/longmap/status")
      ->capture_default_str();
  app.add_option("--count", count, "stop after this many samples (0 = until the timeout)")
      ->capture_default_str();
  app.add_option("--timeout-s", timeout_s, "stop when nothing arrived for this long (s)")
      ->capture_default_str();
  app.add_option("--wait-s", wait_s, "wait this long for the first sample (s)")
      ->capture_default_str();
  app.add_option("--domain", domain, "DDS domain id")->capture_default_str();
  app.add_flag("--json", json, "print a JSON summary as the last line");
  app.add_flag("--quiet", quiet, "do not print each sample");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (timeout_s <= 0.0 || wait_s <= 0.0) {
    return Fail("echo", "--timeout-s and --wait-s must be > 0");
  }

  auto participant = dds::Participant::Create(domain);
  if (!participant.ok()) return Fail("echo", participant.status().ToString());
  const dds::TopicType type = TypeOfTopic(topic);
  auto reader = dds::Reader::Create(participant->get(), type, topic, 10);
  if (!reader.ok()) return Fail("echo", reader.status().ToString());

  std::vector<double> latencies_ms;
  int64_t received = 0;
  std::string frame_id;
  int64_t first_ns = 0;
  int64_t last_ns = 0;
  int64_t frames_dropped = -1;  // from the last status sample
  core::Matrix6d last_pose_covariance = core::Matrix6d::Zero();  // odometry
  while (count == 0 || received < count) {
    auto taken = (*reader)->Take(core::SecondsToNs(received == 0 ? wait_s : timeout_s));
    if (!taken.ok()) return Fail("echo", taken.status().ToString());
    if (!taken->has_value()) break;  // timeout
    const dds::ReceivedSample& s = **taken;
    const int64_t stamp_ns = type == dds::TopicType::kStatus ? s.status.stamp_ns : s.pose.stamp_ns;
    const double latency_ms = core::NsToMilliseconds(s.received_ns - stamp_ns);
    if (type != dds::TopicType::kStatus) latencies_ms.push_back(latency_ms);
    if (type == dds::TopicType::kStatus)
      frames_dropped = static_cast<int64_t>(s.status.frames_dropped);
    if (received == 0) first_ns = s.received_ns;
    last_ns = s.received_ns;
    frame_id = s.pose.frame_id;
    if (type == dds::TopicType::kOdometry) last_pose_covariance = s.odometry.pose_covariance;
    ++received;
    if (!quiet) PrintSample(s, latency_ms);
  }
  std::fflush(stdout);
  if (!json) {
    std::fprintf(stderr, "longmap echo: %lld samples on %s, latency p50 %.2f ms p99 %.2f ms\n",
                 static_cast<long long>(received), topic.c_str(),
                 core::Percentile(latencies_ms, 0.50), core::Percentile(latencies_ms, 0.99));
  } else {
    nlohmann::json summary = {{"command", "echo"},
                              {"topic", topic},
                              {"type", dds::TopicTypeName(type)},
                              {"received", received},
                              {"frame_id", frame_id},
                              {"duration_s", core::NsToSeconds(last_ns - first_ns)},
                              {"latency_ms", LatencyJson(latencies_ms)}};
    if (frames_dropped >= 0) summary["frames_dropped"] = frames_dropped;
    if (type == dds::TopicType::kOdometry) {
      // The last sample's 1-sigma, ROS order: x y z (m), roll pitch yaw axes (rad).
      const Eigen::Matrix<double, 6, 1> sigma = last_pose_covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
      summary["last_pose_sigma"] = std::vector<double>(sigma.data(), sigma.data() + 6);
    }
    PrintJsonLine(summary);
  }
  return received > 0 ? 0
                      : Fail("echo", "nothing received on " + topic + " within " +
                                         std::to_string(wait_s) + " s");
}

}  // namespace longmap::cli

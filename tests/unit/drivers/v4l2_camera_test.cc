#include "drivers/v4l2/v4l2_camera.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "drivers/v4l2/discovery.h"
#include "drivers/v4l2/pixel_format.h"
#include "drivers/v4l2/v4l2_source.h"
#include "shared/core/time.h"
#include "tests/unit/drivers/fake_v4l2.h"

namespace longmap::drivers::v4l2 {
namespace {
namespace fs = std::filesystem;
using testing::FakeEvent;
using testing::FakeNode;
using testing::FakeV4l2;

constexpr core::TimeNs kMs = core::kNsPerMillisecond;

// A fake sysfs: USB devices under devices/, video nodes under class/video4linux/ whose `device`
// link points at the USB interface directory, as on a real machine.
class FakeSysfs {
 public:
  FakeSysfs() {
    root_ = fs::temp_directory_path() /
            ("longmap_sysfs_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::remove_all(root_);
    fs::create_directories(root_ / "class" / "video4linux");
  }
  ~FakeSysfs() { fs::remove_all(root_); }

  void AddUsbVideoNode(const std::string& video, const std::string& port, const std::string& vid,
                       const std::string& pid, const std::string& serial, int interface_number,
                       int index = 0) {
    const fs::path usb = root_ / "devices" / "pci0000:00" / "usb2" / port;
    const fs::path intf = usb / (port + ":1." + std::to_string(interface_number));
    fs::create_directories(intf);
    Write(usb / "idVendor", vid);
    Write(usb / "idProduct", pid);
    if (!serial.empty()) Write(usb / "serial", serial);
    char hex[8];
    std::snprintf(hex, sizeof(hex), "%02x", interface_number);
    Write(intf / "bInterfaceNumber", hex);
    const fs::path node = root_ / "class" / "video4linux" / video;
    fs::create_directories(node);
    Write(node / "index", std::to_string(index));
    fs::create_directory_symlink(intf, node / "device");
  }
  void AddPlatformVideoNode(const std::string& video) {
    const fs::path dev = root_ / "devices" / "platform" / "vivid.0";
    fs::create_directories(dev);
    const fs::path node = root_ / "class" / "video4linux" / video;
    fs::create_directories(node);
    fs::create_directory_symlink(dev, node / "device");
  }
  void RemoveVideoNode(const std::string& video) {
    fs::remove_all(root_ / "class" / "video4linux" / video);
  }
  std::string root() const { return root_.string(); }

 private:
  static void Write(const fs::path& p, const std::string& text) {
    std::ofstream(p) << text << "\n";
  }
  static inline int counter_ = 0;
  fs::path root_;
};

FakeNode CaptureNode(std::vector<uint32_t> formats) {
  FakeNode node;
  node.formats = std::move(formats);
  return node;
}

V4l2CameraOptions Zr300FisheyeOptions() {
  V4l2CameraOptions o;
  o.label = "cam0";
  o.identity.usb_vendor_id = 0x8086;
  o.identity.usb_product_id = 0x0ad0;
  o.identity.usb_port_path = "2-1.3";
  o.fps = 30.0;
  return o;
}

struct Delivered {
  std::vector<CameraFrame> frames;
  V4l2Camera::FrameCallback Callback() {
    return [this](CameraFrame&& f) { frames.push_back(std::move(f)); };
  }
};

TEST(V4l2DiscoveryTest, ListsUsbNodesWithIdentityAndSkipsOthers) {
  FakeSysfs sysfs;
  sysfs.AddUsbVideoNode("video2", "2-1.3", "8086", "0ad0", "", 0, 0);
  sysfs.AddUsbVideoNode("video10", "1-4", "046d", "0825", "ABC123", 0, 0);
  sysfs.AddPlatformVideoNode("video0");
  const std::vector<UsbVideoNode> nodes = ListUsbVideoNodes(sysfs.root(), "/dev");
  ASSERT_EQ(nodes.size(), 2u);
  EXPECT_EQ(nodes[0].name, "video2");  // numeric order, not text order
  EXPECT_EQ(nodes[0].device_path, "/dev/video2");
  EXPECT_EQ(nodes[0].vendor_id, 0x8086);
  EXPECT_EQ(nodes[0].product_id, 0x0ad0);
  EXPECT_EQ(nodes[0].port_path, "2-1.3");
  EXPECT_EQ(nodes[0].serial, "");
  EXPECT_EQ(nodes[0].interface_number, 0);
  EXPECT_EQ(nodes[1].name, "video10");
  EXPECT_EQ(nodes[1].serial, "ABC123");

  CameraIdentity id;
  id.usb_vendor_id = 0x046d;
  id.usb_product_id = 0x0825;
  EXPECT_FALSE(Matches(id, nodes[0]));
  EXPECT_TRUE(Matches(id, nodes[1]));
  id.usb_serial = "XYZ";
  EXPECT_FALSE(Matches(id, nodes[1]));
  id.usb_serial = "ABC123";
  id.usb_port_path = "1-4";
  EXPECT_TRUE(Matches(id, nodes[1]));
  EXPECT_EQ(id.ToString(), "046d:0825 port 1-4 serial ABC123");
  EXPECT_TRUE(ListUsbVideoNodes(sysfs.root() + "/missing", "/dev").empty());
}

TEST(PixelFormatTest, ConvertsEveryAcceptedFormatToGrey) {
  // 2x2 image, stride 6 bytes for 16-bit formats (2 bytes of padding per row).
  const std::vector<uint8_t> y16 = {0x11, 10, 0x22, 20, 0, 0, 0x33, 30, 0x44, 40, 0, 0};
  std::vector<uint8_t> grey;
  ASSERT_TRUE(ConvertToGrey8(kFourCcY16, y16.data(), y16.size(), 2, 2, 6, &grey).ok());
  EXPECT_EQ(grey, (std::vector<uint8_t>{10, 20, 30, 40}));
  const std::vector<uint8_t> yuyv = {10, 128, 20, 128, 9, 9, 30, 128, 40, 128, 9, 9};
  ASSERT_TRUE(ConvertToGrey8(kFourCcYuyv, yuyv.data(), yuyv.size(), 2, 2, 6, &grey).ok());
  EXPECT_EQ(grey, (std::vector<uint8_t>{10, 20, 30, 40}));
  const std::vector<uint8_t> raw8 = {10, 20, 7, 30, 40, 7};
  ASSERT_TRUE(ConvertToGrey8(kFourCcRaw8, raw8.data(), raw8.size(), 2, 2, 3, &grey).ok());
  EXPECT_EQ(grey, (std::vector<uint8_t>{10, 20, 30, 40}));

  const core::Status mjpg =
      ConvertToGrey8(FourCc('M', 'J', 'P', 'G'), raw8.data(), raw8.size(), 2, 2, 3, &grey);
  EXPECT_EQ(mjpg.message(), "pixel format 'MJPG': expected GREY, Y8, Y800, RAW8, Y16 or YUYV");
  const core::Status small = ConvertToGrey8(kFourCcGrey, raw8.data(), 4, 2, 2, 3, &grey);
  EXPECT_EQ(small.message(), "image buffer of 4 bytes: expected at least 5");
  EXPECT_EQ(FourCcToString(kFourCcY16), "Y16 ");
}

// The whole state machine in one session: format choice past a metadata node, frames with
// stride padding, a sequence gap, EINTR on poll and on DQBUF, an error buffer, a short buffer, a
// spurious wake-up, a non-monotonic timestamp, an unplug, a failed rediscovery, and a replug
// under another /dev/videoN that streams again. Every counter is checked exactly.
TEST(V4l2CameraTest, FullSessionCountsEveryFaultAndRecoversFromUnplug) {
  FakeSysfs sysfs;
  sysfs.AddUsbVideoNode("video0", "2-1.3", "8086", "0ad0", "", 0, 1);  // uvc metadata node
  sysfs.AddUsbVideoNode("video1", "2-1.3", "8086", "0ad0", "", 0, 0);
  sysfs.AddUsbVideoNode("video5", "1-4", "046d", "0825", "", 0, 0);  // another camera
  FakeV4l2 fake;
  FakeNode meta;
  meta.device_caps = V4L2_CAP_META_CAPTURE | V4L2_CAP_STREAMING;
  fake.AddNode("/dev/video0", meta);
  FakeNode fisheye = CaptureNode({FourCc('M', 'J', 'P', 'G'), kFourCcYuyv, kFourCcGrey});
  fisheye.stride_padding = 64;
  const int64_t t0 = 1'000'000'000'000;  // 1000 s of host uptime
  auto frame_at = [&](uint32_t seq) { return FakeEvent::Frame(seq, t0 + seq * 33'333'000, seq); };
  fisheye.script = {frame_at(0), frame_at(1), frame_at(2),
                    frame_at(4),  // 3 lost in the driver: a gap of one
                    FakeEvent::Of(FakeEvent::Kind::kPollEintr)};
  FakeEvent error_frame = frame_at(5);
  error_frame.error_flag = true;
  FakeEvent short_frame = frame_at(6);
  short_frame.bytesused = 1000;
  FakeEvent host_stamped = frame_at(8);
  host_stamped.monotonic = false;
  for (const FakeEvent& e :
       {error_frame, short_frame, FakeEvent::Of(FakeEvent::Kind::kSpuriousWake),
        FakeEvent::Of(FakeEvent::Kind::kDqbufEintr), frame_at(7), host_stamped,
        FakeEvent::Of(FakeEvent::Kind::kUnplug)}) {
    fisheye.script.push_back(e);
  }
  fake.AddNode("/dev/video1", fisheye);

  core::ManualClock clock(t0);
  V4l2Environment env{&fake, &clock, sysfs.root(), "/dev"};
  V4l2CameraOptions options = Zr300FisheyeOptions();
  options.exposure_control = ExposureControl::kZr300FisheyeXu;
  options.exposure = 40;
  options.gain = 16;
  core::Expected<std::unique_ptr<V4l2Camera>> created_camera =
      V4l2Camera::Create(options, env);
  ASSERT_TRUE(created_camera.ok()) << created_camera.status().ToString();
  V4l2Camera& camera = **created_camera;
  Delivered out;

  EXPECT_EQ(camera.Status().health, StreamHealth::kStopped);
  EXPECT_EQ(camera.Step(out.Callback()), 0);  // opens
  ASSERT_TRUE(camera.streaming()) << camera.Status().last_error;
  EXPECT_EQ(camera.format().device_path, "/dev/video1");
  EXPECT_EQ(camera.format().fourcc, kFourCcGrey);  // GREY beats YUYV, MJPG is never taken
  EXPECT_EQ(camera.format().bytes_per_line, 640 + 64);
  EXPECT_EQ(camera.format().num_buffers, 4);
  EXPECT_DOUBLE_EQ(camera.format().fps, 30.0);
  EXPECT_EQ(fake.mapped(), 4);
  EXPECT_EQ(fake.xu_writes().at(1), 1u);   // strobe on
  EXPECT_EQ(fake.xu_writes().at(3), 40u);  // exposure
  EXPECT_EQ(fake.controls().at(V4L2_CID_GAIN), 16);

  for (int i = 0; i < 12 && camera.streaming(); ++i) {
    clock.AdvanceNs(10 * kMs);
    camera.Step(out.Callback());
  }
  ASSERT_FALSE(camera.streaming());
  const V4l2CameraStats& s = camera.stats();
  ASSERT_EQ(out.frames.size(), 6u);
  const std::vector<uint64_t> expected_sequences = {0, 1, 2, 4, 7, 8};
  for (size_t i = 0; i < out.frames.size(); ++i) {
    const CameraFrame& f = out.frames[i];
    EXPECT_EQ(f.sequence, expected_sequences[i]);
    EXPECT_EQ(f.width, 640);
    EXPECT_EQ(f.stride, 640);
    ASSERT_EQ(f.pixels.size(), 640u * 480u);
    // The stride padding is gone and the content is the device's.
    EXPECT_EQ(f.At(0, 0), static_cast<uint8_t>(f.sequence));
    EXPECT_EQ(f.At(639, 479), static_cast<uint8_t>(f.sequence + 639 + 479));
    if (f.sequence != 8) {
      EXPECT_EQ(f.t_ns, t0 + static_cast<int64_t>(f.sequence) * 33'333'000);
    }
  }
  EXPECT_EQ(s.frames, 6u);
  EXPECT_EQ(s.sequence_gaps, 1u);
  EXPECT_EQ(s.missed_frames, 1u);
  EXPECT_EQ(s.error_buffers, 1u);
  EXPECT_EQ(s.short_buffers, 1u);
  EXPECT_EQ(s.eintr, 2u);  // one poll, one DQBUF
  EXPECT_EQ(s.eagain, 1u);
  EXPECT_EQ(s.host_timestamps, 1u);
  EXPECT_EQ(s.unplugs, 1u);
  EXPECT_EQ(s.cancelled_buffers, 4u);  // all four were queued when it went
  EXPECT_EQ(out.frames[5].t_ns, clock.NowNs() - 10 * kMs) << "host-stamped at dequeue";
  // Everything released: no fd, no mapping left.
  EXPECT_EQ(fake.open_fds(), 0);
  EXPECT_EQ(fake.mapped(), 0);
  StreamStatus status = camera.Status();
  EXPECT_EQ(status.health, StreamHealth::kLost);
  EXPECT_EQ(status.counters.frames, 6u);
  EXPECT_EQ(status.counters.drops, 3u);  // the gap, the error buffer, the short buffer
  EXPECT_EQ(status.counters.sequence_gaps, 1u);
  EXPECT_EQ(status.counters.errors, 2u);

  // Before the reconnect interval nothing is tried.
  const core::TimeNs wait_ns = camera.Step(out.Callback());
  EXPECT_EQ(wait_ns, options.reconnect_interval_ns);
  EXPECT_EQ(s.open_failures, 0u);
  // The node has vanished from sysfs: rediscovery fails and says why.
  sysfs.RemoveVideoNode("video1");
  sysfs.RemoveVideoNode("video0");
  fake.RemoveNode("/dev/video1");
  clock.AdvanceNs(options.reconnect_interval_ns);
  camera.Step(out.Callback());
  EXPECT_EQ(s.open_failures, 1u);
  EXPECT_EQ(camera.Status().last_error,
            "camera 'cam0': no video node matches 8086:0ad0 port 2-1.3 under " + sysfs.root() +
                "/class/video4linux");

  // Replugged: same port, a new node number.
  sysfs.AddUsbVideoNode("video3", "2-1.3", "8086", "0ad0", "", 0, 0);
  FakeNode again = CaptureNode({kFourCcGrey});
  again.script = {FakeEvent::Frame(0, t0 + 5'000'000'000), FakeEvent::Frame(1, t0 + 5'033'333'000)};
  fake.AddNode("/dev/video3", again);
  clock.AdvanceNs(options.reconnect_interval_ns);
  camera.Step(out.Callback());
  ASSERT_TRUE(camera.streaming());
  EXPECT_EQ(camera.format().device_path, "/dev/video3");
  camera.Step(out.Callback());
  camera.Step(out.Callback());
  EXPECT_EQ(out.frames.size(), 8u);
  EXPECT_EQ(out.frames[6].sequence, 0u);  // counting restarts with the device: no false gap
  EXPECT_EQ(s.sequence_gaps, 1u);
  EXPECT_EQ(s.reconnects, 1u);
  EXPECT_EQ(camera.Status().counters.reconnects, 1u);
  // Problems more than degraded_hold_ns ago no longer degrade the stream.
  EXPECT_EQ(camera.Status().health, StreamHealth::kStreaming);

  camera.Close();
  EXPECT_EQ(fake.open_fds(), 0);
  EXPECT_EQ(fake.mapped(), 0);
  EXPECT_EQ(camera.Status().health, StreamHealth::kStopped);
}

TEST(V4l2CameraTest, DegradedRightAfterAProblem) {
  FakeV4l2 fake;
  FakeNode node = CaptureNode({kFourCcGrey});
  node.script = {FakeEvent::Frame(0, 1000), FakeEvent::Frame(2, 67'000'000)};
  fake.AddNode("/dev/video7", node);
  core::ManualClock clock(1'000'000);
  V4l2CameraOptions options;
  options.identity.device_path = "/dev/video7";
  core::Expected<std::unique_ptr<V4l2Camera>> created_camera =
      V4l2Camera::Create(options, V4l2Environment{&fake, &clock, "/nonexistent", "/dev"});
  ASSERT_TRUE(created_camera.ok()) << created_camera.status().ToString();
  V4l2Camera& camera = **created_camera;
  Delivered out;
  camera.Step(out.Callback());
  camera.Step(out.Callback());
  EXPECT_EQ(camera.Status().health, StreamHealth::kStreaming);
  camera.Step(out.Callback());  // frame 2: a gap
  EXPECT_EQ(camera.Status().health, StreamHealth::kDegraded);
  clock.AdvanceNs(options.degraded_hold_ns);
  camera.Step(out.Callback());  // nothing more arrives: stalled, still degraded
  EXPECT_EQ(camera.Status().health, StreamHealth::kDegraded);
  EXPECT_EQ(out.frames.size(), 2u);
}

TEST(V4l2CameraTest, ConvertsYuyvAndY16AndSetsV4l2Exposure) {
  for (uint32_t fourcc : {kFourCcYuyv, kFourCcY16}) {
    FakeV4l2 fake;
    FakeNode node = CaptureNode({fourcc});
    node.script = {FakeEvent::Frame(0, 5000, 7)};
    fake.AddNode("/dev/video0", node);
    core::ManualClock clock;
    V4l2CameraOptions options;
    options.identity.device_path = "/dev/video0";
    options.exposure = 100;
    core::Expected<std::unique_ptr<V4l2Camera>> created_camera =
        V4l2Camera::Create(options, V4l2Environment{&fake, &clock, "/nonexistent", "/dev"});
    ASSERT_TRUE(created_camera.ok()) << created_camera.status().ToString();
    V4l2Camera& camera = **created_camera;
    Delivered out;
    camera.Step(out.Callback());
    camera.Step(out.Callback());
    ASSERT_EQ(out.frames.size(), 1u) << FourCcToString(fourcc);
    EXPECT_EQ(out.frames[0].At(3, 2), 7 + 3 + 2);
    EXPECT_EQ(out.frames[0].At(600, 400), static_cast<uint8_t>(7 + 600 + 400));
    EXPECT_EQ(fake.controls().at(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_MANUAL);
    EXPECT_EQ(fake.controls().at(V4L2_CID_EXPOSURE_ABSOLUTE), 100);
  }
}

TEST(V4l2CameraTest, RejectsUnusableDevicesWithClearMessages) {
  FakeV4l2 fake;
  fake.AddNode("/dev/video0", CaptureNode({FourCc('M', 'J', 'P', 'G')}));
  FakeNode small = CaptureNode({kFourCcGrey});
  small.native_width = 320;
  small.native_height = 240;
  fake.AddNode("/dev/video1", small);
  core::ManualClock clock;
  Delivered out;
  V4l2CameraOptions options;
  options.identity.device_path = "/dev/video0";
  core::Expected<std::unique_ptr<V4l2Camera>> created_mjpg =
      V4l2Camera::Create(options, V4l2Environment{&fake, &clock, "/nonexistent", "/dev"});
  ASSERT_TRUE(created_mjpg.ok()) << created_mjpg.status().ToString();
  V4l2Camera& mjpg = **created_mjpg;
  mjpg.Step(out.Callback());
  EXPECT_EQ(mjpg.Status().last_error,
            "cam0 (/dev/video0): no accepted pixel format (offers: MJPG; expected "
            "GREY, Y8, Y800, RAW8, Y16 or YUYV). A ZR300 fisheye with an empty list needs Intel's "
            "patched uvcvideo module");
  options.identity.device_path = "/dev/video1";
  core::Expected<std::unique_ptr<V4l2Camera>> created_wrong_size =
      V4l2Camera::Create(options, V4l2Environment{&fake, &clock, "/nonexistent", "/dev"});
  ASSERT_TRUE(created_wrong_size.ok()) << created_wrong_size.status().ToString();
  V4l2Camera& wrong_size = **created_wrong_size;
  wrong_size.Step(out.Callback());
  EXPECT_EQ(wrong_size.Status().last_error,
            "cam0 (/dev/video1): asked for 640x480 GREY, the driver granted 320x240 "
            "GREY");
  EXPECT_EQ(wrong_size.Status().health, StreamHealth::kLost);
  EXPECT_EQ(fake.open_fds(), 0);
  EXPECT_EQ(fake.mapped(), 0);

  V4l2CameraOptions bad = options;
  bad.num_buffers = 2;
  EXPECT_EQ(bad.Validate().message(),
            "camera 'cam0': field 'num_buffers': expected in [4, 8], got 2");
}

TEST(V4l2CameraTest, ProbeReportsCapsAndFormats) {
  FakeV4l2 fake;
  fake.AddNode("/dev/video0", CaptureNode({kFourCcGrey, kFourCcYuyv}));
  auto info = ProbeVideoNode(fake, "/dev/video0");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->driver, "uvcvideo");
  EXPECT_TRUE(info->is_capture);
  ASSERT_EQ(info->formats.size(), 2u);
  EXPECT_EQ(info->formats[1].fourcc, kFourCcYuyv);
  ASSERT_EQ(info->formats[0].sizes.size(), 1u);
  EXPECT_EQ(info->formats[0].sizes[0], std::make_pair(640, 480));
  EXPECT_EQ(fake.open_fds(), 0);
  EXPECT_EQ(ProbeVideoNode(fake, "/dev/video9").status().message(),
            "open /dev/video9: No such file or directory (errno 2)");
}

class CollectingSink final : public SensorSink {
 public:
  void OnCameraFrame(CameraFrame&& frame) override {
    std::lock_guard<std::mutex> lock(mutex);
    frames.push_back(frame.sequence);
  }
  void OnImu(const ImuMeasurement&) override {}
  std::mutex mutex;
  std::vector<uint64_t> frames;
};

TEST(V4l2CameraTest, CreateRejectsInvalidOptionsWithTheField) {
  FakeV4l2 fake;
  core::ManualClock clock;
  V4l2CameraOptions options;
  options.identity.device_path = "/dev/video0";
  options.width = 0;
  const core::Expected<std::unique_ptr<V4l2Camera>> camera =
      V4l2Camera::Create(options, V4l2Environment{&fake, &clock, "/nonexistent", "/dev"});
  ASSERT_FALSE(camera.ok());
  EXPECT_EQ(camera.status().message(), "camera 'cam0': field 'width': expected > 0, got 0");
  // The source starts no camera when one of them is invalid.
  V4l2CameraSource source({options}, V4l2Environment{&fake, &clock, "/nonexistent", "/dev"});
  CollectingSink sink;
  EXPECT_EQ(source.Start(&sink).message(), "camera 'cam0': field 'width': expected > 0, got 0");
}

TEST(V4l2CameraSourceTest, ThreadDeliversAndStopJoins) {
  FakeV4l2 fake;
  FakeNode node = CaptureNode({kFourCcGrey});
  for (uint32_t i = 0; i < 5; ++i) node.script.push_back(FakeEvent::Frame(i, 1000 + i * 1000));
  fake.AddNode("/dev/video0", node);
  core::ManualClock clock;
  V4l2CameraOptions options;
  options.identity.device_path = "/dev/video0";
  options.poll_timeout_ms = 1;
  V4l2CameraSource source({options}, V4l2Environment{&fake, &clock, "/nonexistent", "/dev"});
  CollectingSink sink;
  ASSERT_TRUE(source.Start(&sink).ok());
  EXPECT_EQ(source.Start(&sink).message(), "V4l2CameraSource::Start: already started");
  for (int i = 0; i < 2000; ++i) {
    {
      std::lock_guard<std::mutex> lock(sink.mutex);
      if (sink.frames.size() == 5) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  source.Stop();
  EXPECT_EQ(sink.frames, (std::vector<uint64_t>{0, 1, 2, 3, 4}));
  const std::vector<StreamStatus> status = source.Status();
  ASSERT_EQ(status.size(), 1u);
  EXPECT_EQ(status[0].counters.frames, 5u);
  EXPECT_EQ(status[0].health, StreamHealth::kStopped);
  EXPECT_EQ(fake.open_fds(), 0);
  source.Stop();  // idempotent
}

}  // namespace
}  // namespace longmap::drivers::v4l2

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>
#include <vector>

#include "drivers/usb_imu/hw_monitor.h"
#include "drivers/usb_imu/motion_module_reader.h"
#include "drivers/usb_imu/motion_packet.h"
#include "drivers/usb_imu/zr300_imu_source.h"
#include "tests/unit/drivers/fake_usb.h"

namespace longmap::drivers::usb_imu {
namespace {
using testing::FakeDelivery;
using testing::FakeUsb;

constexpr core::TimeNs kMs = core::kNsPerMillisecond;
// The scaling, re-derived from the spec (zr300.md §2), not taken from the code under test.
constexpr double kAccelLsb = 9.80665 * 4.0 / 2048.0;
constexpr double kGyroLsb = 1000.0 * M_PI / (180.0 * 32767.0);

struct ImuIn {
  uint8_t source;  // 1 accel, 2 gyro
  uint16_t counter;
  uint32_t ticks;
  std::array<int16_t, 3> raw;
  bool valid = true;
};
struct EventIn {
  uint8_t source;  // 3..7
  uint16_t frame;
  uint32_t ticks;
};

void Put16(std::vector<uint8_t>& b, size_t at, uint16_t v) {
  b[at] = v & 0xff;
  b[at + 1] = v >> 8;
}
void Put32(std::vector<uint8_t>& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = (v >> (8 * i)) & 0xff;
}

// One 104-byte packet laid out as zr300.md §2 says.
std::vector<uint8_t> Packet(const std::vector<ImuIn>& imu, const std::vector<EventIn>& events,
                            uint16_t error_state = 0, int imu_count = -1) {
  std::vector<uint8_t> b(104, 0);
  Put16(b, 0, error_state);
  Put16(b, 2, 0x2 | (5 << 2));
  Put16(b, 4, imu_count >= 0 ? imu_count : static_cast<uint16_t>(imu.size()));
  Put16(b, 6, static_cast<uint16_t>(events.size()));
  for (size_t i = 0; i < imu.size(); ++i) {
    const size_t at = 8 + 12 * i;
    Put16(b, at,
          static_cast<uint16_t>(imu[i].source | ((imu[i].counter & 0xfff) << 3) |
                                (imu[i].valid ? 0x8000 : 0)));
    Put32(b, at + 2, imu[i].ticks);
    for (int k = 0; k < 3; ++k) Put16(b, at + 6 + 2 * k, static_cast<uint16_t>(imu[i].raw[k]));
  }
  for (size_t i = 0; i < events.size(); ++i) {
    const size_t at = 56 + 6 * i;
    Put16(b, at, static_cast<uint16_t>(events[i].source | ((events[i].frame & 0xfff) << 3)));
    Put32(b, at + 2, events[i].ticks);
  }
  return b;
}

class RecordingSink final : public SensorSink {
 public:
  void OnCameraFrame(CameraFrame&&) override {}
  void OnImu(const ImuMeasurement& m) override {
    std::lock_guard<std::mutex> lock(mutex);
    (m.has_accel ? accel : gyro).push_back(m);
  }
  void OnTimestampEvent(const TimestampEvent& e) override {
    std::lock_guard<std::mutex> lock(mutex);
    events.push_back(e);
  }
  size_t imu_count() {
    std::lock_guard<std::mutex> lock(mutex);
    return accel.size() + gyro.size();
  }
  std::mutex mutex;
  std::vector<ImuMeasurement> accel, gyro;
  std::vector<TimestampEvent> events;
};

UsbDeviceId Zr300Id() { return {0x8086, 0x0ad0, 2, "2-1.3"}; }

TEST(MotionPacketTest, ParsesFieldsAndScalesExactly) {
  const auto bytes = Packet({{1, 4095, 0xfffffff0u, {0x7ff0, static_cast<int16_t>(0xfff0), -1}},
                             {2, 17, 0x10u, {32767, -32767, 0}}},
                            {{4, 0xabc, 0x12345678u}});
  auto parsed = ParseMotionPacket(bytes.data());
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(parsed->cx3_counter(), 5);
  ASSERT_EQ(parsed->imu_count, 2);
  EXPECT_EQ(parsed->imu[0].source, 1);
  EXPECT_EQ(parsed->imu[0].counter, 4095);
  EXPECT_TRUE(parsed->imu[0].valid);
  EXPECT_EQ(parsed->imu[0].ticks, 0xfffffff0u);
  const Eigen::Vector3d a = AccelToMps2(parsed->imu[0].raw);
  EXPECT_DOUBLE_EQ(a.x(), 2047 * kAccelLsb);  // 0x7ff0 >> 4 = 2047: +4 g minus one count
  EXPECT_DOUBLE_EQ(a.y(), -1 * kAccelLsb);    // 0xfff0 >> 4 = -1 (arithmetic shift)
  EXPECT_DOUBLE_EQ(a.z(), -1 * kAccelLsb);    // the 4 LSBs of -1 are noise, not data
  EXPECT_NEAR(2047 * kAccelLsb, 39.2074, 1e-4);
  const Eigen::Vector3d g = GyroToRadps(parsed->imu[1].raw);
  EXPECT_NEAR(g.x(), 1000.0 * M_PI / 180.0, 1e-12);  // full scale: 1000 deg/s
  EXPECT_NEAR(g.y(), -1000.0 * M_PI / 180.0, 1e-12);
  ASSERT_EQ(parsed->event_count, 1);
  EXPECT_EQ(parsed->events[0].source, 4);
  EXPECT_EQ(parsed->events[0].frame_number, 0xabc);
  EXPECT_EQ(parsed->events[0].ticks, 0x12345678u);
  EXPECT_EQ(TicksToNs(32), 1000);  // 32 MHz
  EXPECT_EQ(TicksToNs(int64_t{1} << 32), 134'217'728'000);

  EXPECT_EQ(ParseMotionPacket(Packet({}, {}, 0, 5).data()).status().message(),
            "motion packet: imu_entries_num 5, non_imu_entries_num 0: expected at most 4 and 8");
  EXPECT_STREQ(ErrorBitName(5), "crc_error");
}

TEST(HwMonitorTest, EncodesTheRequestLayout) {
  const std::vector<uint8_t> r = EncodeHwMonitorRequest(0x0A, {1, 2, 3, 4}, {0xee});
  const std::vector<uint8_t> expected = {21, 0, 0xab, 0xcd, 0x0a, 0, 0, 0, 1, 0, 0, 0,   2,
                                         0,  0, 0,    3,    0,    0, 0, 4, 0, 0, 0, 0xee};
  EXPECT_EQ(r, expected);
}

// Synthesizes five minutes of ZR300 motion data - accel every 4 ms, gyro every 5 ms, fisheye
// events every 33 ms - starting 2 s before a 32-bit clock wrap, so the clock wraps three times
// and the 12-bit counters wrap dozens of times. Transfers arrive exactly when their newest
// sample was taken (no jitter), so every mapped time must equal host0 + ticks * 31.25 ns to the
// nanosecond: a one-tick drift per wrap would show. Along the way one packet is lost, one is
// flagged with error bits inside a three-packet transfer, one is malformed and one entry is
// invalid; each is counted and only its own samples go missing.
TEST(MotionModuleReaderTest, SynthesizedStreamExactAcrossWrapsWithFaults) {
  core::ManualClock clock(1'000 * core::kNsPerSecond);
  FakeUsb usb(&clock);
  usb.Plug(Zr300Id());
  std::vector<core::TimeNs> sleeps;
  MotionModuleEnvironment env{&usb, &clock, [&](core::TimeNs d) {
                                sleeps.push_back(d);
                                clock.AdvanceNs(d);
                              }};
  MotionModuleOptions options;
  RecordingSink sink;
  core::Expected<std::unique_ptr<MotionModuleReader>> created =
      MotionModuleReader::Create(options, env, &sink);
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  MotionModuleReader& reader = **created;

  EXPECT_EQ(reader.RunOnce(), 0);
  ASSERT_TRUE(reader.streaming()) << reader.Status()[0].last_error;
  const std::vector<std::pair<uint32_t, uint32_t>> expected_commands = {
      {0x03, 0}, {0x0E, 0}, {0x0A, 0}, {0x0A, 1}, {0x0E, 1}};
  ASSERT_EQ(usb.commands().size(), expected_commands.size());
  for (size_t i = 0; i < expected_commands.size(); ++i) {
    EXPECT_EQ(usb.commands()[i].opcode, expected_commands[i].first) << i;
    EXPECT_EQ(usb.commands()[i].param1, expected_commands[i].second) << i;
  }
  EXPECT_EQ(std::count(sleeps.begin(), sleeps.end(), 300 * kMs), 1);
  EXPECT_EQ(usb.claims(), 1);
  EXPECT_EQ(reader.transfers_in_flight(), 4);
  EXPECT_EQ(reader.firmware_version(), "adapter 1.27.2.90, motion module 1.2.3.4");

  const core::TimeNs activation_ns = clock.NowNs();
  // Stale data buffered before activation: dropped.
  usb.Push({Packet({{1, 0, 5, {0, 0, 0}}}, {}), activation_ns + 10 * kMs});

  // The device timeline, in true (unwrapped) ticks.
  const int64_t start = (int64_t{1} << 32) - 64'000'000;  // 2 s before the first wrap
  const core::TimeNs host0 = activation_ns + 100 * kMs - TicksToNs(start);
  struct Sample {
    uint8_t source;
    int64_t ticks;
    int64_t k;  // index within its source
  };
  std::vector<Sample> timeline;
  const int64_t duration = 300LL * 32'000'000;
  for (int64_t k = 0; k * 128'000 < duration; ++k)
    timeline.push_back({1, start + 1000 + k * 128'000, k});
  for (int64_t k = 0; k * 160'000 < duration; ++k)
    timeline.push_back({2, start + 2000 + k * 160'000, k});
  for (int64_t k = 0; k * 1'066'667 < duration; ++k)
    timeline.push_back({4, start + 3000 + k * 1'066'667, k});
  std::sort(timeline.begin(), timeline.end(),
            [](const Sample& a, const Sample& b) { return a.ticks < b.ticks; });
  auto accel_raw = [](int64_t k) {
    const int v = static_cast<int>(k % 4096) - 2048;  // every 12-bit value
    return std::array<int16_t, 3>{static_cast<int16_t>(v * 16 + (k & 0xf)),
                                  static_cast<int16_t>((-v - 1) * 16),
                                  static_cast<int16_t>(1000 * 16)};
  };
  auto gyro_raw = [](int64_t k) {
    return std::array<int16_t, 3>{static_cast<int16_t>((k * 7919) & 0xffff),
                                  static_cast<int16_t>(-(k % 30000)), 3};
  };
  constexpr int64_t kFirstFrame = 4000;  // the 12-bit frame counter wraps soon

  // Pack into packets of <= 4 IMU entries, events riding along.
  struct Built {
    std::vector<ImuIn> imu;
    std::vector<EventIn> events;
    std::vector<Sample> samples;
    int64_t newest = 0;
  };
  std::vector<Built> packets(1);
  for (const Sample& s : timeline) {
    Built& p = packets.back();
    if (s.source == 4) {
      p.events.push_back({4, static_cast<uint16_t>((kFirstFrame + s.k) & 0xfff),
                          static_cast<uint32_t>(s.ticks & 0xffffffff)});
    } else {
      p.imu.push_back({s.source, static_cast<uint16_t>(s.k & 0xfff),
                       static_cast<uint32_t>(s.ticks & 0xffffffff),
                       s.source == 1 ? accel_raw(s.k) : gyro_raw(s.k)});
    }
    p.samples.push_back(s);
    p.newest = s.ticks;
    if (p.imu.size() == 4 || p.events.size() == 8) packets.emplace_back();
  }
  if (packets.back().samples.empty()) packets.pop_back();

  constexpr size_t kLost = 100, kErrorTransferFirst = 199, kBad = 200, kMalformed = 300,
                   kInvalidEntry = 400;
  std::vector<std::vector<bool>> lost(packets.size());
  for (size_t i = 0; i < packets.size(); ++i) lost[i].assign(packets[i].samples.size(), false);
  for (size_t i : {kLost, kBad, kMalformed}) lost[i].assign(lost[i].size(), true);
  // Entry 0 of packet kInvalidEntry (an IMU entry) loses its valid bit.
  ASSERT_FALSE(packets[kInvalidEntry].imu.empty());
  packets[kInvalidEntry].imu[0].valid = false;
  for (size_t j = 0; j < packets[kInvalidEntry].samples.size(); ++j) {
    if (packets[kInvalidEntry].samples[j].source != 4) {
      lost[kInvalidEntry][j] = true;
      break;
    }
  }

  for (size_t i = 0; i < packets.size(); ++i) {
    const Built& p = packets[i];
    if (i == kLost) continue;
    if (i == kErrorTransferFirst) {
      // Three packets in one transfer; the middle one has ts_fifo_overflow and crc_error set.
      std::vector<uint8_t> payload = Packet(p.imu, p.events);
      const auto bad = Packet(packets[kBad].imu, packets[kBad].events, (1 << 2) | (1 << 5));
      const auto next = Packet(packets[kBad + 1].imu, packets[kBad + 1].events);
      payload.insert(payload.end(), bad.begin(), bad.end());
      payload.insert(payload.end(), next.begin(), next.end());
      usb.Push({payload, host0 + TicksToNs(packets[kBad + 1].newest)});
      i = kBad + 1;
      continue;
    }
    const int imu_count = i == kMalformed ? 5 : -1;
    usb.Push({Packet(p.imu, p.events, 0, imu_count), host0 + TicksToNs(p.newest)});
  }
  while (usb.script_left() > 0) reader.RunOnce();

  // Expected deliveries, in order, per stream.
  std::vector<Sample> want_accel, want_gyro, want_events;
  for (size_t i = 0; i < packets.size(); ++i) {
    for (size_t j = 0; j < packets[i].samples.size(); ++j) {
      if (lost[i][j]) continue;
      const Sample& s = packets[i].samples[j];
      (s.source == 1 ? want_accel : s.source == 2 ? want_gyro : want_events).push_back(s);
    }
  }
  const MotionModuleStats stats = reader.stats();
  ASSERT_EQ(sink.accel.size(), want_accel.size());
  ASSERT_EQ(sink.gyro.size(), want_gyro.size());
  ASSERT_EQ(sink.events.size(), want_events.size());
  for (size_t i = 0; i < want_accel.size(); ++i) {
    const Sample& s = want_accel[i];
    ASSERT_EQ(sink.accel[i].t_ns, host0 + TicksToNs(s.ticks)) << "accel " << s.k;
    const int v = static_cast<int>(s.k % 4096) - 2048;
    ASSERT_EQ(sink.accel[i].accel_mps2,
              Eigen::Vector3d(v * kAccelLsb, (-v - 1) * kAccelLsb, 1000 * kAccelLsb));
  }
  for (size_t i = 0; i < want_gyro.size(); ++i) {
    const Sample& s = want_gyro[i];
    ASSERT_EQ(sink.gyro[i].t_ns, host0 + TicksToNs(s.ticks)) << "gyro " << s.k;
    const auto raw = gyro_raw(s.k);
    ASSERT_EQ(sink.gyro[i].gyro_radps,
              Eigen::Vector3d(raw[0] * kGyroLsb, raw[1] * kGyroLsb, raw[2] * kGyroLsb));
  }
  for (size_t i = 0; i < want_events.size(); ++i) {
    const Sample& s = want_events[i];
    ASSERT_EQ(sink.events[i].device_ns, TicksToNs(s.ticks));
    ASSERT_EQ(sink.events[i].t_ns, host0 + TicksToNs(s.ticks));
    ASSERT_EQ(sink.events[i].frame_number, static_cast<uint64_t>(kFirstFrame + s.k));
    ASSERT_EQ(sink.events[i].source, TimestampEvent::Source::kFisheyeCamera);
  }
  // The stream spans three 32-bit wraps; the last sample is still exact (checked above).
  EXPECT_GT(want_accel.back().ticks - start, 2 * (int64_t{1} << 32));

  int64_t lost_accel = 0, lost_gyro = 0;
  for (size_t i = 0; i < packets.size(); ++i) {
    for (size_t j = 0; j < packets[i].samples.size(); ++j) {
      if (!lost[i][j]) continue;
      lost_accel += packets[i].samples[j].source == 1;
      lost_gyro += packets[i].samples[j].source == 2;
    }
  }
  EXPECT_EQ(stats.accel_missed, static_cast<uint64_t>(lost_accel));
  EXPECT_EQ(stats.gyro_missed, static_cast<uint64_t>(lost_gyro));
  EXPECT_EQ(stats.stale_packets, 1u);
  EXPECT_EQ(stats.bad_packets, 1u);
  EXPECT_EQ(stats.error_bits[2], 1u);
  EXPECT_EQ(stats.error_bits[5], 1u);
  EXPECT_EQ(stats.error_bits[0], 0u);
  EXPECT_EQ(stats.malformed_packets, 1u);
  EXPECT_EQ(stats.invalid_entries, 1u);
  EXPECT_EQ(stats.packets, packets.size() - 3);  // lost, bad, malformed
  EXPECT_EQ(stats.clock_resets, 0u);
  EXPECT_EQ(stats.out_of_order, 0u);
  const std::vector<StreamStatus> status = reader.Status();
  EXPECT_EQ(status[0].name, "accel");
  EXPECT_EQ(status[0].counters.frames, want_accel.size());
  EXPECT_EQ(status[0].counters.drops, static_cast<uint64_t>(lost_accel));
  EXPECT_EQ(status[0].counters.errors, 2u);  // the bad and the malformed packet
  EXPECT_EQ(status[1].counters.frames, want_gyro.size());

  reader.Shutdown();
  EXPECT_EQ(usb.submitted(), 0);
  EXPECT_EQ(usb.cancels(), 4);
  EXPECT_EQ(usb.releases(), 1);
  EXPECT_EQ(usb.closes(), 1);
  const auto commands = usb.commands();
  EXPECT_EQ(commands[commands.size() - 2].opcode, 0x0Eu);  // MM_ACTIVATE(0)
  EXPECT_EQ(commands[commands.size() - 2].param1, 0u);
  EXPECT_EQ(commands.back().opcode, 0x0Au);  // MMPWR(0)
  EXPECT_EQ(reader.Status()[0].health, StreamHealth::kStopped);
}

TEST(MotionModuleReaderTest, CreateRejectsInvalidOptionsWithTheField) {
  core::ManualClock clock;
  FakeUsb usb(&clock);
  MotionModuleEnvironment env{&usb, &clock, [&](core::TimeNs d) { clock.AdvanceNs(d); }};
  RecordingSink sink;
  MotionModuleOptions options;
  options.num_transfers = 0;
  const core::Expected<std::unique_ptr<MotionModuleReader>> reader =
      MotionModuleReader::Create(options, env, &sink);
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().message(),
            "motion module: field 'num_transfers': expected in [1, 16], got 0");
}

TEST(MotionModuleReaderTest, UnplugMidStreamThenReplugResumes) {
  core::ManualClock clock(10 * core::kNsPerSecond);
  FakeUsb usb(&clock);
  usb.Plug(Zr300Id());
  MotionModuleEnvironment env{&usb, &clock, [&](core::TimeNs d) { clock.AdvanceNs(d); }};
  MotionModuleOptions options;
  options.discard_after_activation_ns = 0;
  RecordingSink sink;
  core::Expected<std::unique_ptr<MotionModuleReader>> created =
      MotionModuleReader::Create(options, env, &sink);
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  MotionModuleReader& reader = **created;
  reader.RunOnce();
  ASSERT_TRUE(reader.streaming());

  const core::TimeNs host0 = clock.NowNs() + 50 * kMs;
  for (uint32_t k = 0; k < 10; ++k) {
    const uint32_t ticks = 100'000 + k * 160'000;
    usb.Push({Packet({{2, static_cast<uint16_t>(k), ticks, {100, 0, 0}}}, {}),
              host0 + TicksToNs(ticks)});
  }
  usb.PushUnplug();
  while (usb.script_left() > 0) reader.RunOnce();
  reader.RunOnce();  // notices that nothing is in flight any more and lets go
  EXPECT_FALSE(reader.streaming());
  EXPECT_EQ(sink.gyro.size(), 10u);
  MotionModuleStats stats = reader.stats();
  EXPECT_EQ(stats.unplugs, 1u);
  EXPECT_EQ(usb.closes(), 1);
  EXPECT_EQ(usb.releases(), 0);  // the device is gone: nothing to release, no commands sent
  EXPECT_EQ(usb.commands().size(), 5u);
  EXPECT_EQ(reader.Status()[1].health, StreamHealth::kLost);
  EXPECT_EQ(reader.Status()[1].last_error,
            "motion module: device disconnected (LIBUSB_TRANSFER_NO_DEVICE)");

  // Not back yet: one failed attempt per interval, not a busy loop.
  EXPECT_EQ(reader.RunOnce(), options.reconnect_interval_ns);
  clock.AdvanceNs(options.reconnect_interval_ns);
  reader.RunOnce();
  EXPECT_EQ(reader.stats().connect_failures, 1u);
  EXPECT_EQ(reader.Status()[1].last_error, "motion module: no USB device 8086:0ad0");

  usb.Plug(Zr300Id());
  clock.AdvanceNs(options.reconnect_interval_ns);
  reader.RunOnce();
  ASSERT_TRUE(reader.streaming());
  EXPECT_EQ(usb.opens(), 2);
  EXPECT_EQ(usb.commands().size(), 10u);  // the full start sequence again
  // The module restarted: its clock and counters begin again from small values.
  const core::TimeNs host1 = clock.NowNs() + 50 * kMs;
  for (uint32_t k = 0; k < 3; ++k) {
    const uint32_t ticks = 5'000 + k * 160'000;
    usb.Push({Packet({{2, static_cast<uint16_t>(k), ticks, {100, 0, 0}}}, {}),
              host1 + TicksToNs(ticks)});
  }
  while (usb.script_left() > 0) reader.RunOnce();
  ASSERT_EQ(sink.gyro.size(), 13u);
  EXPECT_EQ(sink.gyro[10].t_ns, host1 + TicksToNs(5'000));
  EXPECT_EQ(sink.gyro[12].t_ns, host1 + TicksToNs(5'000 + 2 * 160'000));
  stats = reader.stats();
  EXPECT_EQ(stats.reconnects, 1u);
  EXPECT_EQ(stats.gyro_gaps, 0u);  // the restart of the counter is no gap
  EXPECT_EQ(reader.Status()[1].counters.reconnects, 1u);
}

TEST(Zr300ImuSourceTest, EventThreadDeliversAndShutdownJoinsCleanly) {
  core::ManualClock clock;
  FakeUsb usb(&clock);
  usb.Plug(Zr300Id());
  MotionModuleOptions options;
  options.discard_after_activation_ns = 0;
  options.event_timeout_ms = 1;
  const core::TimeNs host0 = 10 * core::kNsPerSecond;
  for (uint32_t k = 0; k < 20; ++k) {
    const uint32_t ticks = 1'000 + k * 128'000;
    usb.Push({Packet({{1, static_cast<uint16_t>(k), ticks, {160, 0, 0}}}, {}),
              host0 + TicksToNs(ticks)});
  }
  Zr300ImuSource source(
      options, MotionModuleEnvironment{&usb, &clock, [&](core::TimeNs d) { clock.AdvanceNs(d); }});
  RecordingSink sink;
  ASSERT_TRUE(source.Start(&sink).ok());
  for (int i = 0; i < 5000 && sink.imu_count() < 20; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  source.Stop();  // returns only after the event thread has joined
  EXPECT_EQ(sink.imu_count(), 20u);
  EXPECT_EQ(usb.submitted(), 0);  // every transfer cancelled and reported back
  EXPECT_EQ(usb.cancels(), 4);
  EXPECT_EQ(usb.releases(), 1);
  EXPECT_EQ(usb.closes(), 1);
  const auto commands = usb.commands();
  ASSERT_GE(commands.size(), 7u);
  EXPECT_EQ(commands[commands.size() - 2].opcode, 0x0Eu);
  EXPECT_EQ(commands.back().opcode, 0x0Au);
  EXPECT_EQ(commands.back().param1, 0u);
  EXPECT_EQ(source.Status()[0].health, StreamHealth::kStopped);
  EXPECT_EQ(source.Status()[0].counters.frames, 20u);
  source.Stop();  // idempotent
}

TEST(Zr300ImuSourceTest, StopWhileWaitingForTheDeviceIsPrompt) {
  core::ManualClock clock;
  FakeUsb usb(&clock);  // nothing plugged in
  Zr300ImuSource source(
      MotionModuleOptions{},
      MotionModuleEnvironment{&usb, &clock, [&](core::TimeNs d) { clock.AdvanceNs(d); }});
  RecordingSink sink;
  ASSERT_TRUE(source.Start(&sink).ok());
  for (int i = 0; i < 1000 && source.Status()[0].health != StreamHealth::kLost; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(source.Status()[0].health, StreamHealth::kLost);
  source.Stop();  // wakes the 500 ms reconnect wait
  EXPECT_EQ(usb.opens(), 0);
}

}  // namespace
}  // namespace longmap::drivers::usb_imu

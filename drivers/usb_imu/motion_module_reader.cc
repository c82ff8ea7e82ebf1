#include "drivers/usb_imu/motion_module_reader.h"

#include <algorithm>
#include <cstdio>

#include "shared/core/check.h"
#include "shared/core/log.h"

namespace longmap::drivers::usb_imu {
namespace {

std::string UsbIds(uint16_t vendor, uint16_t product) {
  char s[16];
  std::snprintf(s, sizeof(s), "%04x:%04x", vendor, product);
  return s;
}

TimestampEvent::Source EventSource(uint8_t raw) {
  switch (static_cast<MotionSource>(raw)) {
    case MotionSource::kDepthCamera:
      return TimestampEvent::Source::kDepthCamera;
    case MotionSource::kFisheyeCamera:
      return TimestampEvent::Source::kFisheyeCamera;
    case MotionSource::kGpio0:
      return TimestampEvent::Source::kGpio0;
    case MotionSource::kGpio1:
      return TimestampEvent::Source::kGpio1;
    default:
      return TimestampEvent::Source::kGpio2;
  }
}

constexpr uint8_t kAccel = static_cast<uint8_t>(MotionSource::kAccel);
constexpr uint8_t kGyro = static_cast<uint8_t>(MotionSource::kGyro);
constexpr uint8_t kFirstEventSource = static_cast<uint8_t>(MotionSource::kDepthCamera);

}  // namespace

core::Status MotionModuleOptions::Validate() const {
  auto bad = [](const std::string& field, const std::string& expected, int64_t got) {
    return core::InvalidArgument("motion module: field '" + field + "': expected " + expected +
                                 ", got " + std::to_string(got));
  };
  if (interface_number < 0) return bad("interface_number", ">= 0", interface_number);
  if ((imu_endpoint & 0x80) == 0)
    return bad("imu_endpoint", "an IN endpoint (0x80 set)", imu_endpoint);
  if (num_transfers < 1 || num_transfers > 16)
    return bad("num_transfers", "in [1, 16]", num_transfers);
  if (transfer_bytes < kMotionPacketBytes) {
    return bad("transfer_bytes", ">= 104 (one packet)", transfer_bytes);
  }
  if (event_timeout_ms < 1) return bad("event_timeout_ms", ">= 1", event_timeout_ms);
  if (power_settle_ns < 0) return bad("power_settle_ns", ">= 0", power_settle_ns);
  if (discard_after_activation_ns < 0) {
    return bad("discard_after_activation_ns", ">= 0", discard_after_activation_ns);
  }
  if (reconnect_interval_ns <= 0) return bad("reconnect_interval_ns", "> 0", reconnect_interval_ns);
  if (cancel_timeout_ns <= 0) return bad("cancel_timeout_ns", "> 0", cancel_timeout_ns);
  if (max_consecutive_transfer_errors < 1) {
    return bad("max_consecutive_transfer_errors", ">= 1", max_consecutive_transfer_errors);
  }
  if (stall_timeout_ns <= 0) return bad("stall_timeout_ns", "> 0", stall_timeout_ns);
  return clock.Validate();
}

core::Expected<std::unique_ptr<MotionModuleReader>> MotionModuleReader::Create(
    MotionModuleOptions options, MotionModuleEnvironment environment, SensorSink* sink) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  LONGMAP_ASSIGN_OR_RETURN(ClockMapper clock, ClockMapper::Create(options.clock));
  return std::unique_ptr<MotionModuleReader>(new MotionModuleReader(
      std::move(options), std::move(environment), sink, std::move(clock)));
}

MotionModuleReader::MotionModuleReader(MotionModuleOptions options,
                                       MotionModuleEnvironment environment, SensorSink* sink,
                                       ClockMapper clock)
    : options_(std::move(options)),
      env_(std::move(environment)),
      sink_(sink),
      ticks_(kNumMotionSources, WrapUnwrapper(32)),
      counters_(kNumMotionSources, WrapUnwrapper(12)),
      clock_(std::move(clock)) {
  LONGMAP_CHECK(env_.usb != nullptr && env_.clock != nullptr && sink_ != nullptr,
                "MotionModuleReader needs a USB backend, a clock and a sink");
}

MotionModuleReader::~MotionModuleReader() { Shutdown(); }

void MotionModuleReader::SetState(State state) {
  state_ = state;
  std::lock_guard<std::mutex> lock(mutex_);
  public_state_ = state;
}

void MotionModuleReader::NoteProblem() {
  had_problem_ = true;
  last_problem_ns_ = env_.clock->NowNs();
}

core::Status MotionModuleReader::Command(Zr300Opcode opcode, uint32_t param1) {
  auto reply =
      SendHwMonitorCommand(*handle_, options_.hw_monitor, env_.sleep, opcode, {param1, 0, 0, 0});
  return reply.ok() ? core::Status::Ok() : reply.status();
}

core::TimeNs MotionModuleReader::RunOnce() {
  if (state_ != State::kStreaming) {
    const core::TimeNs now_ns = env_.clock->NowNs();
    if (now_ns < next_attempt_ns_) return next_attempt_ns_ - now_ns;
    const core::Status status = Connect();
    if (status.ok()) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (ever_connected_) ++stats_.reconnects;
        last_accel_ns_ = last_gyro_ns_ = env_.clock->NowNs();
      }
      ever_connected_ = true;
      SetState(State::kStreaming);
      return 0;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.connect_failures;
      if (status.message() != last_error_) LONGMAP_LOG_WARN("{}", status.message());
      last_error_ = status.message();
    }
    SetState(State::kLost);
    next_attempt_ns_ = now_ns + options_.reconnect_interval_ns;
    return options_.reconnect_interval_ns;
  }

  env_.usb->HandleEvents(options_.event_timeout_ms);
  if (device_gone_) {
    // libusb completes every pending transfer after an unplug; until then nothing may be freed.
    if (in_flight_ > 0) {
      CancelAll();
      return 0;
    }
    Release(/*device_alive=*/false);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.unplugs;
    }
    SetState(State::kLost);
    next_attempt_ns_ = env_.clock->NowNs() + options_.reconnect_interval_ns;
  }
  return 0;
}

core::Status MotionModuleReader::Connect() {
  const std::string ids = UsbIds(options_.vendor_id, options_.product_id);
  std::vector<UsbDeviceId> found = env_.usb->ListDevices(options_.vendor_id, options_.product_id);
  auto it = std::find_if(found.begin(), found.end(), [&](const UsbDeviceId& id) {
    return options_.port_path.empty() || id.port_path == options_.port_path;
  });
  if (it == found.end()) {
    return core::NotFound("motion module: no USB device " + ids +
                          (options_.port_path.empty() ? "" : " at port " + options_.port_path));
  }
  const std::string where = "motion module " + ids + " at port " + it->port_path;
  int r = env_.usb->Open(*it, &handle_);
  if (r != LIBUSB_SUCCESS) {
    handle_.reset();
    return core::IoError(where + ": open: " + libusb_error_name(r) +
                         (r == LIBUSB_ERROR_ACCESS
                              ? " (no permission: install config/udev/99-longmap-zr300.rules and "
                                "re-plug the camera)"
                              : ""));
  }
  r = handle_->SetAutoDetachKernelDriver(true);
  if (r != LIBUSB_SUCCESS && r != LIBUSB_ERROR_NOT_SUPPORTED) {
    LONGMAP_LOG_WARN("{}: auto-detach: {}", where, libusb_error_name(r));
  }
  r = handle_->ClaimInterface(options_.interface_number);
  if (r != LIBUSB_SUCCESS) {
    handle_.reset();
    return core::IoError(
        where + ": claim interface " + std::to_string(options_.interface_number) + ": " +
        libusb_error_name(r) +
        (r == LIBUSB_ERROR_BUSY ? " (another process, e.g. librealsense, owns it)" : ""));
  }
  auto fail = [&](const core::Status& status) {
    handle_->ReleaseInterface(options_.interface_number);
    handle_.reset();
    return status.WithContext(where);
  };
  auto version = SendHwMonitorCommand(*handle_, options_.hw_monitor, env_.sleep,
                                      Zr300Opcode::kGetVersion, {0, 0, 0, 0});
  if (version.ok() && version->size() >= 8) {
    const auto& v = *version;
    char text[64];
    std::snprintf(text, sizeof(text), "adapter %u.%u.%u.%u, motion module %u.%u.%u.%u", v[3], v[2],
                  v[1], v[0], v[7], v[6], v[5], v[4]);
    std::lock_guard<std::mutex> lock(mutex_);
    firmware_version_ = text;
  }
  // The order LRS found to work: stop, power-cycle, let the module settle, start.
  core::Status status = Command(Zr300Opcode::kMotionModuleActivate, 0);
  if (status.ok()) status = Command(Zr300Opcode::kMotionModulePower, 0);
  if (status.ok()) status = Command(Zr300Opcode::kMotionModulePower, 1);
  if (status.ok()) {
    if (env_.sleep) env_.sleep(options_.power_settle_ns);
    status = Command(Zr300Opcode::kMotionModuleActivate, 1);
  }
  if (!status.ok()) return fail(status);

  ResetStreams();
  device_gone_ = false;
  consecutive_errors_ = 0;
  activation_ns_ = env_.clock->NowNs();
  slots_.clear();
  slots_.resize(options_.num_transfers);
  for (int i = 0; i < options_.num_transfers; ++i) {
    slots_[i].transfer =
        handle_->NewInterruptTransfer(options_.imu_endpoint, options_.transfer_bytes,
                                      [this, i](libusb_transfer_status s, const uint8_t* data,
                                                int length) { OnTransfer(i, s, data, length); });
    r = slots_[i].transfer->Submit();
    if (r != LIBUSB_SUCCESS) {
      CancelAll();
      // Nothing is in flight unless an earlier submit succeeded; those complete as cancelled.
      for (int round = 0; in_flight_ > 0 && round < 100; ++round) {
        env_.usb->HandleEvents(options_.event_timeout_ms);
      }
      if (in_flight_ > 0) {
        for (Slot& s : slots_) (void)s.transfer.release();  // still owned by libusb: leak
        in_flight_ = 0;
      }
      slots_.clear();
      return fail(core::IoError(std::string("submit interrupt transfer: ") + libusb_error_name(r)));
    }
    slots_[i].in_flight = true;
    ++in_flight_;
  }
  LONGMAP_LOG_INFO("{}: streaming ({})", where, firmware_version());
  return core::Status::Ok();
}

void MotionModuleReader::ResetStreams() {
  for (auto& u : ticks_) u.Reset();
  for (auto& u : counters_) u.Reset();
  last_ticks_.fill(0);
  have_device_time_ = false;
  latest_ticks_ = 0;
  clock_.Reset();
}

void MotionModuleReader::OnTransfer(int slot, libusb_transfer_status status, const uint8_t* data,
                                    int length) {
  // The arrival time is the one fact about host time a transfer carries: take it first.
  const core::TimeNs host_ns = env_.clock->NowNs();
  slots_[slot].in_flight = false;
  --in_flight_;
  switch (status) {
    case LIBUSB_TRANSFER_COMPLETED:
      consecutive_errors_ = 0;
      ParseTransfer(host_ns, data, length);
      Resubmit(slot);
      break;
    case LIBUSB_TRANSFER_TIMED_OUT:
      Resubmit(slot);
      break;
    case LIBUSB_TRANSFER_CANCELLED:
      break;
    case LIBUSB_TRANSFER_NO_DEVICE:
      MarkGone("device disconnected (LIBUSB_TRANSFER_NO_DEVICE)");
      break;
    default: {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ++stats_.transfer_errors;
        NoteProblem();
      }
      if (++consecutive_errors_ >= options_.max_consecutive_transfer_errors) {
        MarkGone(std::to_string(consecutive_errors_) + " consecutive transfer errors (status " +
                 std::to_string(status) + ")");
      } else {
        Resubmit(slot);
      }
    }
  }
}

void MotionModuleReader::Resubmit(int slot) {
  if (stopping_ || device_gone_) return;
  const int r = slots_[slot].transfer->Submit();
  if (r == LIBUSB_SUCCESS) {
    slots_[slot].in_flight = true;
    ++in_flight_;
    return;
  }
  if (r == LIBUSB_ERROR_NO_DEVICE) {
    MarkGone("resubmit: LIBUSB_ERROR_NO_DEVICE");
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.transfer_errors;
    NoteProblem();
  }
  if (in_flight_ == 0) MarkGone(std::string("resubmit: ") + libusb_error_name(r));
}

void MotionModuleReader::MarkGone(const std::string& why) {
  if (device_gone_) return;
  device_gone_ = true;
  std::lock_guard<std::mutex> lock(mutex_);
  last_error_ = "motion module: " + why;
  LONGMAP_LOG_WARN("{}; reconnecting", last_error_);
}

void MotionModuleReader::CancelAll() {
  for (Slot& s : slots_) {
    // LIBUSB_ERROR_NOT_FOUND: already completing; its callback still comes.
    if (s.in_flight) s.transfer->Cancel();
  }
}

void MotionModuleReader::ParseTransfer(core::TimeNs host_ns, const uint8_t* data, int length) {
  struct Pending {
    uint8_t source;
    core::TimeNs device_ns;
    uint64_t frame_number;
    Eigen::Vector3d value;
  };
  std::vector<Pending> pending;
  std::vector<ImuMeasurement> measurements;
  std::vector<TimestampEvent> events;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.transfers;
    const int packets = length / kMotionPacketBytes;
    if (host_ns - activation_ns_ < options_.discard_after_activation_ns) {
      stats_.stale_packets += packets;
      return;
    }
    if (length % kMotionPacketBytes != 0) ++stats_.partial_transfers;

    // Unwraps a source's ticks; false (and counted) if its time did not move forward.
    auto unwrap_ticks = [this](uint8_t source, uint32_t raw, int64_t* ticks) {
      WrapUnwrapper& u = ticks_[source];
      const bool had = u.initialized();
      if (!had && have_device_time_) u.Seed(latest_ticks_);
      const int64_t t = u.Unwrap(raw);
      if (had && t <= last_ticks_[source]) {
        ++stats_.out_of_order;
        return false;
      }
      last_ticks_[source] = t;
      latest_ticks_ = have_device_time_ ? std::max(latest_ticks_, t) : t;
      have_device_time_ = true;
      *ticks = t;
      return true;
    };

    for (int p = 0; p < packets; ++p) {
      auto parsed = ParseMotionPacket(data + p * kMotionPacketBytes);
      if (!parsed.ok()) {
        ++stats_.malformed_packets;
        NoteProblem();
        continue;
      }
      const MotionPacket& packet = *parsed;
      if (packet.error_state != 0) {
        // Only this packet is suspect; the others of the transfer are kept.
        ++stats_.bad_packets;
        for (int b = 0; b < kNumErrorBits; ++b) {
          if (packet.error_state & (1u << b)) ++stats_.error_bits[b];
        }
        NoteProblem();
        continue;
      }
      ++stats_.packets;
      for (int i = 0; i < packet.imu_count; ++i) {
        const ImuEntry& e = packet.imu[i];
        if (!e.valid || (e.source != kAccel && e.source != kGyro)) {
          ++stats_.invalid_entries;
          continue;
        }
        int64_t ticks = 0;
        if (!unwrap_ticks(e.source, e.ticks, &ticks)) continue;
        WrapUnwrapper& counter = counters_[e.source];
        const bool had = counter.initialized();
        const int64_t previous = counter.last();
        const int64_t count = counter.Unwrap(e.counter);
        if (had && count > previous + 1) {
          const bool accel = e.source == kAccel;
          ++(accel ? stats_.accel_gaps : stats_.gyro_gaps);
          (accel ? stats_.accel_missed : stats_.gyro_missed) +=
              static_cast<uint64_t>(count - previous - 1);
          NoteProblem();
        }
        pending.push_back({e.source, TicksToNs(ticks), 0,
                           e.source == kAccel ? AccelToMps2(e.raw) : GyroToRadps(e.raw)});
      }
      for (int i = 0; i < packet.event_count; ++i) {
        const EventEntry& e = packet.events[i];
        if (e.source < kFirstEventSource) {
          ++stats_.invalid_entries;
          continue;
        }
        int64_t ticks = 0;
        if (!unwrap_ticks(e.source, e.ticks, &ticks)) continue;
        const int64_t frame = counters_[e.source].Unwrap(e.frame_number);
        pending.push_back(
            {e.source, TicksToNs(ticks), static_cast<uint64_t>(frame), Eigen::Vector3d::Zero()});
      }
    }
    if (pending.empty()) return;

    // The newest sample left the device last, just before the transfer: the tightest bound.
    core::TimeNs newest_ns = pending.front().device_ns;
    for (const Pending& q : pending) newest_ns = std::max(newest_ns, q.device_ns);
    if (clock_.AddObservation(newest_ns, host_ns)) ++stats_.clock_resets;

    for (const Pending& q : pending) {
      const core::TimeNs t_ns = clock_.ToHost(q.device_ns);
      if (q.source == kAccel || q.source == kGyro) {
        ImuMeasurement m;
        m.t_ns = t_ns;
        if (q.source == kAccel) {
          m.has_accel = true;
          m.accel_mps2 = q.value;
          ++stats_.accel_samples;
          last_accel_ns_ = host_ns;
        } else {
          m.has_gyro = true;
          m.gyro_radps = q.value;
          ++stats_.gyro_samples;
          last_gyro_ns_ = host_ns;
        }
        measurements.push_back(m);
      } else {
        TimestampEvent event;
        event.source = EventSource(q.source);
        event.frame_number = q.frame_number;
        event.device_ns = q.device_ns;
        event.t_ns = t_ns;
        events.push_back(event);
        ++stats_.events;
      }
    }
  }
  // Outside the lock: a sink that asks for Status() must not deadlock.
  for (const ImuMeasurement& m : measurements) sink_->OnImu(m);
  for (const TimestampEvent& e : events) sink_->OnTimestampEvent(e);
}

void MotionModuleReader::Release(bool device_alive) {
  slots_.clear();  // none in flight: the callers made sure
  in_flight_ = 0;
  if (handle_ != nullptr && device_alive) {
    const core::Status off = Command(Zr300Opcode::kMotionModuleActivate, 0);
    const core::Status power = off.ok() ? Command(Zr300Opcode::kMotionModulePower, 0) : off;
    if (!power.ok()) LONGMAP_LOG_WARN("motion module: stopping: {}", power.message());
    handle_->ReleaseInterface(options_.interface_number);
  }
  // After an unplug the handle is dead for good, "even if the device comes back" (libusb).
  handle_.reset();
  device_gone_ = false;
}

void MotionModuleReader::Shutdown() {
  if (state_ != State::kStreaming) {
    SetState(State::kClosed);
    next_attempt_ns_ = 0;
    return;
  }
  stopping_ = true;
  CancelAll();
  const int64_t rounds =
      options_.cancel_timeout_ns / (int64_t{options_.event_timeout_ms} * core::kNsPerMillisecond) +
      1;
  for (int64_t i = 0; in_flight_ > 0 && i < rounds; ++i) {
    env_.usb->HandleEvents(options_.event_timeout_ms);
  }
  if (in_flight_ > 0) {
    // Freeing a transfer libusb still owns corrupts its state: leak them and the handle instead.
    LONGMAP_LOG_ERROR("motion module: {} transfers not cancelled after {} ms; leaking them",
                      in_flight_, options_.cancel_timeout_ns / core::kNsPerMillisecond);
    for (Slot& s : slots_) (void)s.transfer.release();
    (void)handle_.release();
    slots_.clear();
    in_flight_ = 0;
  } else {
    Release(/*device_alive=*/!device_gone_);
  }
  stopping_ = false;
  device_gone_ = false;
  SetState(State::kClosed);
  next_attempt_ns_ = 0;
}

MotionModuleStats MotionModuleReader::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

std::string MotionModuleReader::firmware_version() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return firmware_version_;
}

std::vector<StreamStatus> MotionModuleReader::Status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  const core::TimeNs now_ns = env_.clock->NowNs();
  std::vector<StreamStatus> out;
  for (const bool accel : {true, false}) {
    StreamStatus s;
    s.name = accel ? "accel" : "gyro";
    s.last_error = last_error_;
    switch (public_state_) {
      case State::kClosed:
        s.health = StreamHealth::kStopped;
        break;
      case State::kLost:
        s.health = StreamHealth::kLost;
        break;
      case State::kStreaming: {
        const core::TimeNs last_ns = accel ? last_accel_ns_ : last_gyro_ns_;
        const bool recent = had_problem_ && now_ns - last_problem_ns_ < options_.degraded_hold_ns;
        s.health = recent || now_ns - last_ns > options_.stall_timeout_ns
                       ? StreamHealth::kDegraded
                       : StreamHealth::kStreaming;
      }
    }
    s.counters.frames = accel ? stats_.accel_samples : stats_.gyro_samples;
    s.counters.drops = accel ? stats_.accel_missed : stats_.gyro_missed;
    s.counters.sequence_gaps = accel ? stats_.accel_gaps : stats_.gyro_gaps;
    // Packet-level failures hit both streams alike.
    s.counters.errors = stats_.bad_packets + stats_.malformed_packets + stats_.transfer_errors;
    s.counters.reconnects = stats_.reconnects;
    out.push_back(s);
  }
  return out;
}

}  // namespace longmap::drivers::usb_imu

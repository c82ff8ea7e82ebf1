#pragma once

// A fake libusb behind the UsbBackend seam, playing a ZR300 motion module. HandleEvents does one
// thing per call, as libusb's event loop would: report a cancelled transfer, or complete the
// oldest submitted transfer with the next scripted payload (setting the ManualClock to its
// arrival time first), or, after an unplug, complete every pending transfer with
// LIBUSB_TRANSFER_NO_DEVICE. Bulk commands on 0x01/0x81 are decoded and logged.
// Thread-safe, so the event thread of Zr300ImuSource can run against it; when there is nothing
// to do, HandleEvents waits (at most 2 ms of real time) until InterruptEventHandler or a new
// script entry wakes it.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <vector>

#include "drivers/usb_imu/usb_backend.h"
#include "shared/core/time.h"

namespace longmap::drivers::usb_imu::testing {

struct FakeDelivery {
  std::vector<uint8_t> payload;
  core::TimeNs arrival_ns = 0;
  libusb_transfer_status status = LIBUSB_TRANSFER_COMPLETED;
  bool unplug = false;  // instead of data: the device goes away
};

struct FakeCommand {
  uint32_t opcode = 0;
  uint32_t param1 = 0;
};

class FakeUsb final : public UsbBackend {
 public:
  explicit FakeUsb(core::ManualClock* clock) : clock_(clock) {}

  // Script and device presence.
  void Plug(const UsbDeviceId& id);
  void Push(FakeDelivery delivery);
  void PushUnplug();

  std::vector<UsbDeviceId> ListDevices(uint16_t vendor_id, uint16_t product_id) override;
  int Open(const UsbDeviceId& id, std::unique_ptr<UsbDeviceHandle>* handle) override;
  int HandleEvents(int timeout_ms) override;
  void InterruptEventHandler() override;

  // Observations (lock-protected copies).
  std::vector<FakeCommand> commands() const;
  int opens() const;
  int closes() const;
  int claims() const;
  int releases() const;
  int cancels() const;
  int submitted() const;  // transfers currently in flight
  size_t script_left() const;

  // Used by the fake handle and transfers.
  struct Transfer;
  int Submit(Transfer* t);
  int Cancel(Transfer* t);
  void Forget(Transfer* t);
  int Bulk(uint8_t endpoint, uint8_t* data, int length, int* transferred);
  void NoteClaim(bool claim);
  void NoteClose();

 private:
  core::ManualClock* clock_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool interrupted_ = false;
  bool present_ = false;
  bool unplugged_ = false;  // the open handle's device is gone
  UsbDeviceId device_;
  std::deque<FakeDelivery> script_;
  std::deque<Transfer*> in_flight_;
  std::vector<Transfer*> cancelling_;
  std::vector<FakeCommand> commands_;
  uint32_t last_opcode_ = 0;
  int opens_ = 0, closes_ = 0, claims_ = 0, releases_ = 0, cancels_ = 0;
};

}  // namespace longmap::drivers::usb_imu::testing

#include "tests/unit/drivers/fake_usb.h"

#include <algorithm>
#include <chrono>
#include <cstring>

#include "shared/core/check.h"

namespace longmap::drivers::usb_imu::testing {

struct FakeUsb::Transfer final : public UsbTransfer {
  Transfer(FakeUsb* usb, int buffer_bytes, TransferCallback callback)
      : usb(usb), buffer_bytes(buffer_bytes), callback(std::move(callback)) {}
  ~Transfer() override { usb->Forget(this); }
  int Submit() override { return usb->Submit(this); }
  int Cancel() override { return usb->Cancel(this); }
  FakeUsb* usb;
  int buffer_bytes;
  TransferCallback callback;
  bool in_flight = false;
};

namespace {

class FakeHandle final : public UsbDeviceHandle {
 public:
  explicit FakeHandle(FakeUsb* usb) : usb_(usb) {}
  ~FakeHandle() override { usb_->NoteClose(); }
  int SetAutoDetachKernelDriver(bool) override { return LIBUSB_SUCCESS; }
  int ClaimInterface(int number) override {
    if (number != 2) return LIBUSB_ERROR_NOT_FOUND;
    usb_->NoteClaim(true);
    return LIBUSB_SUCCESS;
  }
  int ReleaseInterface(int) override {
    usb_->NoteClaim(false);
    return LIBUSB_SUCCESS;
  }
  int BulkTransfer(uint8_t endpoint, uint8_t* data, int length, int* transferred,
                   unsigned) override {
    return usb_->Bulk(endpoint, data, length, transferred);
  }
  std::unique_ptr<UsbTransfer> NewInterruptTransfer(uint8_t endpoint, int buffer_bytes,
                                                    TransferCallback callback) override {
    LONGMAP_CHECK(endpoint == 0x84, "the IMU endpoint is 0x84");
    return std::make_unique<FakeUsb::Transfer>(usb_, buffer_bytes, std::move(callback));
  }

 private:
  FakeUsb* usb_;
};

uint32_t U32(const uint8_t* p) {
  return p[0] | (p[1] << 8) | (p[2] << 16) | (uint32_t{p[3]} << 24);
}

}  // namespace

void FakeUsb::Plug(const UsbDeviceId& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  device_ = id;
  present_ = true;
  unplugged_ = false;
}

void FakeUsb::Push(FakeDelivery delivery) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    script_.push_back(std::move(delivery));
  }
  wake_.notify_all();
}

void FakeUsb::PushUnplug() {
  FakeDelivery d;
  d.unplug = true;
  Push(std::move(d));
}

std::vector<UsbDeviceId> FakeUsb::ListDevices(uint16_t vendor_id, uint16_t product_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!present_ || device_.vendor_id != vendor_id || device_.product_id != product_id) return {};
  return {device_};
}

int FakeUsb::Open(const UsbDeviceId& id, std::unique_ptr<UsbDeviceHandle>* handle) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!present_ || id.port_path != device_.port_path) return LIBUSB_ERROR_NO_DEVICE;
  ++opens_;
  *handle = std::make_unique<FakeHandle>(this);
  return LIBUSB_SUCCESS;
}

int FakeUsb::HandleEvents(int timeout_ms) {
  Transfer* target = nullptr;
  libusb_transfer_status status = LIBUSB_TRANSFER_COMPLETED;
  std::vector<uint8_t> payload;
  std::vector<Transfer*> gone;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!cancelling_.empty()) {
      target = cancelling_.front();
      cancelling_.erase(cancelling_.begin());
      status = LIBUSB_TRANSFER_CANCELLED;
    } else if (unplugged_ && !in_flight_.empty()) {
      gone.assign(in_flight_.begin(), in_flight_.end());
      in_flight_.clear();
    } else if (!script_.empty() && !in_flight_.empty()) {
      FakeDelivery d = std::move(script_.front());
      script_.pop_front();
      if (d.unplug) {
        unplugged_ = true;
        present_ = false;
        gone.assign(in_flight_.begin(), in_flight_.end());
        in_flight_.clear();
      } else {
        target = in_flight_.front();
        in_flight_.pop_front();
        status = d.status;
        payload = std::move(d.payload);
        LONGMAP_CHECK(static_cast<int>(payload.size()) <= target->buffer_bytes, "payload too big");
        clock_->SetNs(d.arrival_ns);
      }
    } else {
      wake_.wait_for(lock, std::chrono::milliseconds(std::min(timeout_ms, 2)),
                     [this] { return interrupted_; });
      interrupted_ = false;
      return LIBUSB_SUCCESS;
    }
    if (target != nullptr) target->in_flight = false;
    for (Transfer* t : gone) t->in_flight = false;
  }
  // Callbacks run without the lock: they resubmit.
  if (target != nullptr) target->callback(status, payload.data(), static_cast<int>(payload.size()));
  for (Transfer* t : gone) t->callback(LIBUSB_TRANSFER_NO_DEVICE, nullptr, 0);
  return LIBUSB_SUCCESS;
}

void FakeUsb::InterruptEventHandler() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    interrupted_ = true;
  }
  wake_.notify_all();
}

int FakeUsb::Submit(Transfer* t) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (unplugged_) return LIBUSB_ERROR_NO_DEVICE;
  if (t->in_flight) return LIBUSB_ERROR_BUSY;
  t->in_flight = true;
  in_flight_.push_back(t);
  return LIBUSB_SUCCESS;
}

int FakeUsb::Cancel(Transfer* t) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = std::find(in_flight_.begin(), in_flight_.end(), t);
  if (it == in_flight_.end()) return LIBUSB_ERROR_NOT_FOUND;
  in_flight_.erase(it);
  cancelling_.push_back(t);
  ++cancels_;
  return LIBUSB_SUCCESS;
}

void FakeUsb::Forget(Transfer* t) {
  std::lock_guard<std::mutex> lock(mutex_);
  LONGMAP_CHECK(
      !t->in_flight && std::find(cancelling_.begin(), cancelling_.end(), t) == cancelling_.end(),
      "a transfer was freed while in flight");
}

int FakeUsb::Bulk(uint8_t endpoint, uint8_t* data, int length, int* transferred) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (unplugged_) return LIBUSB_ERROR_NO_DEVICE;
  if (endpoint == 0x01) {
    LONGMAP_CHECK(length >= 24 && data[2] == 0xab && data[3] == 0xcd, "bad HW monitor request");
    LONGMAP_CHECK(data[0] + (data[1] << 8) == length - 4, "bad HW monitor length");
    last_opcode_ = U32(data + 4);
    commands_.push_back({last_opcode_, U32(data + 8)});
    *transferred = length;
    return LIBUSB_SUCCESS;
  }
  LONGMAP_CHECK(endpoint == 0x81, "unexpected bulk endpoint");
  std::memset(data, 0, length);
  std::memcpy(data, &last_opcode_, 4);
  // GVD: adapter FW 1.27.2.90 at offset 0, motion module FW 1.2.3.4 at offset 4.
  const uint8_t version[8] = {90, 2, 27, 1, 4, 3, 2, 1};
  std::memcpy(data + 4, version, 8);
  *transferred = 12;
  return LIBUSB_SUCCESS;
}

void FakeUsb::NoteClaim(bool claim) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++(claim ? claims_ : releases_);
}

void FakeUsb::NoteClose() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++closes_;
}

std::vector<FakeCommand> FakeUsb::commands() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return commands_;
}
int FakeUsb::opens() const {
  std::lock_guard<std::mutex> l(mutex_);
  return opens_;
}
int FakeUsb::closes() const {
  std::lock_guard<std::mutex> l(mutex_);
  return closes_;
}
int FakeUsb::claims() const {
  std::lock_guard<std::mutex> l(mutex_);
  return claims_;
}
int FakeUsb::releases() const {
  std::lock_guard<std::mutex> l(mutex_);
  return releases_;
}
int FakeUsb::cancels() const {
  std::lock_guard<std::mutex> l(mutex_);
  return cancels_;
}
int FakeUsb::submitted() const {
  std::lock_guard<std::mutex> l(mutex_);
  return static_cast<int>(in_flight_.size() + cancelling_.size());
}
size_t FakeUsb::script_left() const {
  std::lock_guard<std::mutex> l(mutex_);
  return script_.size();
}

}  // namespace longmap::drivers::usb_imu::testing

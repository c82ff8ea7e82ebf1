#pragma once

// UsbBackend on the real libusb-1.0 (one libusb context per backend, so two readers in one
// process do not share event handling by accident).

#include <memory>

#include "drivers/usb_imu/usb_backend.h"
#include "shared/core/status.h"

namespace longmap::drivers::usb_imu {

class LibusbBackend final : public UsbBackend {
 public:
  static core::Expected<std::unique_ptr<LibusbBackend>> Create();
  ~LibusbBackend() override;

  std::vector<UsbDeviceId> ListDevices(uint16_t vendor_id, uint16_t product_id) override;
  int Open(const UsbDeviceId& id, std::unique_ptr<UsbDeviceHandle>* handle) override;
  int HandleEvents(int timeout_ms) override;
  void InterruptEventHandler() override;

 private:
  explicit LibusbBackend(libusb_context* context) : context_(context) {}
  libusb_context* context_;
};

}  // namespace longmap::drivers::usb_imu

#pragma once

// The seam between the motion-module reader and libusb-1.0. It keeps libusb's own codes
// (libusb_error, libusb_transfer_status) so the real backend is a thin pass-through and a fake
// speaks the same language; tests run the whole reader against synthesized packet streams,
// unplugs and cancellations without a device.
//
// Contract, as libusb's: transfer callbacks run inside HandleEvents on the event thread; a
// transfer is destroyed only when it is not in flight; a handle outlives its transfers.

#include <libusb.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace longmap::drivers::usb_imu {

struct UsbDeviceId {
  uint16_t vendor_id = 0;
  uint16_t product_id = 0;
  uint8_t bus = 0;
  // "2-1.3": bus, then the port numbers from the root hub (libusb_get_port_numbers), the same
  // string as the device's sysfs name, so it pairs a USB device with its V4L2 node.
  std::string port_path;
};

using TransferCallback =
    std::function<void(libusb_transfer_status status, const uint8_t* data, int actual_length)>;

class UsbTransfer {
 public:
  virtual ~UsbTransfer() = default;
  virtual int Submit() = 0;  // LIBUSB_SUCCESS or a libusb_error
  virtual int Cancel() = 0;  // asynchronous: the callback later reports LIBUSB_TRANSFER_CANCELLED
};

class UsbDeviceHandle {
 public:
  virtual ~UsbDeviceHandle() = default;  // libusb_close
  virtual int SetAutoDetachKernelDriver(bool enable) = 0;
  virtual int ClaimInterface(int number) = 0;
  virtual int ReleaseInterface(int number) = 0;
  // Synchronous; never from a transfer callback.
  virtual int BulkTransfer(uint8_t endpoint, uint8_t* data, int length, int* transferred,
                           unsigned timeout_ms) = 0;
  virtual std::unique_ptr<UsbTransfer> NewInterruptTransfer(uint8_t endpoint, int buffer_bytes,
                                                            TransferCallback callback) = 0;
};

class UsbBackend {
 public:
  virtual ~UsbBackend() = default;
  virtual std::vector<UsbDeviceId> ListDevices(uint16_t vendor_id, uint16_t product_id) = 0;
  virtual int Open(const UsbDeviceId& id, std::unique_ptr<UsbDeviceHandle>* handle) = 0;
  // libusb_handle_events_timeout_completed: runs due callbacks, waits at most timeout_ms.
  virtual int HandleEvents(int timeout_ms) = 0;
  // libusb_interrupt_event_handler: makes a running HandleEvents return now.
  virtual void InterruptEventHandler() = 0;
};

}  // namespace longmap::drivers::usb_imu

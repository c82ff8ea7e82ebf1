#include "drivers/usb_imu/libusb_backend.h"

#include <string>
#include <vector>

namespace longmap::drivers::usb_imu {
namespace {

std::string PortPath(libusb_device* device) {
  uint8_t ports[8];
  const int n = libusb_get_port_numbers(device, ports, sizeof(ports));
  std::string path = std::to_string(libusb_get_bus_number(device));
  for (int i = 0; i < n; ++i) path += (i == 0 ? "-" : ".") + std::to_string(ports[i]);
  return path;
}

class LibusbTransfer final : public UsbTransfer {
 public:
  LibusbTransfer(libusb_device_handle* handle, uint8_t endpoint, int buffer_bytes,
                 TransferCallback callback)
      : buffer_(buffer_bytes), callback_(std::move(callback)) {
    transfer_ = libusb_alloc_transfer(0);
    if (transfer_ != nullptr) {
      // Timeout 0: an interrupt IN transfer waits for data for as long as it takes.
      libusb_fill_interrupt_transfer(transfer_, handle, endpoint, buffer_.data(), buffer_bytes,
                                     &LibusbTransfer::Trampoline, this, 0);
    }
  }
  ~LibusbTransfer() override {
    if (transfer_ != nullptr) libusb_free_transfer(transfer_);
  }
  int Submit() override {
    return transfer_ == nullptr ? LIBUSB_ERROR_NO_MEM : libusb_submit_transfer(transfer_);
  }
  int Cancel() override {
    return transfer_ == nullptr ? LIBUSB_ERROR_NOT_FOUND : libusb_cancel_transfer(transfer_);
  }

 private:
  static void LIBUSB_CALL Trampoline(libusb_transfer* transfer) {
    auto* self = static_cast<LibusbTransfer*>(transfer->user_data);
    self->callback_(transfer->status, transfer->buffer, transfer->actual_length);
  }
  std::vector<uint8_t> buffer_;
  TransferCallback callback_;
  libusb_transfer* transfer_ = nullptr;
};

class LibusbDeviceHandle final : public UsbDeviceHandle {
 public:
  explicit LibusbDeviceHandle(libusb_device_handle* handle) : handle_(handle) {}
  ~LibusbDeviceHandle() override { libusb_close(handle_); }
  int SetAutoDetachKernelDriver(bool enable) override {
    return libusb_set_auto_detach_kernel_driver(handle_, enable ? 1 : 0);
  }
  int ClaimInterface(int number) override { return libusb_claim_interface(handle_, number); }
  int ReleaseInterface(int number) override { return libusb_release_interface(handle_, number); }
  int BulkTransfer(uint8_t endpoint, uint8_t* data, int length, int* transferred,
                   unsigned timeout_ms) override {
    return libusb_bulk_transfer(handle_, endpoint, data, length, transferred, timeout_ms);
  }
  std::unique_ptr<UsbTransfer> NewInterruptTransfer(uint8_t endpoint, int buffer_bytes,
                                                    TransferCallback callback) override {
    return std::make_unique<LibusbTransfer>(handle_, endpoint, buffer_bytes, std::move(callback));
  }

 private:
  libusb_device_handle* handle_;
};

}  // namespace

core::Expected<std::unique_ptr<LibusbBackend>> LibusbBackend::Create() {
  libusb_context* context = nullptr;
  const int r = libusb_init(&context);
  if (r != LIBUSB_SUCCESS) {
    return core::IoError(std::string("libusb_init: ") + libusb_error_name(r));
  }
  return std::unique_ptr<LibusbBackend>(new LibusbBackend(context));
}

LibusbBackend::~LibusbBackend() { libusb_exit(context_); }

std::vector<UsbDeviceId> LibusbBackend::ListDevices(uint16_t vendor_id, uint16_t product_id) {
  std::vector<UsbDeviceId> ids;
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(context_, &list);
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor desc{};
    if (libusb_get_device_descriptor(list[i], &desc) != LIBUSB_SUCCESS) continue;
    if (desc.idVendor != vendor_id || desc.idProduct != product_id) continue;
    ids.push_back(
        {desc.idVendor, desc.idProduct, libusb_get_bus_number(list[i]), PortPath(list[i])});
  }
  if (n >= 0) libusb_free_device_list(list, 1);
  return ids;
}

int LibusbBackend::Open(const UsbDeviceId& id, std::unique_ptr<UsbDeviceHandle>* handle) {
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(context_, &list);
  if (n < 0) return static_cast<int>(n);
  int result = LIBUSB_ERROR_NO_DEVICE;
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor desc{};
    if (libusb_get_device_descriptor(list[i], &desc) != LIBUSB_SUCCESS) continue;
    if (desc.idVendor != id.vendor_id || desc.idProduct != id.product_id ||
        PortPath(list[i]) != id.port_path) {
      continue;
    }
    libusb_device_handle* raw = nullptr;
    result = libusb_open(list[i], &raw);
    if (result == LIBUSB_SUCCESS) *handle = std::make_unique<LibusbDeviceHandle>(raw);
    break;
  }
  libusb_free_device_list(list, 1);
  return result;
}

int LibusbBackend::HandleEvents(int timeout_ms) {
  timeval tv{};
  tv.tv_sec = timeout_ms / 1000;
  tv.tv_usec = (timeout_ms % 1000) * 1000;
  return libusb_handle_events_timeout_completed(context_, &tv, nullptr);
}

void LibusbBackend::InterruptEventHandler() { libusb_interrupt_event_handler(context_); }

}  // namespace longmap::drivers::usb_imu

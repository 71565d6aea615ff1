#pragma once
// UsbPort on libusb-1.0: finds a device by vendor/product id, claims its interface
// (detaching a kernel driver such as ftdi_sio), runs setup-time synchronous transfers
// and then the streaming transfers, all allocated once. Hotplug arrival and removal
// come from libusb's hotplug callbacks where the platform has them; removal is also
// seen as LIBUSB_TRANSFER_NO_DEVICE on any transfer. Device thread only.
#include <libusb.h>

#include <vector>

#include "devices/usb_port.h"

namespace microsim {

struct UsbDeviceInfo {
  int bus = 0, address = 0;
  uint16_t vendor_id = 0, product_id = 0;
};
// Lists the USB devices libusb sees (setup time; allocates). Empty when libusb cannot start.
std::vector<UsbDeviceInfo> listUsbDevices();

class UsbLink final : public UsbPort {
 public:
  UsbLink(uint16_t vendor_id, uint16_t product_id, uint8_t interface_number = 0);
  ~UsbLink() override;
  UsbLink(const UsbLink&) = delete;
  UsbLink& operator=(const UsbLink&) = delete;

  bool open(std::string& why) override;
  void close() noexcept override;
  bool isOpen() const noexcept override { return handle_ != nullptr; }
  int controlOut(uint8_t request, uint16_t value, uint16_t index, unsigned timeout_ms) override;
  int bulkOut(uint8_t endpoint, std::span<const uint8_t> data, unsigned timeout_ms) override;
  int bulkIn(uint8_t endpoint, std::span<uint8_t> data, unsigned timeout_ms) override;
  bool startStream(const UsbStreamSpec& spec, UsbInSink* sink) override;
  bool send(std::span<const uint8_t> data) noexcept override;
  void pump(int timeout_us) noexcept override;
  bool lost() const noexcept override { return lost_; }
  bool takeArrival() noexcept override;

 private:
  static void LIBUSB_CALL onTransfer(libusb_transfer* t);
  static int LIBUSB_CALL onHotplug(libusb_context*, libusb_device*, libusb_hotplug_event, void* self);
  void completeIn(libusb_transfer* t) noexcept;
  void completeOut(libusb_transfer* t) noexcept;
  void fill() noexcept;  // points the transfers at the current handle

  uint16_t vendor_id_, product_id_;
  uint8_t interface_;
  libusb_context* ctx_ = nullptr;
  libusb_device_handle* handle_ = nullptr;
  libusb_device* device_ = nullptr;  // referenced while open
  libusb_hotplug_callback_handle hotplug_ = 0;
  bool has_hotplug_ = false, arrived_ = false, lost_ = false, streaming_ = false, claimed_ = false;
  UsbStreamSpec spec_;
  UsbInSink* sink_ = nullptr;
  std::vector<libusb_transfer*> in_;
  libusb_transfer* out_ = nullptr;
  std::vector<uint8_t> in_buf_, out_buf_;
  int in_flight_ = 0;
  bool out_busy_ = false;
};

}  // namespace microsim

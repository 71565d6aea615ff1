#include "devices/usb_link.h"

#include <cstdio>
#include <cstring>

#include "devices/probe.h"

namespace microsim {

std::vector<UsbDeviceInfo> listUsbDevices() {
  std::vector<UsbDeviceInfo> out;
  libusb_context* ctx = nullptr;
  if (libusb_init(&ctx) != 0) return out;
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor dd{};
    if (libusb_get_device_descriptor(list[i], &dd) != 0) continue;
    out.push_back({libusb_get_bus_number(list[i]), libusb_get_device_address(list[i]), dd.idVendor, dd.idProduct});
  }
  if (list) libusb_free_device_list(list, 1);
  libusb_exit(ctx);
  return out;
}

UsbLink::UsbLink(uint16_t vendor_id, uint16_t product_id, uint8_t interface_number)
    : vendor_id_(vendor_id), product_id_(product_id), interface_(interface_number) {}

UsbLink::~UsbLink() {
  close();
  for (libusb_transfer* t : in_) libusb_free_transfer(t);
  if (out_) libusb_free_transfer(out_);
  if (ctx_) {
    if (has_hotplug_) libusb_hotplug_deregister_callback(ctx_, hotplug_);
    libusb_exit(ctx_);
  }
}

int LIBUSB_CALL UsbLink::onHotplug(libusb_context*, libusb_device* dev, libusb_hotplug_event event, void* self) {
  auto* l = static_cast<UsbLink*>(self);
  if (event == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED) l->arrived_ = true;
  if (event == LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT && dev == l->device_) l->lost_ = true;
  return 0;  // stay registered
}

bool UsbLink::takeArrival() noexcept {
  if (!has_hotplug_) return true;
  const bool a = arrived_;
  arrived_ = false;
  return a;
}

bool UsbLink::open(std::string& why) {
  if (handle_) return true;
  if (!ctx_) {
    if (const int r = libusb_init(&ctx_); r != 0) {
      ctx_ = nullptr;
      why = std::string("libusb_init: ") + libusb_strerror(r);
      return false;
    }
    if (libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG))
      has_hotplug_ = libusb_hotplug_register_callback(
                         ctx_, LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED | LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT,
                         LIBUSB_HOTPLUG_NO_FLAGS, vendor_id_, product_id_, LIBUSB_HOTPLUG_MATCH_ANY, onHotplug, this,
                         &hotplug_) == LIBUSB_SUCCESS;
  }
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx_, &list);
  libusb_device* found = nullptr;
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor d{};
    if (libusb_get_device_descriptor(list[i], &d) == 0 && d.idVendor == vendor_id_ && d.idProduct == product_id_) {
      found = list[i];
      break;
    }
  }
  char ids[16];
  std::snprintf(ids, sizeof ids, "%04x:%04x", vendor_id_, product_id_);
  if (!found) {
    if (list) libusb_free_device_list(list, 1);
    why = std::string("no USB device ") + ids + " (see `microsim devices`)";
    return false;
  }
  int r = libusb_open(found, &handle_);
  if (r == 0) {
    device_ = libusb_ref_device(found);
    // A kernel driver (ftdi_sio for the Falcon) holds the interface: detach it first.
    // Asked explicitly rather than through auto-detach, whose combined
    // disconnect-and-claim request older kernels and emulators do not know.
    if (libusb_kernel_driver_active(handle_, interface_) == 1) libusb_detach_kernel_driver(handle_, interface_);
    r = libusb_claim_interface(handle_, interface_);
    claimed_ = r == 0;
    if (!claimed_) why = std::string("cannot claim interface of ") + ids + ": " + libusb_strerror(r);
  } else {
    why = std::string("cannot open ") + ids + ": " + libusb_strerror(r) + " (permissions? see docs/INTEGRATING.md)";
    handle_ = nullptr;
  }
  libusb_free_device_list(list, 1);
  if (r != 0) {
    close();
    return false;
  }
  lost_ = false;
  arrived_ = false;
  return true;
}

void UsbLink::close() noexcept {
  if (!handle_) return;
  streaming_ = false;
  for (libusb_transfer* t : in_) libusb_cancel_transfer(t);  // errors: not in flight
  if (out_ && out_busy_) libusb_cancel_transfer(out_);
  // Cancelled transfers complete through the event loop: wait for every one (bounded).
  for (int i = 0; i < 200 && (in_flight_ > 0 || out_busy_); ++i) pump(5000);
  in_flight_ = 0;
  out_busy_ = false;
  if (claimed_) libusb_release_interface(handle_, interface_);
  claimed_ = false;
  libusb_close(handle_);
  handle_ = nullptr;
  if (device_) libusb_unref_device(device_);
  device_ = nullptr;
}

int UsbLink::controlOut(uint8_t request, uint16_t value, uint16_t index, unsigned timeout_ms) {
  if (!handle_) return LIBUSB_ERROR_NO_DEVICE;
  const int r = libusb_control_transfer(handle_, uint8_t(0x40) /* vendor, device, host to device */,
                                        request, value, index, nullptr, 0, timeout_ms);
  if (r == LIBUSB_ERROR_NO_DEVICE) lost_ = true;
  return r;
}

int UsbLink::bulkOut(uint8_t endpoint, std::span<const uint8_t> data, unsigned timeout_ms) {
  if (!handle_) return LIBUSB_ERROR_NO_DEVICE;
  int done = 0;
  const int r = libusb_bulk_transfer(handle_, endpoint, const_cast<uint8_t*>(data.data()), int(data.size()), &done, timeout_ms);
  if (r == LIBUSB_ERROR_NO_DEVICE) lost_ = true;
  return r == 0 ? done : r;
}

int UsbLink::bulkIn(uint8_t endpoint, std::span<uint8_t> data, unsigned timeout_ms) {
  if (!handle_) return LIBUSB_ERROR_NO_DEVICE;
  int done = 0;
  const int r = libusb_bulk_transfer(handle_, endpoint, data.data(), int(data.size()), &done, timeout_ms);
  if (r == LIBUSB_ERROR_NO_DEVICE) lost_ = true;
  return r == 0 || (r == LIBUSB_ERROR_TIMEOUT && done > 0) ? done : r;
}

void UsbLink::fill() noexcept {
  for (size_t i = 0; i < in_.size(); ++i) {
    uint8_t* buf = in_buf_.data() + i * size_t(spec_.in_length);
    if (spec_.type == UsbEndpointType::kInterrupt)
      libusb_fill_interrupt_transfer(in_[i], handle_, spec_.in_endpoint, buf, spec_.in_length, onTransfer, this, 0);
    else
      libusb_fill_bulk_transfer(in_[i], handle_, spec_.in_endpoint, buf, spec_.in_length, onTransfer, this, 0);
  }
  if (out_) {
    if (spec_.type == UsbEndpointType::kInterrupt)
      libusb_fill_interrupt_transfer(out_, handle_, spec_.out_endpoint, out_buf_.data(), spec_.out_length, onTransfer, this,
                                     spec_.out_timeout_ms);
    else
      libusb_fill_bulk_transfer(out_, handle_, spec_.out_endpoint, out_buf_.data(), spec_.out_length, onTransfer, this,
                                spec_.out_timeout_ms);
  }
}

bool UsbLink::startStream(const UsbStreamSpec& spec, UsbInSink* sink) {
  if (!handle_) return false;
  if (in_.empty()) {
    spec_ = spec;
    spec_.in_flight = spec.in_flight < 1 ? 1 : spec.in_flight;
    in_buf_.assign(size_t(spec_.in_length) * size_t(spec_.in_flight), 0);
    for (int i = 0; i < spec_.in_flight; ++i) in_.push_back(libusb_alloc_transfer(0));
    if (spec_.out_length > 0) {
      out_ = libusb_alloc_transfer(0);
      out_buf_.assign(size_t(spec_.out_length), 0);
    }
  }
  sink_ = sink;
  fill();
  streaming_ = true;
  for (libusb_transfer* t : in_) {
    const int r = libusb_submit_transfer(t);
    if (r != 0) {
      if (r == LIBUSB_ERROR_NO_DEVICE) lost_ = true;
      return false;
    }
    ++in_flight_;
  }
  return true;
}

bool UsbLink::send(std::span<const uint8_t> data) noexcept {
  if (!handle_ || !out_ || !streaming_ || data.size() != size_t(spec_.out_length)) return false;
  if (out_busy_) return false;  // the caller's next command supersedes this one
  std::memcpy(out_buf_.data(), data.data(), data.size());
  const int r = libusb_submit_transfer(out_);
  if (r != 0) {
    if (r == LIBUSB_ERROR_NO_DEVICE) lost_ = true;
    return false;
  }
  out_busy_ = true;
  return true;
}

void UsbLink::pump(int timeout_us) noexcept {
  if (!ctx_) return;
  timeval tv{0, timeout_us};
  libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
}

void LIBUSB_CALL UsbLink::onTransfer(libusb_transfer* t) {
  auto* l = static_cast<UsbLink*>(t->user_data);
  if (t->endpoint & LIBUSB_ENDPOINT_IN)
    l->completeIn(t);
  else
    l->completeOut(t);
}

void UsbLink::completeIn(libusb_transfer* t) noexcept {
  --in_flight_;
  switch (t->status) {
    case LIBUSB_TRANSFER_COMPLETED:
      if (sink_) sink_->onIn(std::span<const uint8_t>(t->buffer, size_t(t->actual_length)), monotonicNs());
      break;
    case LIBUSB_TRANSFER_NO_DEVICE: lost_ = true; return;
    case LIBUSB_TRANSFER_CANCELLED: return;
    default: break;  // timed out, stall, overflow, error: try again
  }
  if (!streaming_ || lost_) return;
  const int r = libusb_submit_transfer(t);
  if (r == 0)
    ++in_flight_;
  else
    lost_ = true;  // the stream stopped: reconnect
}

void UsbLink::completeOut(libusb_transfer* t) noexcept {
  // A command that timed out or failed is superseded by the next one; only a vanished
  // device matters here.
  out_busy_ = false;
  if (t->status == LIBUSB_TRANSFER_NO_DEVICE) lost_ = true;
}

}  // namespace microsim

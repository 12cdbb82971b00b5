// Internal glue between the USB transport files (not installed).
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "appfab/core/error.h"
#include "appfab/usb/transport.h"

namespace appfab::usb {

std::string hex4(uint16_t v);
void check_timeout(const std::string& uri, int timeout_ms);
void check_frame_and_timeout(const std::string& uri, size_t len, int timeout_ms);

// The lifecycle both transports share: find and open the device a URI names, remember that it is
// gone after an unplug, and reopen() it by polling every 50 ms until it is back or timeout_ms has
// passed (kNotFound). A subclass supplies open_now() (true when opened; it sets uri_ on success and
// may set not_opened_ to say why a matching device could not be opened), close() and is_open();
// the factory calls open_or_throw() once the object is constructed.
class ReopeningTransport : public FrameTransport {
 public:
  using Clock = std::chrono::steady_clock;

  std::string uri() const override { return uri_; }
  bool connected() const override { return is_open() && !gone_; }
  void reopen(int timeout_ms) override;
  void open_or_throw();

 protected:
  ReopeningTransport(DeviceUri want, std::string kind) : want_(std::move(want)), kind_(std::move(kind)) {}
  virtual bool open_now() = 0;
  virtual void close() = 0;
  virtual bool is_open() const = 0;

  void require_connected() const;                             // kDevice once gone
  Error timeout(const char* what, int timeout_ms) const;      // kTimeout naming the URI
  static long long remaining_ms(Clock::time_point deadline);  // <= 0 once passed

  DeviceUri want_;
  std::string kind_;        // "USB" or "HID", for messages
  std::string uri_;         // the opened device's URI (with its serial)
  std::string not_opened_;  // why a matching device could not be opened, if one could not
  bool gone_ = false;
};

std::unique_ptr<FrameTransport> open_libusb(const DeviceUri& uri, const UsbOptions& options);
std::unique_ptr<FrameTransport> open_hidapi(const DeviceUri& uri);
std::vector<DeviceInfo> list_libusb(uint16_t vid, uint16_t pid);
std::vector<DeviceInfo> list_hidapi(uint16_t vid, uint16_t pid);

}  // namespace appfab::usb

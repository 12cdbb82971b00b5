// URI parsing, version replies and option checks shared by the USB transports. See transport.h.
#include <charconv>
#include <thread>

#include "appfab/core/error.h"
#include "appfab/fwusb/framing.h"
#include "appfab/usb/transport.h"
#include "internal.h"

namespace appfab::usb {
namespace {

uint16_t parse_hex16(std::string_view s, std::string_view text, const char* what) {
  unsigned v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v, 16);
  if (s.size() != 4 || r.ec != std::errc() || r.ptr != s.data() + s.size()) {
    throw Error(ErrorCode::kInvalidArgument, "device '" + std::string(text) + "': " + what +
                                                 " must be 4 hex digits, got '" + std::string(s) + "'");
  }
  return static_cast<uint16_t>(v);
}

}  // namespace

std::string hex4(uint16_t v) {
  char b[8];
  std::snprintf(b, sizeof b, "%04x", v);
  return b;
}

std::string DeviceUri::to_string() const {
  std::string s = (iface == Interface::kUsb ? "usb:" : "hid:") + hex4(vid) + ":" + hex4(pid);
  if (!serial.empty()) s += "/" + serial;
  return s;
}

DeviceUri parse_device_uri(std::string_view text) {
  DeviceUri u;
  std::string_view rest;
  if (text.starts_with("usb:")) {
    u.iface = Interface::kUsb;
  } else if (text.starts_with("hid:")) {
    u.iface = Interface::kHid;
  } else {
    throw Error(ErrorCode::kInvalidArgument,
                "device '" + std::string(text) + "': expected usb:VID:PID[/serial] or hid:VID:PID[/serial]");
  }
  rest = text.substr(4);
  const auto slash = rest.find('/');
  std::string_view ids = rest.substr(0, slash);
  if (slash != std::string_view::npos) {
    u.serial = std::string(rest.substr(slash + 1));
    if (u.serial.empty() || u.serial.size() > fwusb::kMaxSerialChars) {
      throw Error(ErrorCode::kInvalidArgument, "device '" + std::string(text) + "': serial must be 1.." +
                                                   std::to_string(fwusb::kMaxSerialChars) + " characters");
    }
  }
  const auto colon = ids.find(':');
  if (colon == std::string_view::npos) {
    throw Error(ErrorCode::kInvalidArgument,
                "device '" + std::string(text) + "': expected VID:PID after the prefix");
  }
  u.vid = parse_hex16(ids.substr(0, colon), text, "VID");
  u.pid = parse_hex16(ids.substr(colon + 1), text, "PID");
  return u;
}

ProtocolVersion parse_version_reply(std::span<const uint8_t> r) {
  if (r.size() < fwusb::kVersionReplySize || r[0] != 'A' || r[1] != 'F') {
    throw Error(ErrorCode::kProtocol, "version reply of " + std::to_string(r.size()) +
                                          " bytes is not an appfab reply (expected 8 bytes starting 'AF')");
  }
  ProtocolVersion v;
  v.major = r[2];
  v.minor = r[3];
  v.max_frame_bytes = static_cast<uint16_t>(r[4] | (r[5] << 8));
  v.hid_report_bytes = r[6];
  return v;
}

void UsbOptions::validate() const {
  require(expected_major >= 1, "expected_major", expected_major, "must be >= 1");
}

void check_frame_and_timeout(const std::string& uri, size_t len, int timeout_ms) {
  if (len == 0 || len > fwusb::kMaxFrameBytes) {
    throw Error(ErrorCode::kInvalidArgument, uri + ": frame of " + std::to_string(len) +
                                                 " bytes: must be 1.." +
                                                 std::to_string(fwusb::kMaxFrameBytes));
  }
  check_timeout(uri, timeout_ms);
}

void check_timeout(const std::string& uri, int timeout_ms) {
  if (timeout_ms < 1 || timeout_ms > 600000) {
    throw Error(ErrorCode::kInvalidArgument,
                uri + ": timeout_ms = " + std::to_string(timeout_ms) + ": must be 1..600000");
  }
}

std::unique_ptr<FrameTransport> open_transport(const DeviceUri& uri, const UsbOptions& options) {
  options.validate();
  return uri.iface == Interface::kUsb ? open_libusb(uri, options) : open_hidapi(uri);
}

std::vector<DeviceInfo> list_devices(uint16_t vid, uint16_t pid) {
  auto v = list_libusb(vid, pid);
  auto h = list_hidapi(vid, pid);
  v.insert(v.end(), h.begin(), h.end());
  return v;
}

void ReopeningTransport::open_or_throw() {
  if (open_now()) return;
  close();
  throw Error(ErrorCode::kNotFound, want_.to_string() + ": no such " + kind_ + " device attached" +
                                        (not_opened_.empty() ? "" : " (" + not_opened_ + ")"));
}

void ReopeningTransport::reopen(int timeout_ms) {
  check_timeout(uri_, timeout_ms);
  close();
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    // libusb: a fresh context re-scans the bus, so a re-plugged device is found even where no
    // udevd delivers hot-plug events (virtual-usb-lab pitfall 5); hidapi enumerates anew.
    if (open_now()) return;
    close();
    if (Clock::now() >= deadline) {
      throw Error(ErrorCode::kNotFound, want_.to_string() + ": " + kind_ +
                                            " device did not come back within " + std::to_string(timeout_ms) +
                                            " ms");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void ReopeningTransport::require_connected() const {
  if (!connected()) {
    throw Error(ErrorCode::kDevice, (uri_.empty() ? want_.to_string() : uri_) +
                                        ": device gone (unplugged or reset); call reopen()");
  }
}

Error ReopeningTransport::timeout(const char* what, int timeout_ms) const {
  return Error(ErrorCode::kTimeout,
               uri_ + ": " + what + " timed out after " + std::to_string(timeout_ms) + " ms");
}

long long ReopeningTransport::remaining_ms(Clock::time_point deadline) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
}

}  // namespace appfab::usb

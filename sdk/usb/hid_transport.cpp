// The `hid:` transport: the HID interface's 64-byte reports through hidapi (hidraw backend: the
// kernel's usbhid + hidraw drivers, nothing to install on the host). See transport.h.
#include <hidapi.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "appfab/core/error.h"
#include "appfab/fwusb/framing.h"
#include "appfab/usb/transport.h"
#include "internal.h"

namespace appfab::usb {
namespace {

using Clock = ReopeningTransport::Clock;

std::string narrow(const wchar_t* w) {
  std::string s;
  for (; w && *w; ++w) s.push_back(*w < 128 ? static_cast<char>(*w) : '?');
  return s;
}

std::string hid_message(hid_device* dev) {
  const wchar_t* w = hid_error(dev);
  return w ? narrow(w) : std::string("unknown hidapi error");
}

void hid_start() {
  if (hid_init() != 0) throw Error(ErrorCode::kIo, "hid_init failed: " + hid_message(nullptr));
}

// The instrument's HID interface among the hidapi devices with this VID:PID (interface 1; hidapi
// reports -1 for the interface number on some backends: then any match is taken).
struct Found {
  std::string path, serial, manufacturer, product;
};
std::vector<Found> enumerate(uint16_t vid, uint16_t pid) {
  std::vector<Found> out;
  hid_device_info* list = hid_enumerate(vid, pid);
  for (hid_device_info* d = list; d; d = d->next) {
    if (d->interface_number >= 0 && d->interface_number != fwusb::kHidInterface) continue;
    out.push_back({d->path ? d->path : "", narrow(d->serial_number), narrow(d->manufacturer_string),
                   narrow(d->product_string)});
  }
  hid_free_enumeration(list);
  return out;
}

class HidTransport final : public ReopeningTransport {
 public:
  explicit HidTransport(DeviceUri uri) : ReopeningTransport(std::move(uri), "HID") { hid_start(); }
  ~HidTransport() override { close(); }

  // hidraw writes block in the kernel (usbhid's interrupt/control OUT, bounded by its 5 s USB
  // timeout); a send that takes longer than timeout_ms is reported as a timeout afterwards.
  void send(std::span<const uint8_t> frame, int timeout_ms) override {
    check_frame_and_timeout(uri_, frame.size(), timeout_ms);
    require_connected();
    const auto t0 = Clock::now();
    uint8_t buf[1 + fwusb::kHidReportSize];
    for (size_t i = 0; i < fwusb::hid_report_count(frame.size()); ++i) {
      buf[0] = 0;  // report ID 0: the descriptor has no report IDs (lab pitfall 11)
      fwusb::hid_encode_report(frame.data(), frame.size(), i, buf + 1);
      const int n = hid_write(dev_, buf, sizeof buf);
      if (n < 0) failed("send");
      if (Clock::now() - t0 > std::chrono::milliseconds(timeout_ms)) throw timeout("send", timeout_ms);
    }
  }

  std::vector<uint8_t> receive(int timeout_ms) override {
    check_timeout(uri_, timeout_ms);
    require_connected();
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    uint8_t report[fwusb::kHidReportSize];
    while (true) {
      const long long left = remaining_ms(deadline);
      if (left <= 0) throw timeout("receive", timeout_ms);
      const int n = hid_read_timeout(dev_, report, sizeof report, static_cast<int>(left));
      if (n < 0) failed("receive");
      if (n == 0) continue;  // re-check the deadline
      if (static_cast<size_t>(n) < sizeof report) std::memset(report + n, 0, sizeof report - n);
      switch (rx_.push(report)) {
        case fwusb::HidFrameAssembler::Status::kFrame:
          return std::vector<uint8_t>(rx_.frame(), rx_.frame() + rx_.size());
        case fwusb::HidFrameAssembler::Status::kNeedMore: break;
        case fwusb::HidFrameAssembler::Status::kMalformed:
          throw Error(ErrorCode::kProtocol,
                      uri_ + ": malformed HID report (header byte " + std::to_string(report[0]) + ")");
        case fwusb::HidFrameAssembler::Status::kOverflow:
          throw Error(ErrorCode::kProtocol,
                      uri_ + ": HID frame longer than " + std::to_string(fwusb::kMaxFrameBytes) + " bytes");
      }
    }
  }

 private:
  bool open_now() override {
    gone_ = false;
    not_opened_.clear();
    rx_.reset();
    for (const Found& f : enumerate(want_.vid, want_.pid)) {
      if (!want_.serial.empty() && f.serial != want_.serial) continue;
      dev_ = hid_open_path(f.path.c_str());
      if (!dev_) {
        not_opened_ = "'" + f.path + "' could not be opened: " + hid_message(nullptr) +
                      (access(f.path.c_str(), R_OK | W_OK) != 0 ? "; install data/udev/70-appfab.rules" : "");
        continue;
      }
      path_ = f.path;
      uri_ = DeviceUri{Interface::kHid, want_.vid, want_.pid, f.serial}.to_string();
      return true;
    }
    return false;
  }

  void close() override {
    if (dev_) hid_close(dev_);
    dev_ = nullptr;
  }
  bool is_open() const override { return dev_ != nullptr; }

  [[noreturn]] void failed(const char* what) {
    const std::string msg = hid_message(dev_);
    // hidraw fails with ENODEV once the device is gone and hidapi's poll reports "disconnected";
    // an unplug can also first show as a failed output report (EIO, EPIPE), so wait up to 1 s for
    // the hidraw node to disappear before calling it an I/O error.
    bool gone =
        msg.find("disconnected") != std::string::npos || msg.find("No such device") != std::string::npos;
    const auto deadline = Clock::now() + std::chrono::milliseconds(1000);
    while (!gone && Clock::now() < deadline) {
      gone = access(path_.c_str(), F_OK) != 0;
      if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (gone) {
      gone_ = true;
      throw Error(ErrorCode::kDevice, uri_ + ": device gone during " + what + " (" + msg + ")");
    }
    throw Error(ErrorCode::kIo, uri_ + ": " + what + " failed: " + msg);
  }

  hid_device* dev_ = nullptr;
  fwusb::HidFrameAssembler rx_;
  std::string path_;
};

}  // namespace

std::unique_ptr<FrameTransport> open_hidapi(const DeviceUri& uri) {
  auto t = std::make_unique<HidTransport>(uri);
  t->open_or_throw();
  return t;
}

std::vector<DeviceInfo> list_hidapi(uint16_t vid, uint16_t pid) {
  hid_start();
  std::vector<DeviceInfo> out;
  for (const Found& f : enumerate(vid, pid)) {
    DeviceInfo d;
    d.iface = Interface::kHid;
    d.vid = vid;
    d.pid = pid;
    d.serial = f.serial;
    d.manufacturer = f.manufacturer;
    d.product = f.product;
    d.path = f.path;
    d.uri = DeviceUri{Interface::kHid, vid, pid, f.serial}.to_string();
    if (access(f.path.c_str(), R_OK | W_OK) != 0)
      d.note = "no read/write access to " + f.path + "; install data/udev/70-appfab.rules";
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace appfab::usb

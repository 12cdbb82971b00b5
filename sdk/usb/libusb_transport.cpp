// The `usb:` transport: the vendor interface's bulk pipe through libusb-1.0. See transport.h.
#include <libusb.h>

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
constexpr int kControlTimeoutMs = 1000;

std::string usb_error(int rc) {
  return std::string(libusb_error_name(rc)) + " (" + libusb_strerror(rc) + ")";
}

// The device's string descriptor `index` as ASCII (empty when it cannot be read).
std::string read_string(libusb_device_handle* h, uint8_t index) {
  if (index == 0) return {};
  unsigned char buf[256];
  const int n = libusb_get_string_descriptor_ascii(h, index, buf, sizeof buf);
  return n > 0 ? std::string(reinterpret_cast<char*>(buf), static_cast<size_t>(n)) : std::string();
}

struct VendorInterface {
  int number = -1;
  uint8_t ep_in = 0, ep_out = 0;
  uint16_t mps_in = 0, mps_out = 0;
};

// Finds the vendor-specific interface (class 0xFF) with one bulk IN and one bulk OUT endpoint.
VendorInterface find_vendor_interface(libusb_device* dev) {
  VendorInterface v;
  libusb_config_descriptor* cfg = nullptr;
  if (libusb_get_active_config_descriptor(dev, &cfg) != 0 || cfg == nullptr) return v;
  for (int i = 0; i < cfg->bNumInterfaces && v.number < 0; ++i) {
    for (int a = 0; a < cfg->interface[i].num_altsetting; ++a) {
      const libusb_interface_descriptor& d = cfg->interface[i].altsetting[a];
      if (d.bInterfaceClass != LIBUSB_CLASS_VENDOR_SPEC) continue;
      VendorInterface c;
      c.number = d.bInterfaceNumber;
      for (int e = 0; e < d.bNumEndpoints; ++e) {
        const libusb_endpoint_descriptor& ep = d.endpoint[e];
        if ((ep.bmAttributes & 3) != LIBUSB_TRANSFER_TYPE_BULK) continue;
        if (ep.bEndpointAddress & LIBUSB_ENDPOINT_IN) {
          c.ep_in = ep.bEndpointAddress, c.mps_in = ep.wMaxPacketSize;
        } else {
          c.ep_out = ep.bEndpointAddress, c.mps_out = ep.wMaxPacketSize;
        }
      }
      if (c.ep_in != 0 && c.ep_out != 0) v = c;
    }
  }
  libusb_free_config_descriptor(cfg);
  return v;
}

// The vendor version request (framing.h). Returns the libusb status (>= 0: bytes read).
int request_version(libusb_device_handle* h, int iface, uint8_t* out) {
  return libusb_control_transfer(h, fwusb::kVendorRequestType, fwusb::kReqGetProtocolVersion, 0,
                                 static_cast<uint16_t>(iface), out, fwusb::kVersionReplySize,
                                 kControlTimeoutMs);
}

class LibusbTransport final : public ReopeningTransport {
 public:
  LibusbTransport(DeviceUri uri, UsbOptions options)
      : ReopeningTransport(std::move(uri), "USB"), options_(options) {}
  ~LibusbTransport() override { close(); }

  void send(std::span<const uint8_t> frame, int timeout_ms) override {
    check_frame_and_timeout(uri_, frame.size(), timeout_ms);
    require_connected();
    transfer_out(frame.data(), frame.size(), timeout_ms);
    // USB 2.0 §5.8.3: a transfer that fills its last packet ends with a zero-length packet.
    if (frame.size() % iface_.mps_out == 0) transfer_out(nullptr, 0, timeout_ms);
  }

  std::vector<uint8_t> receive(int timeout_ms) override {
    check_timeout(uri_, timeout_ms);
    require_connected();
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    std::vector<uint8_t> buf(fwusb::kMaxFrameBytes + iface_.mps_in);
    while (true) {
      const long long left = remaining_ms(deadline);
      if (left <= 0) throw timeout("receive", timeout_ms);
      int n = 0;
      const int rc = libusb_bulk_transfer(handle_, iface_.ep_in, buf.data(), static_cast<int>(buf.size()), &n,
                                          static_cast<unsigned>(left));
      if (rc == LIBUSB_ERROR_TIMEOUT) {
        if (n > 0) {
          throw Error(ErrorCode::kTimeout, uri_ + ": receive timed out after " + std::to_string(timeout_ms) +
                                               " ms in the middle of a frame (" + std::to_string(n) +
                                               " bytes)");
        }
        throw timeout("receive", timeout_ms);
      }
      if (rc != 0) failed("receive", rc);
      if (n == 0) continue;  // a lone ZLP: no frame
      if (static_cast<size_t>(n) > fwusb::kMaxFrameBytes) {
        throw Error(ErrorCode::kProtocol, uri_ + ": received a " + std::to_string(n) +
                                              "-byte transfer, over the " +
                                              std::to_string(fwusb::kMaxFrameBytes) + "-byte frame limit");
      }
      buf.resize(static_cast<size_t>(n));
      return buf;
    }
  }

 private:
  bool open_now() override {
    gone_ = false;
    not_opened_.clear();
    int rc = libusb_init(&ctx_);
    if (rc != 0) throw Error(ErrorCode::kIo, "libusb_init failed: " + usb_error(rc));
    libusb_device** list = nullptr;
    const ssize_t count = libusb_get_device_list(ctx_, &list);
    bool ok = false;
    for (ssize_t i = 0; i < count && !ok; ++i) ok = try_device(list[i]);
    if (list) libusb_free_device_list(list, 1);
    return ok;
  }

  bool try_device(libusb_device* dev) {
    libusb_device_descriptor dd{};
    if (libusb_get_device_descriptor(dev, &dd) != 0 || dd.idVendor != want_.vid || dd.idProduct != want_.pid)
      return false;
    libusb_device_handle* h = nullptr;
    int rc = libusb_open(dev, &h);
    if (rc != 0) {
      not_opened_ = "a matching device could not be opened: " + usb_error(rc) +
                    (rc == LIBUSB_ERROR_ACCESS ? "; install data/udev/70-appfab.rules" : "");
      return false;
    }
    const std::string serial = read_string(h, dd.iSerialNumber);
    const VendorInterface vi = find_vendor_interface(dev);
    if ((!want_.serial.empty() && serial != want_.serial) || vi.number < 0) {
      libusb_close(h);
      return false;
    }
    if (options_.check_version) {
      uint8_t reply[fwusb::kVersionReplySize] = {};
      rc = request_version(h, vi.number, reply);
      if (rc < 0) {
        libusb_close(h);
        throw Error(
            ErrorCode::kProtocol,
            want_.to_string() + ": device did not answer the protocol version request: " + usb_error(rc));
      }
      version_ = parse_version_reply({reply, static_cast<size_t>(rc)});
      if (version_.major != options_.expected_major) {
        libusb_close(h);
        throw Error(ErrorCode::kProtocol, want_.to_string() + " (serial " + serial + ") speaks protocol " +
                                              std::to_string(version_.major) + "." +
                                              std::to_string(version_.minor) + ", this SDK speaks " +
                                              std::to_string(options_.expected_major) + ".x: refusing it");
      }
    }
    libusb_set_auto_detach_kernel_driver(h, 1);
    rc = libusb_claim_interface(h, vi.number);
    if (rc != 0) {
      libusb_close(h);
      not_opened_ = "interface " + std::to_string(vi.number) + " could not be claimed: " + usb_error(rc);
      return false;
    }
    handle_ = h;
    iface_ = vi;
    uri_ = DeviceUri{Interface::kUsb, want_.vid, want_.pid, serial}.to_string();
    return true;
  }

  bool is_open() const override { return handle_ != nullptr; }

  void close() override {
    if (handle_) {
      libusb_release_interface(handle_, iface_.number);
      libusb_close(handle_);
      handle_ = nullptr;
    }
    if (ctx_) {
      libusb_exit(ctx_);
      ctx_ = nullptr;
    }
  }

  void transfer_out(const uint8_t* data, size_t len, int timeout_ms) {
    int n = 0;
    const int rc = libusb_bulk_transfer(handle_, iface_.ep_out, const_cast<uint8_t*>(data),
                                        static_cast<int>(len), &n, static_cast<unsigned>(timeout_ms));
    if (rc == LIBUSB_ERROR_TIMEOUT) throw timeout("send", timeout_ms);
    if (rc != 0) failed("send", rc);
    if (static_cast<size_t>(n) != len) {
      throw Error(ErrorCode::kIo,
                  uri_ + ": send wrote " + std::to_string(n) + " of " + std::to_string(len) + " bytes");
    }
  }

  [[noreturn]] void failed(const char* what, int rc) {
    bool gone = rc == LIBUSB_ERROR_NO_DEVICE;
    if (!gone && (rc == LIBUSB_ERROR_IO || rc == LIBUSB_ERROR_PIPE || rc == LIBUSB_ERROR_OTHER)) {
      // An unplug first shows as failed URBs (EPROTO/ESHUTDOWN -> LIBUSB_ERROR_IO) and only later
      // as a removed device. Probe with GET_CONFIGURATION for up to 1 s: an answer means a real
      // I/O error; NO_DEVICE, or no answer at all, means the device is gone.
      gone = true;
      const auto deadline = Clock::now() + std::chrono::milliseconds(1000);
      while (Clock::now() < deadline) {
        uint8_t cfg = 0;
        const int prc =
            libusb_control_transfer(handle_, 0x80, LIBUSB_REQUEST_GET_CONFIGURATION, 0, 0, &cfg, 1, 200);
        if (prc == LIBUSB_ERROR_NO_DEVICE) break;
        if (prc == 1) {
          gone = false;
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    if (gone) {
      gone_ = true;
      throw Error(ErrorCode::kDevice, uri_ + ": device gone during " + what + " (" + usb_error(rc) + ")");
    }
    if (rc == LIBUSB_ERROR_PIPE)
      libusb_clear_halt(handle_, std::strcmp(what, "send") == 0 ? iface_.ep_out : iface_.ep_in);
    throw Error(ErrorCode::kIo, uri_ + ": " + what + " failed: " + usb_error(rc));
  }

  UsbOptions options_;
  libusb_context* ctx_ = nullptr;
  libusb_device_handle* handle_ = nullptr;
  VendorInterface iface_;
  ProtocolVersion version_;
};

}  // namespace

std::unique_ptr<FrameTransport> open_libusb(const DeviceUri& uri, const UsbOptions& options) {
  auto t = std::make_unique<LibusbTransport>(uri, options);
  t->open_or_throw();
  return t;
}

std::vector<DeviceInfo> list_libusb(uint16_t vid, uint16_t pid) {
  libusb_context* ctx = nullptr;
  const int rc = libusb_init(&ctx);
  if (rc != 0) throw Error(ErrorCode::kIo, "libusb_init failed: " + usb_error(rc));
  std::vector<DeviceInfo> out;
  libusb_device** list = nullptr;
  const ssize_t count = libusb_get_device_list(ctx, &list);
  for (ssize_t i = 0; i < count; ++i) {
    libusb_device_descriptor dd{};
    if (libusb_get_device_descriptor(list[i], &dd) != 0 || dd.idVendor != vid || dd.idProduct != pid)
      continue;
    DeviceInfo d;
    d.iface = Interface::kUsb;
    d.vid = vid;
    d.pid = pid;
    d.bus = libusb_get_bus_number(list[i]);
    d.address = libusb_get_device_address(list[i]);
    const VendorInterface vi = find_vendor_interface(list[i]);
    libusb_device_handle* h = nullptr;
    const int orc = libusb_open(list[i], &h);
    if (orc != 0) {
      d.note = "cannot open: " + usb_error(orc) +
               (orc == LIBUSB_ERROR_ACCESS ? "; install data/udev/70-appfab.rules" : "");
    } else {
      d.serial = read_string(h, dd.iSerialNumber);
      d.manufacturer = read_string(h, dd.iManufacturer);
      d.product = read_string(h, dd.iProduct);
      if (vi.number < 0) {
        d.note = "no vendor interface with two bulk endpoints";
      } else {
        uint8_t reply[fwusb::kVersionReplySize] = {};
        const int vrc = request_version(h, vi.number, reply);
        if (vrc < 0) {
          d.note = "version request failed: " + usb_error(vrc);
        } else {
          try {
            d.version = parse_version_reply({reply, static_cast<size_t>(vrc)});
          } catch (const Error& e) {
            d.note = e.what();
          }
        }
      }
      libusb_close(h);
    }
    d.uri = DeviceUri{Interface::kUsb, vid, pid, d.serial}.to_string();
    out.push_back(std::move(d));
  }
  if (list) libusb_free_device_list(list, 1);
  libusb_exit(ctx);
  return out;
}

}  // namespace appfab::usb

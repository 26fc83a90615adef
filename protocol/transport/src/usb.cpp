#include "vergence/transport/usb.hpp"

#include <libusb-1.0/libusb.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <charconv>
#include <cstdio>
#include <shared_mutex>

#include "vergence/transport/owner_lock.hpp"

namespace vergence::transport {
namespace {

std::uint16_t parse_hex16(const std::string& text, const std::string& whole, const char* what) {
  unsigned value = 0;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value, 16);
  if (text.empty() || text.size() > 4 || ec != std::errc{} || ptr != end)
    throw LinkError{"bad USB device selector '" + whole + "': " + what + " '" + text +
                    "' is not a 4-digit hexadecimal number (expected VID:PID[:SERIAL], e.g. " +
                    "1209:0001 or 1209:0001:HC0042)"};
  return static_cast<std::uint16_t>(value);
}

std::string usb_error(const std::string& what, int code) {
  return what + ": " + libusb_error_name(code);
}

std::string read_string(libusb_device_handle* handle, std::uint8_t index) {
  if (index == 0) return {};
  std::array<unsigned char, 256> text{};
  const int n = libusb_get_string_descriptor_ascii(handle, index, text.data(), text.size());
  if (n <= 0) return {};
  return {reinterpret_cast<const char*>(text.data()), static_cast<std::size_t>(n)};
}

// The vendor interface with a bulk IN and a bulk OUT endpoint.
struct Endpoints {
  int interface = -1;
  std::uint8_t in = 0;
  std::uint8_t out = 0;
  std::uint16_t out_packet = 64;
  std::uint16_t in_packet = 64;
};

std::optional<Endpoints> find_vendor_interface(libusb_device* device) {
  libusb_config_descriptor* config = nullptr;
  if (libusb_get_active_config_descriptor(device, &config) != 0) return std::nullopt;
  std::optional<Endpoints> found;
  for (int i = 0; i < config->bNumInterfaces && !found; ++i) {
    for (int a = 0; a < config->interface[i].num_altsetting && !found; ++a) {
      const auto& alt = config->interface[i].altsetting[a];
      if (alt.bInterfaceClass != LIBUSB_CLASS_VENDOR_SPEC || alt.bAlternateSetting != 0) continue;
      Endpoints ep;
      ep.interface = alt.bInterfaceNumber;
      for (int e = 0; e < alt.bNumEndpoints; ++e) {
        const auto& d = alt.endpoint[e];
        if ((d.bmAttributes & LIBUSB_TRANSFER_TYPE_MASK) != LIBUSB_TRANSFER_TYPE_BULK) continue;
        if ((d.bEndpointAddress & LIBUSB_ENDPOINT_IN) != 0) {
          ep.in = d.bEndpointAddress;
          ep.in_packet = d.wMaxPacketSize;
        } else {
          ep.out = d.bEndpointAddress;
          ep.out_packet = d.wMaxPacketSize;
        }
      }
      if (ep.in != 0 && ep.out != 0) found = ep;
    }
  }
  libusb_free_config_descriptor(config);
  return found;
}

constexpr const char* kBusyAdvice = "stop it or pass another device (--usb VID:PID:SERIAL)";

// The program that has the device's usbfs node open (libusb claims are exclusive, so when a
// claim is refused that is its owner); 0 if none is visible (another user's, or a kernel
// driver that libusb could not detach).
int claimed_by(const UsbDeviceInfo& info) {
  char node[32];
  std::snprintf(node, sizeof node, "/dev/bus/usb/%03u/%03u", info.bus, info.address);
  const auto pids = processes_with_open(node);
  return pids.empty() ? 0 : pids.front();
}

struct Match {
  libusb_device_handle* handle = nullptr;
  UsbDeviceInfo info;
};

// Opens every device that matches the selector's ids and keeps those whose serial matches;
// returns the first (opened) and fills `seen` with all of them for messages.
std::optional<Match> open_matching(libusb_context* ctx, const UsbSelector& selector,
                                   std::vector<UsbDeviceInfo>* seen, bool keep_open) {
  libusb_device** list = nullptr;
  const auto count = libusb_get_device_list(ctx, &list);
  if (count < 0) return std::nullopt;
  std::optional<Match> first;
  for (ssize_t i = 0; i < count; ++i) {
    libusb_device_descriptor desc{};
    if (libusb_get_device_descriptor(list[i], &desc) != 0) continue;
    if (desc.idVendor != selector.vendor_id || desc.idProduct != selector.product_id) continue;
    libusb_device_handle* handle = nullptr;
    UsbDeviceInfo info{libusb_get_bus_number(list[i]),
                       libusb_get_device_address(list[i]),
                       desc.idVendor,
                       desc.idProduct,
                       {},
                       {}};
    if (libusb_open(list[i], &handle) == 0) {
      info.serial = read_string(handle, desc.iSerialNumber);
      info.product = read_string(handle, desc.iProduct);
    }
    const bool serial_ok = selector.serial.empty() || selector.serial == info.serial;
    if (serial_ok && seen != nullptr) seen->push_back(info);
    if (serial_ok && keep_open && handle != nullptr && !first) {
      first = Match{handle, info};
      continue;
    }
    if (handle != nullptr) libusb_close(handle);
  }
  libusb_free_device_list(list, 1);
  return first;
}

}  // namespace

UsbSelector parse_usb_selector(const std::string& text) {
  UsbSelector selector;
  if (text.empty()) return selector;
  const auto first = text.find(':');
  if (first == std::string::npos)
    throw LinkError{"bad USB device selector '" + text +
                    "': expected VID:PID[:SERIAL], e.g. 1209:0001 or 1209:0001:HC0042"};
  const auto second = text.find(':', first + 1);
  selector.vendor_id = parse_hex16(text.substr(0, first), text, "vendor id");
  selector.product_id = parse_hex16(
      text.substr(first + 1, second == std::string::npos ? std::string::npos : second - first - 1),
      text, "product id");
  if (second != std::string::npos) {
    selector.serial = text.substr(second + 1);
    if (selector.serial.empty())
      throw LinkError{"bad USB device selector '" + text + "': empty serial number after ':'"};
  }
  return selector;
}

std::string to_string(const UsbSelector& selector) {
  char ids[16];
  std::snprintf(ids, sizeof ids, "%04x:%04x", selector.vendor_id, selector.product_id);
  return selector.serial.empty() ? std::string{ids} : std::string{ids} + ":" + selector.serial;
}

std::vector<UsbDeviceInfo> list_usb_devices(const UsbSelector& selector) {
  libusb_context* ctx = nullptr;
  const int r = libusb_init(&ctx);
  if (r != 0) throw LinkError{usb_error("libusb_init", r)};
  std::vector<UsbDeviceInfo> seen;
  open_matching(ctx, selector, &seen, false);
  libusb_exit(ctx);
  return seen;
}

struct UsbTransport::Impl {
  UsbSelector selector;
  UsbOptions options;
  libusb_context* ctx = nullptr;
  bool hotplug = false;
  libusb_hotplug_callback_handle hotplug_handle{};
  std::atomic<bool> arrived{false};

  // The open device. Transfers hold the lock shared; (re)opening and closing hold it exclusively.
  mutable std::shared_mutex mutex;
  libusb_device_handle* handle = nullptr;
  Endpoints ep;
  UsbDeviceInfo info;
  SteadyClock::time_point last_scan{};

  // Bytes of an IN transfer that did not fit the caller's buffer.
  std::mutex in_mutex;
  std::vector<std::uint8_t> in_buffer;
  std::size_t in_pos = 0;

  ~Impl() {
    close_device();
    stop_context();
  }

  void close_device() {
    std::unique_lock lock{mutex};
    if (handle == nullptr) return;
    libusb_release_interface(handle, ep.interface);
    libusb_close(handle);
    handle = nullptr;
  }

  // Set when the last try_open found the interface claimed: the owner's pid, 0 if not visible.
  std::optional<int> busy_owner;

  // Opens the device and claims its vendor interface; returns an error text or "".
  std::string try_open(std::vector<UsbDeviceInfo>* seen) {
    last_scan = SteadyClock::now();
    busy_owner.reset();
    auto match = open_matching(ctx, selector, seen, true);
    if (!match) return "no USB device " + to_string(selector);
    auto found = find_vendor_interface(libusb_get_device(match->handle));
    if (!found) {
      libusb_close(match->handle);
      return "USB device " + to_string(selector) +
             " has no vendor-specific interface with bulk IN and OUT endpoints";
    }
    libusb_set_auto_detach_kernel_driver(match->handle, 1);
    const int r = libusb_claim_interface(match->handle, found->interface);
    if (r == LIBUSB_ERROR_BUSY) {
      libusb_close(match->handle);
      busy_owner = claimed_by(match->info);
      return in_use_message("usb:" + to_string(selector), *busy_owner, kBusyAdvice);
    }
    if (r != 0) {
      libusb_close(match->handle);
      return usb_error("cannot claim interface " + std::to_string(found->interface) + " of " +
                           to_string(selector) + " (is another program using it?)",
                       r);
    }
    handle = match->handle;
    ep = *found;
    info = match->info;
    return {};
  }

  std::mutex reconnect_mutex;
  // Called when the device is not open: waits for a hotplug arrival (where libusb has hotplug
  // events) and rescans with a fresh context at most every rescan_interval (libusb's device list
  // only changes through hotplug events, which a system without udevd never delivers).
  bool reconnect(Duration timeout) {
    std::lock_guard reconnect_lock{reconnect_mutex};
    if (hotplug) {
      const Deadline deadline{timeout};
      while (!arrived.load() && !deadline.expired()) {
        const auto us = std::chrono::duration_cast<std::chrono::microseconds>(deadline.remaining());
        timeval tv{static_cast<time_t>(us.count() / 1'000'000),
                   static_cast<suseconds_t>(us.count() % 1'000'000)};
        libusb_handle_events_timeout_completed(ctx, &tv, nullptr);
      }
      if (arrived.exchange(false)) {
        std::unique_lock lock{mutex};
        if (handle != nullptr || try_open(nullptr).empty()) return true;
      }
    }
    if (SteadyClock::now() - last_scan < options.rescan_interval) return false;
    stop_context();
    if (!start_context().empty()) return false;
    std::unique_lock lock{mutex};
    return handle != nullptr || try_open(nullptr).empty();
  }

  std::string start_context();
  void stop_context() {
    if (hotplug) libusb_hotplug_deregister_callback(ctx, hotplug_handle);
    hotplug = false;
    if (ctx != nullptr) libusb_exit(ctx);
    ctx = nullptr;
  }
};

namespace {

int on_hotplug(libusb_context*, libusb_device*, libusb_hotplug_event event, void* user) {
  if (event == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED)
    static_cast<std::atomic<bool>*>(user)->store(true);
  return 0;
}

}  // namespace

std::string UsbTransport::Impl::start_context() {
  const int r = libusb_init(&ctx);
  if (r != 0) {
    ctx = nullptr;
    return usb_error("libusb_init", r);
  }
  if (libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG) != 0) {
    hotplug = libusb_hotplug_register_callback(
                  ctx, LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED, LIBUSB_HOTPLUG_NO_FLAGS,
                  selector.vendor_id, selector.product_id, LIBUSB_HOTPLUG_MATCH_ANY, on_hotplug,
                  &arrived, &hotplug_handle) == LIBUSB_SUCCESS;
  }
  return {};
}

UsbTransport::UsbTransport(std::unique_ptr<Impl> impl) : impl_{std::move(impl)} {}
UsbTransport::~UsbTransport() = default;

std::unique_ptr<UsbTransport> UsbTransport::open(const UsbSelector& selector, UsbOptions options) {
  auto impl = std::make_unique<Impl>();
  impl->selector = selector;
  impl->options = options;
  if (const auto failure = impl->start_context(); !failure.empty()) throw LinkError{failure};
  std::vector<UsbDeviceInfo> seen;
  {
    std::unique_lock lock{impl->mutex};
    const auto failure = impl->try_open(&seen);
    if (!failure.empty() && impl->busy_owner) throw LinkBusyError{failure, *impl->busy_owner};
    if (!failure.empty()) {
      std::string text = failure;
      if (!selector.serial.empty()) {
        const auto others = list_usb_devices({selector.vendor_id, selector.product_id, {}});
        if (!others.empty()) {
          text += "; devices with these ids have serial numbers:";
          for (const auto& d : others)
            text += " '" + d.serial + "'";
        }
      }
      throw LinkError{text};
    }
  }
  return std::unique_ptr<UsbTransport>{new UsbTransport{std::move(impl)}};
}

std::string UsbTransport::name() const {
  return "usb:" + to_string(impl_->selector);
}

bool UsbTransport::connected() const {
  std::shared_lock lock{impl_->mutex};
  return impl_->handle != nullptr;
}

bool UsbTransport::hotplug_supported() const {
  return impl_->hotplug;
}

namespace {

bool is_gone(int code) {
  return code == LIBUSB_ERROR_NO_DEVICE || code == LIBUSB_ERROR_IO ||
         code == LIBUSB_ERROR_NOT_FOUND;
}

}  // namespace

IoResult UsbTransport::write(std::span<const std::uint8_t> bytes, Duration timeout) {
  const Deadline deadline{timeout};
  if (!connected()) {
    if (!impl_->reconnect(timeout)) return {IoStatus::disconnected, 0};
    update_stats([](LinkStats& s) { ++s.reconnects; });
    push_event({LinkEvent::Kind::reconnected, BusState::error_active, name(), {}});
  }
  std::size_t done = 0;
  int code = 0;
  {
    std::shared_lock lock{impl_->mutex};
    if (impl_->handle == nullptr) return {IoStatus::disconnected, 0};
    auto* data = const_cast<std::uint8_t*>(bytes.data());  // libusb's API is not const-correct
    int moved = 0;
    const auto ms = static_cast<unsigned>(std::max(deadline.poll_ms(), 1));
    code = libusb_bulk_transfer(impl_->handle, impl_->ep.out, data, static_cast<int>(bytes.size()),
                                &moved, ms);
    done = static_cast<std::size_t>(std::max(moved, 0));
    // A transfer that is a whole number of packets ends with a zero-length packet, so that the
    // device's read completes now rather than when more bytes arrive.
    if (code == 0 && !bytes.empty() && bytes.size() % impl_->ep.out_packet == 0) {
      int zlp = 0;
      code = libusb_bulk_transfer(impl_->handle, impl_->ep.out, data, 0, &zlp,
                                  static_cast<unsigned>(std::max(deadline.poll_ms(), 1)));
    }
  }
  update_stats([&](LinkStats& s) { s.bytes_sent += done; });
  if (code == 0) return {IoStatus::ok, done};
  if (code == LIBUSB_ERROR_TIMEOUT) return {IoStatus::timeout, done};
  set_last_error(usb_error("bulk OUT on " + name(), code));
  if (is_gone(code)) {
    impl_->close_device();
    update_stats([](LinkStats& s) { ++s.disconnects; });
    push_event({LinkEvent::Kind::disconnected, BusState::error_active, last_error(), {}});
    return {IoStatus::disconnected, done};
  }
  return {IoStatus::error, done};
}

IoResult UsbTransport::read(std::span<std::uint8_t> buffer, Duration timeout) {
  if (buffer.empty()) return {IoStatus::ok, 0};
  std::lock_guard in_lock{impl_->in_mutex};
  auto& pending = impl_->in_buffer;
  if (impl_->in_pos < pending.size()) {
    const std::size_t n = std::min(buffer.size(), pending.size() - impl_->in_pos);
    std::copy_n(pending.begin() + static_cast<std::ptrdiff_t>(impl_->in_pos), n, buffer.begin());
    impl_->in_pos += n;
    return {IoStatus::ok, n};
  }
  const Deadline deadline{timeout};
  if (!connected()) {
    if (!impl_->reconnect(timeout)) return {IoStatus::disconnected, 0};
    update_stats([](LinkStats& s) { ++s.reconnects; });
    push_event({LinkEvent::Kind::reconnected, BusState::error_active, name(), {}});
  }
  int code = 0;
  int moved = 0;
  {
    std::shared_lock lock{impl_->mutex};
    if (impl_->handle == nullptr) return {IoStatus::disconnected, 0};
    // Read whole packets into our own buffer: a device that sends more than the caller asked for
    // must not overflow the transfer.
    pending.resize(16384);
    code = libusb_bulk_transfer(impl_->handle, impl_->ep.in, pending.data(),
                                static_cast<int>(pending.size()), &moved,
                                static_cast<unsigned>(std::max(deadline.poll_ms(), 1)));
  }
  pending.resize(static_cast<std::size_t>(std::max(moved, 0)));
  impl_->in_pos = 0;
  if (moved > 0) {
    update_stats([&](LinkStats& s) { s.bytes_received += static_cast<std::size_t>(moved); });
    const std::size_t n = std::min(buffer.size(), pending.size());
    std::copy_n(pending.begin(), n, buffer.begin());
    impl_->in_pos = n;
    return {IoStatus::ok, n};
  }
  if (code == 0 || code == LIBUSB_ERROR_TIMEOUT) return {IoStatus::timeout, 0};
  set_last_error(usb_error("bulk IN on " + name(), code));
  if (is_gone(code)) {
    impl_->close_device();
    update_stats([](LinkStats& s) { ++s.disconnects; });
    push_event({LinkEvent::Kind::disconnected, BusState::error_active, last_error(), {}});
    return {IoStatus::disconnected, 0};
  }
  return {IoStatus::error, 0};
}

}  // namespace vergence::transport

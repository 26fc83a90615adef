#include "vergence/transport/functionfs.hpp"

#include <endian.h>
#include <fcntl.h>
#include <linux/aio_abi.h>
#include <linux/usb/ch9.h>
#include <linux/usb/functionfs.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <ctime>
#include <mutex>
#include <thread>
#include <vector>

namespace vergence::transport {
namespace {

// Linux AIO through its system calls (glibc has no wrappers; libaio would be one more package).
int io_setup_(unsigned n, aio_context_t* ctx) {
  return static_cast<int>(syscall(SYS_io_setup, n, ctx));
}
int io_destroy_(aio_context_t ctx) {
  return static_cast<int>(syscall(SYS_io_destroy, ctx));
}
int io_submit_(aio_context_t ctx, long n, iocb** cbs) {
  return static_cast<int>(syscall(SYS_io_submit, ctx, n, cbs));
}
int io_getevents_(aio_context_t ctx, long min, long max, io_event* events, timespec* timeout) {
  return static_cast<int>(syscall(SYS_io_getevents, ctx, min, max, events, timeout));
}

// Descriptors of the function: one vendor interface, bulk OUT ep1 and bulk IN ep2, at full
// speed (64-byte packets) and high speed (512-byte packets).
struct [[gnu::packed]] EndpointDescriptor {
  std::uint8_t bLength;
  std::uint8_t bDescriptorType;
  std::uint8_t bEndpointAddress;
  std::uint8_t bmAttributes;
  std::uint16_t wMaxPacketSize;
  std::uint8_t bInterval;
};
struct [[gnu::packed]] SpeedDescriptors {
  usb_interface_descriptor interface;
  EndpointDescriptor out;
  EndpointDescriptor in;
};
struct [[gnu::packed]] Descriptors {
  usb_functionfs_descs_head_v2 head;
  std::uint32_t fs_count;
  std::uint32_t hs_count;
  SpeedDescriptors fs;
  SpeedDescriptors hs;
};

SpeedDescriptors speed_descriptors(std::uint16_t max_packet) {
  SpeedDescriptors d{};
  d.interface.bLength = USB_DT_INTERFACE_SIZE;
  d.interface.bDescriptorType = USB_DT_INTERFACE;
  d.interface.bNumEndpoints = 2;
  d.interface.bInterfaceClass = USB_CLASS_VENDOR_SPEC;
  d.interface.iInterface = 1;
  d.out = {USB_DT_ENDPOINT_SIZE,   USB_DT_ENDPOINT,     1 | USB_DIR_OUT,
           USB_ENDPOINT_XFER_BULK, htole16(max_packet), 0};
  d.in = {USB_DT_ENDPOINT_SIZE,   USB_DT_ENDPOINT,     2 | USB_DIR_IN,
          USB_ENDPOINT_XFER_BULK, htole16(max_packet), 0};
  return d;
}

constexpr std::uint64_t kReadTag = 1;
constexpr std::uint64_t kWriteTag = 2;
constexpr std::size_t kReadSize = 16384;    // a multiple of both packet sizes
constexpr std::size_t kWriteChunk = 16383;  // never a multiple of 64: every IN transfer ends short

}  // namespace

struct FunctionFsDevice::Impl {
  std::string dir;
  FunctionFsOptions options;
  int ep0 = -1;
  int ep_out = -1;
  int ep_in = -1;
  int event_fd = -1;
  aio_context_t aio = 0;

  int kick_fd = -1;  // wakes the I/O thread: new bytes to send, or stop
  std::thread io_thread;
  bool stop = false;

  // The I/O thread owns ep0 and the AIO context; callers meet it on these.
  std::mutex mutex;
  std::condition_variable changed;  // data arrived, bytes were sent, or the host came or went
  bool enabled = false;

  std::vector<std::uint8_t> read_buffer = std::vector<std::uint8_t>(kReadSize);
  iocb read_cb{};
  bool read_in_flight = false;
  std::vector<std::uint8_t> rx;  // completed OUT data not yet handed to the caller
  std::size_t rx_pos = 0;

  std::vector<std::uint8_t> write_buffer;  // the IN transfer in flight
  iocb write_cb{};
  bool write_in_flight = false;
  std::vector<std::uint8_t> tx;  // accepted bytes waiting for the next IN transfer
  bool submit_refused = false;   // io_submit refused a transfer in this pass

  ~Impl() {
    if (io_thread.joinable()) {
      {
        std::lock_guard lock{mutex};
        stop = true;
      }
      kick();
      io_thread.join();
    }
    if (aio != 0) io_destroy_(aio);  // cancels and waits for the transfers in flight
    for (int fd : {ep_in, ep_out, ep0, event_fd, kick_fd})
      if (fd >= 0) ::close(fd);
  }

  void drain_ep0() {
    usb_functionfs_event events[4];
    for (;;) {
      const auto n = ::read(ep0, events, sizeof events);
      if (n <= 0) return;
      for (std::size_t i = 0; i < static_cast<std::size_t>(n) / sizeof events[0]; ++i) {
        switch (events[i].type) {
          case FUNCTIONFS_ENABLE:
            enabled = true;
            break;
          case FUNCTIONFS_DISABLE:
          case FUNCTIONFS_UNBIND:
          case FUNCTIONFS_SUSPEND:
            enabled = events[i].type == FUNCTIONFS_SUSPEND && enabled;
            break;
          case FUNCTIONFS_SETUP:
            // No class or vendor control requests are defined: stall by a zero-length transfer
            // in the wrong direction, as the FunctionFS documentation prescribes.
            if ((events[i].u.setup.bRequestType & USB_DIR_IN) != 0) {
              [[maybe_unused]] auto r = ::write(ep0, nullptr, 0);
            } else {
              [[maybe_unused]] auto r = ::read(ep0, nullptr, 0);
            }
            break;
          default:
            break;
        }
      }
    }
  }

  void submit_read() {
    if (read_in_flight || !enabled) return;
    read_cb = iocb{};
    read_cb.aio_data = kReadTag;
    read_cb.aio_lio_opcode = IOCB_CMD_PREAD;
    read_cb.aio_fildes = static_cast<std::uint32_t>(ep_out);
    read_cb.aio_buf = reinterpret_cast<std::uint64_t>(read_buffer.data());
    read_cb.aio_nbytes = read_buffer.size();
    read_cb.aio_flags = IOCB_FLAG_RESFD;
    read_cb.aio_resfd = static_cast<std::uint32_t>(event_fd);
    iocb* list[1] = {&read_cb};
    read_in_flight = io_submit_(aio, 1, list) == 1;
    if (!read_in_flight) submit_refused = true;
  }

  void submit_write() {
    if (write_in_flight || !enabled || tx.empty()) return;
    std::size_t n = std::min(tx.size(), kWriteChunk);
    // A transfer of whole packets would leave the host's read waiting for more: hold its last
    // byte back for the next transfer so that this one ends with a short packet.
    if (n > 1 && n % 64 == 0) --n;
    write_buffer.assign(tx.begin(), tx.begin() + static_cast<std::ptrdiff_t>(n));
    write_cb = iocb{};
    write_cb.aio_data = kWriteTag;
    write_cb.aio_lio_opcode = IOCB_CMD_PWRITE;
    write_cb.aio_fildes = static_cast<std::uint32_t>(ep_in);
    write_cb.aio_buf = reinterpret_cast<std::uint64_t>(write_buffer.data());
    write_cb.aio_nbytes = n;
    write_cb.aio_flags = IOCB_FLAG_RESFD;
    write_cb.aio_resfd = static_cast<std::uint32_t>(event_fd);
    iocb* list[1] = {&write_cb};
    write_in_flight = io_submit_(aio, 1, list) == 1;
    if (!write_in_flight) submit_refused = true;
  }

  // Collects finished transfers without waiting.
  void reap() {
    std::uint64_t count = 0;
    [[maybe_unused]] auto r = ::read(event_fd, &count, sizeof count);
    io_event done[2];
    timespec zero{0, 0};
    const int n = io_getevents_(aio, 0, 2, done, &zero);
    for (int i = 0; i < n; ++i) {
      const auto result = static_cast<long long>(done[i].res);
      if (done[i].data == kReadTag) {
        read_in_flight = false;
        if (result > 0) {
          if (rx_pos >= rx.size()) {
            rx.clear();
            rx_pos = 0;
          }
          rx.insert(rx.end(), read_buffer.begin(), read_buffer.begin() + result);
        } else if (result < 0) {
          enabled = false;  // -ESHUTDOWN: the host went away
        }
      } else if (done[i].data == kWriteTag) {
        write_in_flight = false;
        if (result > 0) {
          tx.erase(tx.begin(), tx.begin() + result);
        } else if (result < 0) {
          enabled = false;
        }
      }
    }
  }

  void kick() {
    const std::uint64_t one = 1;
    [[maybe_unused]] auto r = ::write(kick_fd, &one, sizeof one);
  }

  // The I/O thread: waits on ep0 events, transfer completions and kicks.
  // A submission refused while the function is enabled (EAGAIN in the moment between an
  // unbind and its DISABLE event) is tried again after kRetryMs, unless an event comes first.
  void run() {
    constexpr int kRetryMs = 10;
    for (;;) {
      bool retry = false;
      {
        std::lock_guard lock{mutex};
        if (stop) return;
        std::uint64_t count = 0;
        [[maybe_unused]] auto r = ::read(kick_fd, &count, sizeof count);
        drain_ep0();
        reap();
        submit_refused = false;
        submit_read();
        submit_write();
        retry = submit_refused && enabled;
      }
      changed.notify_all();
      std::array<pollfd, 3> fds{{{ep0, POLLIN, 0}, {event_fd, POLLIN, 0}, {kick_fd, POLLIN, 0}}};
      ::poll(fds.data(), fds.size(), retry ? kRetryMs : -1);
    }
  }
};

FunctionFsDevice::FunctionFsDevice(std::unique_ptr<Impl> impl) : impl_{std::move(impl)} {}
FunctionFsDevice::~FunctionFsDevice() = default;

std::unique_ptr<FunctionFsDevice> FunctionFsDevice::open(const std::string& mount_dir,
                                                         const FunctionFsOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->dir = mount_dir;
  impl->options = options;
  impl->ep0 = ::open((mount_dir + "/ep0").c_str(), O_RDWR | O_CLOEXEC);
  if (impl->ep0 < 0)
    throw_errno("cannot open " + mount_dir + "/ep0 (is functionfs mounted there?)");

  Descriptors descs{};
  descs.head.magic = htole32(FUNCTIONFS_DESCRIPTORS_MAGIC_V2);
  descs.head.length = htole32(sizeof descs);
  descs.head.flags = htole32(FUNCTIONFS_HAS_FS_DESC | FUNCTIONFS_HAS_HS_DESC);
  descs.fs_count = htole32(3);
  descs.hs_count = htole32(3);
  descs.fs = speed_descriptors(64);
  descs.hs = speed_descriptors(512);
  if (::write(impl->ep0, &descs, sizeof descs) != static_cast<long>(sizeof descs))
    throw_errno("FunctionFS refused the descriptors on " + mount_dir + "/ep0");

  // Strings: one language (en-US), one string (the interface name).
  std::vector<std::uint8_t> strings(sizeof(usb_functionfs_strings_head) + 2 +
                                    options.interface_name.size() + 1);
  usb_functionfs_strings_head head{};
  head.magic = htole32(FUNCTIONFS_STRINGS_MAGIC);
  head.length = htole32(static_cast<std::uint32_t>(strings.size()));
  head.str_count = htole32(1);
  head.lang_count = htole32(1);
  std::memcpy(strings.data(), &head, sizeof head);
  const std::uint16_t lang = htole16(0x0409);
  std::memcpy(strings.data() + sizeof head, &lang, 2);
  std::memcpy(strings.data() + sizeof head + 2, options.interface_name.c_str(),
              options.interface_name.size() + 1);
  if (::write(impl->ep0, strings.data(), strings.size()) != static_cast<long>(strings.size()))
    throw_errno("FunctionFS refused the strings on " + mount_dir + "/ep0");

  const int flags = fcntl(impl->ep0, F_GETFL);
  fcntl(impl->ep0, F_SETFL, flags | O_NONBLOCK);
  // O_NONBLOCK matters for the AIO submissions: FunctionFS makes io_submit() on an endpoint
  // the host has not enabled (or an unbind has just disabled) sleep until it is enabled again,
  // and the I/O thread sleeps there holding its mutex, so nothing, not even the teardown after
  // SIGTERM, gets past it. Non-blocking, the submission fails with EAGAIN and is tried again
  // on the next ENABLE event.
  impl->ep_out = ::open((mount_dir + "/ep1").c_str(), O_RDWR | O_CLOEXEC | O_NONBLOCK);
  impl->ep_in = ::open((mount_dir + "/ep2").c_str(), O_RDWR | O_CLOEXEC | O_NONBLOCK);
  if (impl->ep_out < 0 || impl->ep_in < 0) throw_errno("cannot open " + mount_dir + "/ep1, ep2");
  impl->event_fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (impl->event_fd < 0) throw_errno("eventfd");
  impl->kick_fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (impl->kick_fd < 0) throw_errno("eventfd");
  if (io_setup_(4, &impl->aio) != 0) throw_errno("io_setup");
  impl->io_thread = std::thread{[raw = impl.get()] { raw->run(); }};
  return std::unique_ptr<FunctionFsDevice>{new FunctionFsDevice{std::move(impl)}};
}

std::string FunctionFsDevice::name() const {
  return "functionfs:" + impl_->dir;
}

bool FunctionFsDevice::enabled() {
  std::lock_guard lock{impl_->mutex};
  return impl_->enabled;
}

IoResult FunctionFsDevice::write(std::span<const std::uint8_t> bytes, Duration timeout) {
  auto& s = *impl_;
  const auto until = SteadyClock::now() + timeout;
  std::unique_lock lock{s.mutex};
  std::size_t done = 0;
  while (done < bytes.size()) {
    const std::size_t room = s.options.max_pending_write_bytes -
                             std::min(s.tx.size(), s.options.max_pending_write_bytes);
    if (!s.enabled) break;  // no host: nothing to wait for (read() waits for one to come)
    if (room > 0) {
      const std::size_t n = std::min(room, bytes.size() - done);
      const auto first = bytes.begin() + static_cast<std::ptrdiff_t>(done);
      s.tx.insert(s.tx.end(), first, first + static_cast<std::ptrdiff_t>(n));
      done += n;
      s.kick();
      continue;
    }
    if (s.changed.wait_until(lock, until) == std::cv_status::timeout) break;
  }
  const IoStatus status = done == bytes.size() ? IoStatus::ok
                          : s.enabled          ? IoStatus::timeout
                                               : IoStatus::disconnected;
  lock.unlock();
  update_stats([&](LinkStats& st) { st.bytes_sent += done; });
  return {status, done};
}

IoResult FunctionFsDevice::read(std::span<std::uint8_t> buffer, Duration timeout) {
  if (buffer.empty()) return {IoStatus::ok, 0};
  auto& s = *impl_;
  std::unique_lock lock{s.mutex};
  const bool ready = s.changed.wait_for(lock, timeout, [&] { return s.rx_pos < s.rx.size(); });
  if (!ready) return {s.enabled ? IoStatus::timeout : IoStatus::disconnected, 0};
  const std::size_t n = std::min(buffer.size(), s.rx.size() - s.rx_pos);
  std::copy_n(s.rx.begin() + static_cast<std::ptrdiff_t>(s.rx_pos), n, buffer.begin());
  s.rx_pos += n;
  lock.unlock();
  update_stats([&](LinkStats& st) { st.bytes_received += n; });
  return {IoStatus::ok, n};
}

}  // namespace vergence::transport

#include "qemu_target.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>

namespace vergence::pil {
namespace {

int connect_unix(const std::string& path, std::chrono::milliseconds wait) {
  const auto deadline = std::chrono::steady_clock::now() + wait;
  while (std::chrono::steady_clock::now() < deadline) {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) return fd;
    ::close(fd);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

bool send_all(int fd, std::span<const std::uint8_t> bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

QemuTarget::QemuTarget(QemuOptions options) : options_(std::move(options)) {}

QemuTarget::~QemuTarget() {
  stop();
}

std::string QemuTarget::start() {
  const std::string host_sock = options_.work_dir + "/host.sock";
  const std::string plant_sock = options_.work_dir + "/plant.sock";
  ::unlink(host_sock.c_str());
  ::unlink(plant_sock.c_str());
  std::vector<std::string> args = {
      "qemu-system-arm",
      "-M",
      "netduinoplus2",
      "-kernel",
      options_.kernel_elf,
      "-display",
      "none",
      "-monitor",
      "none",
      "-icount",
      "shift=0,sleep=off",
      "-chardev",
      "socket,id=host,path=" + host_sock + ",server=on,wait=on",
      "-serial",
      "chardev:host",
      "-chardev",
      "socket,id=plant,path=" + plant_sock + ",server=on,wait=on",
      "-serial",
      "chardev:plant",
      "-d",
      options_.plugin.empty() ? "guest_errors" : "plugin,guest_errors"};
  // QEMU's flash reads 0x00 where nothing was loaded; a real part's is erased (0xFF). The
  // parameter sectors are loaded erased so the core starts from its defaults, as on a new board.
  const std::string erased = options_.work_dir + "/erased-params.bin";
  {
    const int fd = ::open(erased.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) return "cannot write " + erased;
    const std::vector<std::uint8_t> ff(32 * 1024, 0xFF);
    const bool ok = ::write(fd, ff.data(), ff.size()) == static_cast<ssize_t>(ff.size());
    ::close(fd);
    if (!ok) return "cannot write " + erased;
  }
  args.push_back("-device");
  args.push_back("loader,file=" + erased + ",addr=" + std::to_string(0x0800'8000u) +
                 ",force-raw=on");
  if (!options_.app_bin.empty()) {
    args.push_back("-device");
    args.push_back("loader,file=" + options_.app_bin +
                   ",addr=" + std::to_string(options_.app_address) + ",force-raw=on");
  }
  if (!options_.plugin.empty()) {
    args.insert(args.end(), {"-plugin", options_.plugin});
  }
  const std::string log = log_path();
  pid_ = ::fork();
  if (pid_ < 0) return std::string("fork failed: ") + std::strerror(errno);
  if (pid_ == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    std::vector<char*> argv;
    for (auto& a : args)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  host_fd_ = connect_unix(host_sock, std::chrono::seconds(10));
  if (host_fd_ < 0)
    return "cannot connect to QEMU's USART1 socket " + host_sock + " (see " + log + ")";
  plant_fd_ = connect_unix(plant_sock, std::chrono::seconds(10));
  if (plant_fd_ < 0)
    return "cannot connect to QEMU's USART2 socket " + plant_sock + " (see " + log + ")";
  return {};
}

void QemuTarget::stop() {
  if (host_fd_ >= 0) ::close(host_fd_);
  if (plant_fd_ >= 0) ::close(plant_fd_);
  host_fd_ = plant_fd_ = -1;
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 100; ++i) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
}

bool QemuTarget::send_host(std::span<const std::uint8_t> bytes) {
  return send_all(host_fd_, bytes);
}
bool QemuTarget::send_plant(std::span<const std::uint8_t> bytes) {
  return send_all(plant_fd_, bytes);
}

std::vector<std::uint8_t> QemuTarget::receive_host(std::chrono::milliseconds wait) {
  std::vector<std::uint8_t> out;
  pollfd p{host_fd_, POLLIN, 0};
  int timeout = static_cast<int>(wait.count());
  while (::poll(&p, 1, timeout) > 0 && (p.revents & POLLIN) != 0) {
    std::uint8_t buf[4096];
    const ssize_t n = ::recv(host_fd_, buf, sizeof buf, 0);
    if (n <= 0) break;
    out.insert(out.end(), buf, buf + n);
    timeout = 0;
  }
  return out;
}

std::vector<std::uint8_t> QemuTarget::receive_plant(std::size_t n, std::chrono::milliseconds wait) {
  std::vector<std::uint8_t> out;
  const auto deadline = std::chrono::steady_clock::now() + wait;
  while (out.size() < n) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd p{plant_fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) break;
    std::uint8_t buf[256];
    const ssize_t r = ::recv(plant_fd_, buf, std::min(sizeof buf, n - out.size()), 0);
    if (r <= 0) break;
    out.insert(out.end(), buf, buf + r);
  }
  return out;
}

}  // namespace vergence::pil

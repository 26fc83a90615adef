#include "vergence/transport/owner_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <utility>

namespace vergence::transport {
namespace {

namespace fs = std::filesystem;

bool shared_sticky(const fs::path& dir) {
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return false;
  return (st.st_mode & S_IWOTH) != 0 && (st.st_mode & S_ISVTX) != 0;
}

// A key may name an interface given by the user: keep it to one safe file name.
std::string file_name_part(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '-' || c == '_' || c == '.';
    out += safe ? c : '_';
  }
  return out;
}

std::optional<int> parse_pid(const std::string& text) {
  int pid = 0;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, pid);
  if (ec != std::errc{} || ptr != end || pid <= 0) return std::nullopt;
  return pid;
}

// The pid and command line the owner wrote into its lock file.
std::pair<int, std::string> recorded_owner(int fd) {
  std::string text(512, '\0');
  const auto n = ::pread(fd, text.data(), text.size(), 0);
  text.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  const auto eol = text.find('\n');
  const auto pid = parse_pid(text.substr(0, eol));
  std::string command;
  if (eol != std::string::npos) {
    command = text.substr(eol + 1);
    if (const auto end = command.find('\n'); end != std::string::npos) command.resize(end);
  }
  return {pid.value_or(0), command};
}

// A process's command line with the program by its base name ("vergence head monitor ..."), or
// "" when it cannot be read (gone, or hidden by hidepid).
std::string command_line(int pid) {
  std::ifstream in{"/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary};
  const std::string raw{std::istreambuf_iterator<char>{in}, {}};
  std::string command;
  std::size_t start = 0;
  while (start < raw.size()) {
    auto end = raw.find('\0', start);
    if (end == std::string::npos) end = raw.size();
    std::string arg = raw.substr(start, end - start);
    if (command.empty()) arg = fs::path{arg}.filename().string();
    if (!command.empty()) command += ' ';
    command += arg;
    start = end + 1;
  }
  constexpr std::size_t kLongest = 160;
  if (command.size() > kLongest) command = command.substr(0, kLongest - 3) + "...";
  return command;
}

void write_owner(int fd) {
  const std::string text =
      std::to_string(static_cast<long>(::getpid())) + "\n" + command_line(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0) return;  // a read-only lock file: /proc/locks still names us
  [[maybe_unused]] const auto n = ::pwrite(fd, text.data(), text.size(), 0);
}

// Opens (or creates, readable and writable by every user so that whoever locks it next can
// record itself) the lock file. O_NOFOLLOW: the directory is shared.
int open_lock_file(const fs::path& path) {
  for (;;) {
    int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC | O_NOFOLLOW | O_NOCTTY);
    if (fd < 0 && errno == EACCES) fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd >= 0 || errno != ENOENT) return fd;
    fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0666);
    if (fd >= 0) {
      ::fchmod(fd, 0666);  // whatever the umask
      return fd;
    }
    if (errno != EEXIST) return fd;  // else another program made it just now: open that one
  }
}

}  // namespace

fs::path default_lock_directory() {
  if (shared_sticky("/run/lock")) return "/run/lock";
  return "/tmp";
}

std::string serial_lock_key(dev_t device) {
  return "vergence-serial-" + std::to_string(major(device)) + "-" + std::to_string(minor(device));
}

std::string can_lock_key(const std::string& interface, std::uint8_t node_id) {
  return "vergence-can-" + file_name_part(interface) + "-node-" + std::to_string(node_id);
}

OwnerLock::OwnerLock(OwnerLock&& other) noexcept
    : fd_{std::exchange(other.fd_, -1)}, path_{std::move(other.path_)} {}

OwnerLock& OwnerLock::operator=(OwnerLock&& other) noexcept {
  if (this != &other) {
    release();
    fd_ = std::exchange(other.fd_, -1);
    path_ = std::move(other.path_);
  }
  return *this;
}

OwnerLock::~OwnerLock() {
  release();
}

void OwnerLock::release() {
  if (fd_ < 0) return;
  // Unlinked while still locked: a program that opened the old file before this finds, once it
  // has the lock, that the path no longer leads to it and starts again (acquire).
  ::unlink(path_.c_str());
  ::close(fd_);
  fd_ = -1;
}

OwnerLock OwnerLock::acquire(const std::string& key, const std::string& link,
                             const std::string& advice, const fs::path& directory) {
  const fs::path path = directory / (key + ".lock");
  for (;;) {
    const int fd = open_lock_file(path);
    if (fd < 0)
      throw_errno("cannot open the lock file " + path.string() + " of " + link +
                  " (is the directory writable?)");
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      if (e == EINTR) {
        ::close(fd);
        continue;
      }
      if (e != EWOULDBLOCK) {
        errno = e;
        const auto text = errno_text("cannot lock " + path.string() + " for " + link);
        ::close(fd);
        throw LinkError{text};
      }
      struct stat st {};
      std::optional<int> holder;
      if (::fstat(fd, &st) == 0) holder = flock_holder(st.st_dev, st.st_ino);
      const auto [recorded_pid, recorded_command] = recorded_owner(fd);
      ::close(fd);
      const int pid = holder.value_or(recorded_pid);
      throw LinkBusyError{
          in_use_message(link, pid, advice, pid == recorded_pid ? recorded_command : ""), pid};
    }
    // The previous owner may have removed the file between our open and our lock.
    struct stat mine {};
    struct stat now {};
    if (::fstat(fd, &mine) != 0 || ::stat(path.c_str(), &now) != 0 || mine.st_ino != now.st_ino ||
        mine.st_dev != now.st_dev) {
      ::close(fd);
      continue;
    }
    write_owner(fd);
    OwnerLock lock;
    lock.fd_ = fd;
    lock.path_ = path;
    return lock;
  }
}

std::optional<int> flock_holder(dev_t file_device, ino_t inode) {
  // Lines such as "1: FLOCK  ADVISORY  WRITE 1234 00:1a:5678 0 EOF"; "1: -> FLOCK ..." are
  // waiters, not holders.
  std::ifstream locks{"/proc/locks"};
  std::string line;
  while (std::getline(locks, line)) {
    std::istringstream words{line};
    std::string number, type, mode, access, pid_text, where;
    if (!(words >> number >> type >> mode >> access >> pid_text >> where)) continue;
    if (type != "FLOCK") continue;
    unsigned maj = 0;
    unsigned min = 0;
    unsigned long ino = 0;
    if (std::sscanf(where.c_str(), "%x:%x:%lu", &maj, &min, &ino) != 3) continue;
    if (maj != major(file_device) || min != minor(file_device) || ino != inode) continue;
    if (const auto pid = parse_pid(pid_text)) return pid;
  }
  return std::nullopt;
}

std::string describe_process(int pid) {
  const std::string command = command_line(pid);
  const std::string id = std::to_string(pid);
  return command.empty() ? id : id + " (" + command + ")";
}

std::vector<int> processes_with_open(const std::string& path) {
  std::vector<int> pids;
  const int self = static_cast<int>(::getpid());
  std::error_code ec;
  for (const auto& process : fs::directory_iterator{"/proc", ec}) {
    const auto pid = parse_pid(process.path().filename().string());
    if (!pid || *pid == self) continue;
    std::error_code fd_ec;
    for (const auto& fd : fs::directory_iterator{process.path() / "fd", fd_ec}) {
      std::error_code link_ec;
      if (fs::read_symlink(fd.path(), link_ec) == path && !link_ec) {
        pids.push_back(*pid);
        break;
      }
    }
  }
  return pids;
}

std::string in_use_message(const std::string& link, int owner_pid, const std::string& advice,
                           const std::string& recorded_command) {
  std::string owner;
  if (owner_pid <= 0) {
    owner = "another program (its pid is not visible to this user)";
  } else {
    owner = "pid " + describe_process(owner_pid);
    if (owner.find(" (") == std::string::npos && !recorded_command.empty())
      owner += " (" + recorded_command + ")";
  }
  return link + " is in use by " + owner + ": " + advice;
}

}  // namespace vergence::transport

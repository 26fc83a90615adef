// One owner per link. Two programs on one serial line, or on one CAN node, steal each other's
// frames; so a program that opens a link first takes its owner lock, and a second one is refused
// with a message that names the first (its pid and command line).
//
// A lock is an flock(2) on a small file in a directory that every user shares (/run/lock, or
// /tmp where /run/lock is not open to all), named by a key that identifies the link: the device
// number of a serial line (so /dev/ttyACM0 and a /dev/serial/by-id link to it are one line), or
// the interface and node id of a CAN node. The kernel drops an flock when its holder exits or is
// killed, so a crash never leaves a link locked; the file holds the owner's pid and command line
// for the message, and is removed on a clean release.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "vergence/transport/error.hpp"

namespace vergence::transport {

// The link is in use by another program. what() names it and says what to do.
class LinkBusyError : public LinkError {
 public:
  LinkBusyError(const std::string& message, int owner_pid)
      : LinkError{message}, owner_pid_{owner_pid} {}
  // The owner's pid, or 0 when it is not visible to this process.
  int owner_pid() const { return owner_pid_; }

 private:
  int owner_pid_;
};

// The directory of the lock files: /run/lock if it is world-writable and sticky (as on Debian
// and Ubuntu), else /tmp — chosen by the directory's mode, not by the caller's rights, so that
// every user picks the same one and sees the others' locks.
std::filesystem::path default_lock_directory();

// Lock keys (file names without the directory): "serial-136-3" for the character device 136:3,
// "can-vcan0-node-5" for node 5 on vcan0.
std::string serial_lock_key(dev_t device);
std::string can_lock_key(const std::string& interface, std::uint8_t node_id);

class OwnerLock {
 public:
  OwnerLock() = default;
  OwnerLock(OwnerLock&& other) noexcept;
  OwnerLock& operator=(OwnerLock&& other) noexcept;
  OwnerLock(const OwnerLock&) = delete;
  OwnerLock& operator=(const OwnerLock&) = delete;
  ~OwnerLock();

  // Takes the lock `key` in `directory`. `link` names the link in messages ("serial:/dev/pts/3")
  // and `advice` says what to do instead ("stop it or pass another device"). Throws
  // LinkBusyError naming the owner when another open file holds it (also one of this process),
  // LinkError when the lock file cannot be made.
  static OwnerLock acquire(const std::string& key, const std::string& link,
                           const std::string& advice,
                           const std::filesystem::path& directory = default_lock_directory());

  bool held() const { return fd_ >= 0; }
  const std::filesystem::path& path() const { return path_; }
  // Removes the lock file and drops the lock (the destructor does the same).
  void release();

 private:
  int fd_ = -1;
  std::filesystem::path path_;
};

// Who holds an flock on the file (st_dev, st_ino), from /proc/locks; nullopt if nobody does or
// the holder is not visible from this pid namespace.
std::optional<int> flock_holder(dev_t file_device, ino_t inode);

// "1234 (vergence head monitor --serial /dev/pts/3)": the pid and its command line (the program
// by its base name), or just the pid when its command line cannot be read.
std::string describe_process(int pid);

// The processes other than this one that have `path` open (from /proc/PID/fd; a process of
// another user is found only by root).
std::vector<int> processes_with_open(const std::string& path);

// "<link> is in use by pid 1234 (vergence head monitor ...): <advice>", or "... by another
// program ..." when the pid is 0.
std::string in_use_message(const std::string& link, int owner_pid, const std::string& advice,
                           const std::string& recorded_command = {});

}  // namespace vergence::transport

// A server of the Foxglove WebSocket protocol (foxglove.websocket.v1, the open spec of
// foxglove/ws-protocol), so that Foxglove, Lichtblick or any client of that protocol watches a
// run live: serverInfo, advertise of every channel with its ROS 2 schema (encoding "cdr",
// schemas "ros2msg"), subscribe and unsubscribe, and binary message data (docs/live.md).
//
// The robot never waits for a client: publish() hands the bytes to the server's own thread and
// returns. Each client has one slot per subscription holding the latest message not yet sent
// (a slow client sees fewer messages, never older ones), and its text messages (advertise,
// status) in a bounded queue; a client that takes nothing for stall_timeout_s is dropped.
// Garbage from a client — not a WebSocket, no foxglove subprotocol, bad JSON, unknown ops,
// binary frames, frames over max_frame_bytes — is answered with an HTTP error, a status
// message or a close, and the server goes on.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace vergence::live {

struct ServerOptions {
  std::string address = "127.0.0.1";  // loopback unless an address is given
  std::uint16_t port = 8765;          // 0: any free port (port() says which)
  std::string name = "vergence";      // serverInfo's name
  std::size_t max_clients = 32;
  std::size_t max_frame_bytes = 64 * 1024;  // a larger frame from a client closes it (1009)
  double stall_timeout_s = 10.0;            // a client that takes nothing this long is dropped
  std::size_t max_queued_text = 4096;       // text messages waiting for a client, at most
  // The protocol's "time" capability: the server says what time it is (a replay's recorded
  // time, broadcast_time()), and a client shows the data at that time.
  bool announce_time = false;
  // The dashboard's files (host/live/www): GET or HEAD of / serves index.html, of any other path
  // the regular file of that name under it (nothing outside it: 404). Empty: a plain text page
  // saying what this server is.
  std::filesystem::path www_root;
};

struct ServerStats {
  std::uint64_t connections = 0;        // WebSocket sessions accepted
  std::uint64_t http_requests = 0;      // plain HTTP requests answered
  std::uint64_t files_served = 0;       // dashboard files sent (GET or HEAD, 200)
  std::uint64_t refused = 0;            // connections refused (not foxglove, too many clients)
  std::uint64_t dropped_stalled = 0;    // clients dropped for taking nothing
  std::uint64_t status_errors = 0;      // status messages sent for a client's bad input
  std::uint64_t messages_sent = 0;      // message data frames written
  std::uint64_t messages_replaced = 0;  // messages a newer one replaced before it was sent
  std::size_t clients = 0;              // sessions now
  std::uint64_t accept_errors = 0;      // accepts that failed (no descriptor left: retried)
};

class ServerError;

// Where the dashboard's files are: $VERGENCE_WWW_DIR if set; else share/vergence/www beside the
// installed program (<dir of the executable>/../share/vergence/www) if it exists; else the
// source tree's host/live/www (a build that was not installed).
std::filesystem::path default_www_root();

// The file under `root` that an HTTP request target names ("/" → index.html; a query is
// ignored; %XX decoded), or empty when it names none: a ".." segment, a NUL or backslash, a
// target that is not an absolute path, or a path that is not a regular file under the root
// (symbolic links are followed only if they stay inside it).
std::filesystem::path resolve_www_file(const std::filesystem::path& root, std::string_view target);

// The Content-Type of a dashboard file by its extension (application/octet-stream if unknown).
std::string_view www_content_type(const std::filesystem::path& file);

// "[ADDR:]PORT" as ServerOptions (address 127.0.0.1 when none is given; port 0: any free one).
// ServerError naming the text when it is neither.
ServerOptions listen_options(std::string_view text);

class ServerError : public std::exception {
 public:
  explicit ServerError(std::string what) : what_(std::move(what)) {}
  const char* what() const noexcept override { return what_.c_str(); }

 private:
  std::string what_;
};

class Server {
 public:
  // Binds and listens (ServerError naming the address on failure) and serves on a thread of
  // its own until destroyed.
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  std::uint16_t port() const;
  const ServerOptions& options() const;

  // A channel, advertised to every client now and to each that connects later; its id. The
  // same topic again returns its id (its schema is the first one's). Thread-safe.
  std::uint32_t advertise(std::string_view topic, std::string_view schema_name,
                          std::string_view schema);
  // Whether any client subscribes to the channel now (a publisher may skip encoding).
  bool subscribed(std::uint32_t channel) const;
  // One message of a channel (its CDR bytes), stamped in nanoseconds. Thread-safe; returns at
  // once. With `latch`, the server keeps it and sends it to each later subscriber at once (a
  // run's info, the map: what a client joining late must see without waiting for the next).
  void publish(std::uint32_t channel, std::uint64_t stamp_ns,
               std::shared_ptr<const std::vector<std::uint8_t>> cdr, bool latch = false);

  // The time now (nanoseconds; with announce_time), to every client: its newest unsent time
  // is replaced, as a message is. Thread-safe.
  void broadcast_time(std::uint64_t stamp_ns);

  ServerStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vergence::live

// The headlink client: the host's side of a session with one head controller.
//   - connect(): Hello handshake with the protocol's version rules (a different major, or the
//     same version with a different schema hash, is refused with a message naming both sides'
//     versions and what to do);
//   - a heartbeat at the configured rate (the node quick-stops without it), the first sent by
//     connect() itself, so every command of the session reaches the node behind one; periodic
//     time sync (ClockSync: offset and drift of the node clock);
//   - commands, each answered by the node (Ack, SaccadePlanned, ParamValue) or failing with a
//     ClientError that says why;
//   - telemetry to subscribers, with gaps counted per stream by sequence number;
//   - a node reset (a Hello with a new boot counter) is detected and the session re-established.
// Two threads run while connected: the receiver and the heartbeat/time-sync ticker. Callbacks
// of subscribers run on the receiver thread.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "headlink/messages.hpp"
#include "vergence/link/clock_sync.hpp"
#include "vergence/transport/channel.hpp"

namespace vergence::link {

// The link library's one error family: `catch (const link::ClientError&)` sees every link
// failure. not_fitted and motion come from motion.hpp: an axis the head controller does not
// have, and an axis that did not get where it was sent (or stopped holding); invalid_file from
// params.hpp: a parameter file that cannot be used (its message names the file, the line and the
// key); update and interrupted from updater.hpp, thrown as its UpdateError and
// UpdateInterrupted (a firmware update that failed, or was stopped by its caller), for the
// callers that say more about those.
class ClientError : public std::runtime_error {
 public:
  enum class Kind {
    timeout,
    refused,
    version_mismatch,
    schema_mismatch,
    link,
    not_connected,
    not_fitted,
    motion,
    invalid_file,
    update,
    interrupted
  };
  ClientError(Kind kind, const std::string& text) : std::runtime_error{text}, kind_{kind} {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

struct ClientOptions {
  std::uint8_t node_id = headlink::kDefaultHeadNodeId;  // the head controller to talk to
  transport::Duration heartbeat_period = std::chrono::microseconds{headlink::kHeartbeatPeriodUs};
  transport::Duration time_sync_period = std::chrono::milliseconds{500};
  transport::Duration hello_timeout = std::chrono::seconds{2};
  transport::Duration hello_retry = std::chrono::milliseconds{200};
  transport::Duration command_timeout = std::chrono::milliseconds{500};
  // The node is considered lost when nothing arrived from it for this long; the client then
  // sends Hello until it answers (and re-establishes the session).
  transport::Duration offline_after = std::chrono::microseconds{headlink::kNodeOfflineAfterUs};
  bool heartbeat = true;  // false for a passive monitor that must not feed the watchdog
  // What the host says of itself in Hello.
  std::uint8_t software_major = 0;
  std::uint8_t software_minor = 1;
  std::uint8_t software_patch = 0;
};

// Receive statistics of one telemetry stream (by message id).
struct StreamStats {
  std::uint64_t received = 0;
  std::uint64_t lost = 0;   // messages missing by sequence number
  std::uint64_t gaps = 0;   // places where one or more were missing
  std::uint64_t stale = 0;  // duplicates or late arrivals
};

// Metadata handed with each telemetry message.
struct TelemetryMeta {
  transport::SteadyClock::time_point host_time{};  // arrival at the host
  std::uint32_t lost_before = 0;  // messages of this stream lost just before this one
  std::uint8_t source = 0;
};

struct SaccadePlan {
  std::uint32_t start_us = 0;     // node clock
  std::uint32_t duration_us = 0;  // until every axis has arrived
};

class Client {
 public:
  Client(transport::MessageChannel& channel, ClientOptions options = {});
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Handshakes and starts the session threads. Throws ClientError (timeout, version_mismatch,
  // schema_mismatch, link).
  void connect();
  void disconnect();
  bool connected() const { return running_.load(); }

  // The node's latest Hello (identity, firmware version, boot counter).
  headlink::Hello node_hello() const;
  // Asks the node for a fresh Hello and returns it (a Hello lost on the link would leave
  // node_hello() describing what ran before). Throws ClientError::timeout.
  headlink::Hello request_hello(transport::Duration timeout);
  std::uint64_t node_resets() const { return node_resets_.load(); }
  // Called on the receiver thread after a node reset was detected and the session restored.
  void on_node_reset(std::function<void(const headlink::Hello&)> callback);
  bool node_online() const;

  // ---- commands (throw ClientError::refused with the node's reason, or timeout) ----------
  void move_axis(headlink::AxisId axis, std::int32_t target, std::int32_t max_velocity = 0,
                 std::int32_t max_acceleration = 0);
  SaccadePlan saccade(std::uint8_t axis_mask,
                      const std::array<std::int32_t, headlink::kHeadAxisCount>& targets);
  void set_velocity(headlink::AxisId axis, std::int32_t velocity,
                    std::int32_t max_acceleration = 0);
  void quick_stop(std::uint8_t axis_mask = headlink::kAllAxes);
  void enable_axes(std::uint8_t axis_mask, bool enable);
  void home_axes(std::uint8_t axis_mask);
  void configure_telemetry(headlink::StreamId stream, std::uint16_t rate_hz);
  headlink::ParamValue param_get(std::uint16_t param_id);
  headlink::ParamValue param_set(std::uint16_t param_id, headlink::ParamType type,
                                 std::uint32_t raw);
  void param_save();
  void param_reset(std::uint16_t param_id = headlink::kAllParams);
  void fault_clear(std::uint16_t code = headlink::kAllFaults,
                   std::uint8_t axis = headlink::kNoAxis);

  // ---- bootloader (updater.hpp drives these) ------------------------------------------------
  // One boot_* step, answered by the node's BootAck (returned as it is, errors included; only a
  // missing answer throws ClientError::timeout). `timeout` 0 = the command timeout; erasing
  // flash takes seconds on the board.
  template <class BootStep>
  headlink::BootAck boot_step(BootStep step,
                              transport::Duration timeout = transport::Duration::zero());

  // ---- pipelined requests (the updater keeps several in flight) ------------------------------
  // Sends a request (BootWrite, ParamGet, ParamSet) with a fresh tag and returns the tag at
  // once; the reply is taken with await_reply(). Throws ClientError as a command would when the
  // request cannot be sent.
  template <class Request>
  std::uint16_t send_request(Request request);
  // The reply to a tag from send_request(), waiting up to `timeout`; nothing if none came (the
  // tag stays open: wait again or forget() it). A reply taken closes its tag.
  std::optional<transport::ReceivedMessage> await_reply(std::uint16_t tag,
                                                        transport::Duration timeout);
  // The first reply to any of `tags` (with its tag), waiting up to `timeout`; nothing if none
  // came. The tag whose reply is returned is closed, the others stay open.
  std::optional<std::pair<std::uint16_t, transport::ReceivedMessage>> await_any(
      const std::vector<std::uint16_t>& tags, transport::Duration timeout);
  // Gives up on a tag: a reply that still comes is dropped.
  void forget(std::uint16_t tag);

  // ---- telemetry ---------------------------------------------------------------------------
  // Subscribes to one node-to-host message type; returns an id for unsubscribe(). Callbacks run
  // on the receiver thread, one at a time.
  template <headlink::Message M>
  int subscribe(std::function<void(const M&, const TelemetryMeta&)> callback) {
    return add_subscriber(
        static_cast<std::uint8_t>(M::kInfo.id),
        [cb = std::move(callback)](const transport::ReceivedMessage& m, const TelemetryMeta& meta) {
          M decoded{};
          if (headlink::decode(m.payload, decoded) == headlink::Error::ok) cb(decoded, meta);
        });
  }
  // Once it returns, the callback is not running and never runs again (called from a callback,
  // it returns at once and the callbacks of the message being delivered still run), so a
  // callback may capture what the caller destroys right after.
  void unsubscribe(int id);
  StreamStats stream_stats(headlink::MessageId id) const;

  // ---- time ----------------------------------------------------------------------------------
  // A copy of the clock mapping (valid() once a time sync exchange completed).
  ClockSync clock_sync() const;
  // Blocks until `n` time sync exchanges completed since connect (or the timeout passes).
  bool wait_for_time_sync(std::size_t n, transport::Duration timeout);

  transport::MessageChannel& channel() { return channel_; }
  transport::Duration command_timeout() const { return options_.command_timeout; }

 private:
  using RawCallback = std::function<void(const transport::ReceivedMessage&, const TelemetryMeta&)>;
  int add_subscriber(std::uint8_t message_id, RawCallback callback);
  headlink::Hello make_hello() const;
  void check_hello(const headlink::Hello& hello) const;
  void receive_loop();
  // Heartbeats (the first due at `next_heartbeat`: connect() sent the one before), time syncs
  // and, while the node is lost, Hellos.
  void tick_loop(transport::SteadyClock::time_point next_heartbeat);
  void handle(const transport::ReceivedMessage& message);
  // Sends a command with a fresh tag and waits for the reply carrying that tag.
  template <headlink::Message Command>
  transport::ReceivedMessage request(Command command, const char* what,
                                     transport::Duration timeout = transport::Duration::zero());
  // Gives `request` a fresh tag, opens the tag and sends it; throws ClientError naming `what`
  // when it cannot be sent. The tag is returned open (request() and send_request() share it).
  template <class Request>
  std::uint16_t send_tagged(Request& request, const char* what);
  void expect_ack(const transport::ReceivedMessage& reply, const char* what) const;
  void send_or_throw(transport::IoStatus status, const char* what) const;

  transport::MessageChannel& channel_;
  ClientOptions options_;
  std::atomic<bool> running_{false};
  std::thread receiver_;
  std::thread ticker_;

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  headlink::Hello node_hello_{};
  bool have_hello_ = false;
  std::uint64_t hellos_received_ = 0;
  transport::SteadyClock::time_point last_rx_{};
  std::uint16_t next_tag_ = 1;
  std::map<std::uint16_t, std::optional<transport::ReceivedMessage>> pending_;
  std::map<int, std::pair<std::uint8_t, RawCallback>> subscribers_;
  std::recursive_mutex dispatch_mutex_;  // held while subscribers run (see unsubscribe)
  int next_subscriber_ = 1;
  std::map<std::uint8_t, SequenceTracker> trackers_;
  ClockSync clock_sync_;
  std::size_t time_syncs_ = 0;
  std::function<void(const headlink::Hello&)> on_reset_;
  std::string session_error_;
  std::atomic<std::uint64_t> node_resets_{0};
  bool stop_ = false;
};

// "not_homed" → "the axis is not homed (run `vergence head home`)": the node's refusal, for
// messages.
std::string describe_refusal(headlink::AckCode code);

}  // namespace vergence::link

#include "vergence/link/client.hpp"

#include <string>

namespace vergence::link {
namespace {

using headlink::MessageId;

template <class E>
std::string enum_name(E value) {
  const auto index = static_cast<std::size_t>(value);
  const auto& names = headlink::EnumTraits<E>::kNames;
  return index < names.size() ? std::string{names[index]} : "#" + std::to_string(index);
}

std::string version_text(const headlink::Hello& h) {
  return std::to_string(h.firmware_major) + "." + std::to_string(h.firmware_minor) + "." +
         std::to_string(h.firmware_patch);
}

// Messages that carry the tag of the command they answer, and where it is: every one of them
// starts with `tag` (u16, little-endian) on the wire.
bool is_reply(std::uint8_t id) {
  switch (static_cast<MessageId>(id)) {
    case MessageId::ack:
    case MessageId::saccade_planned:
    case MessageId::param_value:
    case MessageId::boot_ack:
      return true;
    default:
      return false;
  }
}

bool has_sequence(std::uint8_t id) {
  switch (static_cast<MessageId>(id)) {
    case MessageId::node_status:
    case MessageId::axis_states:
    case MessageId::axis_state:
    case MessageId::odometry:
    case MessageId::capture_event:
    case MessageId::fault_report:
      return true;
    default:
      return false;
  }
}

// Every periodic message has timestamp_us (u32) then seq (u16) first.
std::optional<std::uint16_t> sequence_of(const transport::ReceivedMessage& m) {
  if (!has_sequence(m.message_id) || m.payload.size() < 6) return std::nullopt;
  return static_cast<std::uint16_t>(m.payload[4] | (m.payload[5] << 8));
}

}  // namespace

std::string describe_refusal(headlink::AckCode code) {
  using headlink::AckCode;
  switch (code) {
    case AckCode::ok:
      return "ok";
    case AckCode::unknown_message:
      return "the head controller does not implement this command (update its firmware with "
             "`vergence head flash`)";
    case AckCode::bad_value:
      return "a value is outside what the head controller accepts";
    case AckCode::bad_axis:
      return "the axis is not fitted on this head controller";
    case AckCode::busy:
      return "the head controller is busy (homing or flashing); try again when it has finished";
    case AckCode::not_enabled:
      return "the axis is disabled (enable it first)";
    case AckCode::not_homed:
      return "the axis is not homed (run `vergence head home`)";
    case AckCode::out_of_limits:
      return "the target lies outside the axis' soft limits";
    case AckCode::faulted:
      return "a latched fault prevents it (see `vergence head faults`, then `--clear`)";
    case AckCode::safe_stop:
      return "the head controller is in safe stop (no heartbeat reached it)";
    case AckCode::decode_error:
      return "the head controller could not decode the command (protocol mismatch?)";
  }
  return "refused with code " + std::to_string(static_cast<int>(code));
}

Client::Client(transport::MessageChannel& channel, ClientOptions options)
    : channel_{channel}, options_{options} {}

Client::~Client() {
  disconnect();
}

headlink::Hello Client::make_hello() const {
  headlink::Hello h;
  h.schema_hash = headlink::kSchemaHash;
  h.firmware_major = options_.software_major;
  h.firmware_minor = options_.software_minor;
  h.firmware_patch = options_.software_patch;
  h.board_id = 0;  // host
  h.node_id = channel_.local_node();
  return h;
}

void Client::check_hello(const headlink::Hello& hello) const {
  const auto local = headlink::local_version();
  const auto peer = headlink::version_of(hello);
  const auto verdict = headlink::check_compatible(local, peer);
  if (verdict == headlink::Error::ok) return;
  const auto text = headlink::describe_mismatch(local, peer, "this host", "head controller");
  const std::string message = std::string{text.view()} + " (head controller firmware " +
                              version_text(hello) + ", node " + std::to_string(hello.node_id) + ")";
  throw ClientError{verdict == headlink::Error::schema_mismatch
                        ? ClientError::Kind::schema_mismatch
                        : ClientError::Kind::version_mismatch,
                    message};
}

void Client::send_or_throw(transport::IoStatus status, const char* what) const {
  if (status == transport::IoStatus::ok) return;
  throw ClientError{
      ClientError::Kind::link,
      std::string{"cannot send "} + what + " on " + channel_.transport().name() + ": " +
          to_string(status) +
          (status == transport::IoStatus::error ? " (" + channel_.transport().last_error() + ")"
                                                : "")};
}

void Client::connect() {
  if (running_) return;
  const transport::Deadline deadline{options_.hello_timeout};
  const auto hello = make_hello();
  std::optional<headlink::Hello> answer;
  while (!answer && !deadline.expired()) {
    send_or_throw(channel_.send_message(hello, options_.node_id, options_.command_timeout),
                  "Hello");
    const transport::Deadline retry{std::min(options_.hello_retry, deadline.remaining())};
    transport::ReceivedMessage m;
    while (!answer && !retry.expired()) {
      const auto status =
          channel_.receive(m, std::max(retry.remaining(), transport::Duration::zero()));
      if (status == transport::IoStatus::timeout) break;
      if (status != transport::IoStatus::ok)
        throw ClientError{
            ClientError::Kind::link,
            "lost " + channel_.transport().name() + " during the handshake: " + to_string(status)};
      if (m.message_id != static_cast<std::uint8_t>(MessageId::hello) ||
          m.source != options_.node_id)
        continue;
      headlink::Hello h{};
      if (headlink::decode(m.payload, h) != headlink::Error::ok) {
        // A Hello that does not even decode is the clearest sign of a different protocol.
        throw ClientError{ClientError::Kind::version_mismatch,
                          "the head controller's Hello could not be decoded (" +
                              std::to_string(m.payload.size()) +
                              " bytes): it speaks an incompatible headlink; update its firmware "
                              "with `vergence head flash`"};
      }
      answer = h;
    }
  }
  if (!answer)
    throw ClientError{ClientError::Kind::timeout,
                      "no Hello from head controller node " + std::to_string(options_.node_id) +
                          " on " + channel_.transport().name() + " within " +
                          std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(
                                             options_.hello_timeout)
                                             .count()) +
                          " ms (is it powered, connected, and is the node id right?)"};
  check_hello(*answer);
  {
    std::lock_guard lock{mutex_};
    node_hello_ = *answer;
    have_hello_ = true;
    last_rx_ = transport::SteadyClock::now();
    stop_ = false;
    trackers_.clear();
    clock_sync_.reset();
    time_syncs_ = 0;
  }
  // The session feeds the node's watchdog from the moment connect() returns, not from whenever
  // the ticker thread first runs: on a loaded machine that can be tens of milliseconds later,
  // and a command sent meanwhile reached the node ahead of every heartbeat of this session —
  // after the silence since the previous session, just before the watchdog stopped the axes
  // (a one-shot `vergence head saccade` was accepted, then the axes faulted). Every message
  // the caller sends from now on is behind this one on the link.
  if (options_.heartbeat)
    send_or_throw(
        channel_.send_message(headlink::Heartbeat{0}, options_.node_id, options_.heartbeat_period),
        "Heartbeat");
  const auto next_heartbeat = transport::SteadyClock::now() + options_.heartbeat_period;
  running_ = true;
  receiver_ = std::thread{[this] { receive_loop(); }};
  ticker_ = std::thread{[this, next_heartbeat] { this->tick_loop(next_heartbeat); }};
}

void Client::disconnect() {
  {
    std::lock_guard lock{mutex_};
    stop_ = true;
  }
  changed_.notify_all();
  running_ = false;
  if (receiver_.joinable()) receiver_.join();
  if (ticker_.joinable()) ticker_.join();
}

headlink::Hello Client::request_hello(transport::Duration timeout) {
  std::uint64_t before = 0;
  {
    std::lock_guard lock{mutex_};
    before = hellos_received_;
  }
  send_or_throw(channel_.send_message(make_hello(), options_.node_id, options_.command_timeout),
                "Hello");
  std::unique_lock lock{mutex_};
  if (!changed_.wait_for(lock, timeout, [&] { return stop_ || hellos_received_ > before; }) ||
      hellos_received_ == before) {
    throw ClientError{
        ClientError::Kind::timeout,
        "no Hello from head controller node " + std::to_string(options_.node_id) + " within " +
            std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(timeout).count()) +
            " ms"};
  }
  return node_hello_;
}

headlink::Hello Client::node_hello() const {
  std::lock_guard lock{mutex_};
  return node_hello_;
}

void Client::on_node_reset(std::function<void(const headlink::Hello&)> callback) {
  std::lock_guard lock{mutex_};
  on_reset_ = std::move(callback);
}

bool Client::node_online() const {
  std::lock_guard lock{mutex_};
  return have_hello_ && transport::SteadyClock::now() - last_rx_ < options_.offline_after;
}

void Client::receive_loop() {
  transport::ReceivedMessage m;
  while (running_) {
    const auto status = channel_.receive(m, std::chrono::milliseconds{50});
    if (status == transport::IoStatus::ok) {
      if (m.source == options_.node_id) handle(m);
    } else if (status != transport::IoStatus::timeout) {
      // The transport is down (unplugged, closed); it may come back. Do not spin.
      std::unique_lock lock{mutex_};
      changed_.wait_for(lock, std::chrono::milliseconds{50}, [&] { return stop_; });
    }
  }
}

void Client::handle(const transport::ReceivedMessage& m) {
  const auto now = transport::SteadyClock::now();
  if (m.message_id == static_cast<std::uint8_t>(MessageId::hello)) {
    headlink::Hello h{};
    if (headlink::decode(m.payload, h) != headlink::Error::ok) return;
    std::function<void(const headlink::Hello&)> callback;
    bool reset = false;
    {
      std::lock_guard lock{mutex_};
      last_rx_ = now;
      reset = h.boot_counter != node_hello_.boot_counter;
      node_hello_ = h;
      ++hellos_received_;
      try {
        check_hello(h);
        session_error_.clear();
      } catch (const ClientError& e) {
        session_error_ = e.what();  // commands now fail with this text
      }
      if (reset) {
        // The node rebooted: its sequence numbers, clock and session state start afresh.
        trackers_.clear();
        clock_sync_.reset();
        time_syncs_ = 0;
        callback = on_reset_;
      }
    }
    // Answer so that the node knows its host again (a node sends Hello at boot).
    channel_.send_message(make_hello(), options_.node_id, options_.command_timeout);
    if (reset) {
      node_resets_.fetch_add(1);
      if (callback) callback(h);
    }
    changed_.notify_all();
    return;
  }
  if (m.message_id == static_cast<std::uint8_t>(MessageId::time_sync_response)) {
    headlink::TimeSyncResponse r{};
    if (headlink::decode(m.payload, r) != headlink::Error::ok) return;
    {
      std::lock_guard lock{mutex_};
      last_rx_ = now;
      clock_sync_.add(r.host_send_us, r.node_receive_us, r.node_transmit_us,
                      transport::steady_us(m.host_time));
      ++time_syncs_;
    }
    changed_.notify_all();
    return;
  }
  if (is_reply(m.message_id) && m.payload.size() >= 2) {
    const auto tag = static_cast<std::uint16_t>(m.payload[0] | (m.payload[1] << 8));
    {
      std::lock_guard lock{mutex_};
      last_rx_ = now;
      const auto it = pending_.find(tag);
      if (it != pending_.end()) it->second = m;
    }
    changed_.notify_all();
    return;
  }
  TelemetryMeta meta{m.host_time, 0, m.source};
  // Held while the subscribers run, taken before they are collected: unsubscribe() takes it
  // after erasing, so that once it returns the callback is neither running nor about to run.
  // A callback's captures may live on the stack of the code that unsubscribes (link::first),
  // and a callback that still ran after that touched a dead frame: a lock on a mutex whose
  // memory had been reused hung `vergence head status` after an update, once in ~15 runs.
  std::lock_guard dispatch{dispatch_mutex_};
  std::vector<RawCallback> callbacks;
  {
    std::lock_guard lock{mutex_};
    last_rx_ = now;
    if (const auto seq = sequence_of(m)) meta.lost_before = trackers_[m.message_id].observe(*seq);
    for (const auto& [id, entry] : subscribers_)
      if (entry.first == m.message_id) callbacks.push_back(entry.second);
  }
  for (const auto& cb : callbacks)
    cb(m, meta);
}

void Client::tick_loop(transport::SteadyClock::time_point next_heartbeat) {
  std::uint32_t seq = 1;  // connect() sent heartbeat 0
  auto next_sync = transport::SteadyClock::now();
  auto next_hello = transport::SteadyClock::now();
  std::unique_lock lock{mutex_};
  while (!stop_) {
    const auto now = transport::SteadyClock::now();
    const bool offline = now - last_rx_ > options_.offline_after;
    lock.unlock();
    if (options_.heartbeat && now >= next_heartbeat) {
      channel_.send_message(headlink::Heartbeat{seq++}, options_.node_id,
                            options_.heartbeat_period);
      next_heartbeat += options_.heartbeat_period;
      if (next_heartbeat < now) next_heartbeat = now + options_.heartbeat_period;  // no bursts
    }
    if (now >= next_sync) {
      channel_.send_message(headlink::TimeSyncRequest{transport::steady_us()}, options_.node_id,
                            options_.command_timeout);
      next_sync = now + options_.time_sync_period;
    }
    if (offline && now >= next_hello) {
      // Lost the node: ask for a Hello until it answers (handle() restores the session).
      channel_.send_message(make_hello(), options_.node_id, options_.command_timeout);
      next_hello = now + options_.hello_retry;
    }
    lock.lock();
    auto wake = std::min(next_sync, offline ? next_hello : next_sync);
    if (options_.heartbeat) wake = std::min(wake, next_heartbeat);
    changed_.wait_until(lock, wake, [&] { return stop_; });
  }
}

int Client::add_subscriber(std::uint8_t message_id, RawCallback callback) {
  std::lock_guard lock{mutex_};
  const int id = next_subscriber_++;
  subscribers_[id] = {message_id, std::move(callback)};
  return id;
}

void Client::unsubscribe(int id) {
  {
    std::lock_guard lock{mutex_};
    subscribers_.erase(id);
  }
  // Waits for a dispatch in progress (it may be running this very callback) to end. On the
  // receiver thread — a callback that unsubscribes — the mutex is this thread's already.
  std::lock_guard dispatch{dispatch_mutex_};
}

StreamStats Client::stream_stats(headlink::MessageId id) const {
  std::lock_guard lock{mutex_};
  const auto it = trackers_.find(static_cast<std::uint8_t>(id));
  if (it == trackers_.end()) return {};
  return {it->second.received(), it->second.lost(), it->second.gaps(), it->second.stale()};
}

ClockSync Client::clock_sync() const {
  std::lock_guard lock{mutex_};
  return clock_sync_;
}

bool Client::wait_for_time_sync(std::size_t n, transport::Duration timeout) {
  std::unique_lock lock{mutex_};
  return changed_.wait_for(lock, timeout, [&] { return time_syncs_ >= n; });
}

template <class Request>
std::uint16_t Client::send_tagged(Request& request, const char* what) {
  if (!running_)
    throw ClientError{ClientError::Kind::not_connected,
                      std::string{"cannot send "} + what + ": not connected (call connect())"};
  std::uint16_t tag = 0;
  {
    std::lock_guard lock{mutex_};
    if (!session_error_.empty())
      throw ClientError{ClientError::Kind::version_mismatch, session_error_};
    tag = next_tag_++;
    if (next_tag_ == 0) next_tag_ = 1;
    pending_[tag] = std::nullopt;
  }
  request.tag = tag;
  const auto status = channel_.send_message(request, options_.node_id, options_.command_timeout);
  if (status != transport::IoStatus::ok) {
    std::lock_guard lock{mutex_};
    pending_.erase(tag);
    send_or_throw(status, what);
  }
  return tag;
}

template <headlink::Message Command>
transport::ReceivedMessage Client::request(Command command, const char* what,
                                           transport::Duration timeout) {
  if (timeout == transport::Duration::zero()) timeout = options_.command_timeout;
  const std::uint16_t tag = send_tagged(command, what);
  std::unique_lock lock{mutex_};
  const bool answered =
      changed_.wait_for(lock, timeout, [&] { return stop_ || pending_[tag].has_value(); });
  auto reply = std::move(pending_[tag]);
  pending_.erase(tag);
  if (!answered || !reply)
    throw ClientError{
        ClientError::Kind::timeout,
        std::string{"no reply from head controller node "} + std::to_string(options_.node_id) +
            " to " + what + " within " +
            std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(timeout).count()) +
            " ms"};
  return std::move(*reply);
}

void Client::expect_ack(const transport::ReceivedMessage& reply, const char* what) const {
  headlink::Ack ack{};
  if (reply.message_id != static_cast<std::uint8_t>(MessageId::ack) ||
      headlink::decode(reply.payload, ack) != headlink::Error::ok)
    throw ClientError{ClientError::Kind::link, std::string{"unexpected reply to "} + what +
                                                   " (message id " +
                                                   std::to_string(reply.message_id) + ")"};
  if (ack.code != headlink::AckCode::ok)
    throw ClientError{ClientError::Kind::refused, std::string{what} + " refused (" +
                                                      enum_name(ack.code) +
                                                      "): " + describe_refusal(ack.code)};
}

void Client::move_axis(headlink::AxisId axis, std::int32_t target, std::int32_t max_velocity,
                       std::int32_t max_acceleration) {
  expect_ack(
      request(headlink::MoveAxis{0, axis, target, max_velocity, max_acceleration}, "MoveAxis"),
      "MoveAxis");
}

SaccadePlan Client::saccade(std::uint8_t axis_mask,
                            const std::array<std::int32_t, headlink::kHeadAxisCount>& targets) {
  const auto reply = request(headlink::Saccade{0, axis_mask, targets}, "Saccade");
  if (reply.message_id == static_cast<std::uint8_t>(MessageId::ack)) {
    expect_ack(reply, "Saccade");
  }
  headlink::SaccadePlanned planned{};
  if (reply.message_id != static_cast<std::uint8_t>(MessageId::saccade_planned) ||
      headlink::decode(reply.payload, planned) != headlink::Error::ok)
    throw ClientError{ClientError::Kind::link, "unexpected reply to Saccade"};
  if (planned.code != headlink::AckCode::ok)
    throw ClientError{ClientError::Kind::refused, "Saccade refused (" + enum_name(planned.code) +
                                                      "): " + describe_refusal(planned.code)};
  return {planned.start_us, planned.duration_us};
}

void Client::set_velocity(headlink::AxisId axis, std::int32_t velocity,
                          std::int32_t max_acceleration) {
  expect_ack(request(headlink::SetVelocity{0, axis, velocity, max_acceleration}, "SetVelocity"),
             "SetVelocity");
}

void Client::quick_stop(std::uint8_t axis_mask) {
  expect_ack(request(headlink::QuickStop{0, axis_mask}, "QuickStop"), "QuickStop");
}

void Client::enable_axes(std::uint8_t axis_mask, bool enable) {
  expect_ack(request(headlink::EnableAxes{0, axis_mask, enable}, "EnableAxes"), "EnableAxes");
}

void Client::home_axes(std::uint8_t axis_mask) {
  expect_ack(request(headlink::HomeAxes{0, axis_mask}, "HomeAxes"), "HomeAxes");
}

void Client::configure_telemetry(headlink::StreamId stream, std::uint16_t rate_hz) {
  expect_ack(request(headlink::TelemetryConfig{0, stream, rate_hz}, "TelemetryConfig"),
             "TelemetryConfig");
}

namespace {
headlink::ParamValue param_reply(const transport::ReceivedMessage& reply, std::uint16_t id,
                                 const char* what) {
  headlink::ParamValue v{};
  if (reply.message_id != static_cast<std::uint8_t>(MessageId::param_value) ||
      headlink::decode(reply.payload, v) != headlink::Error::ok)
    throw ClientError{ClientError::Kind::link, std::string{"unexpected reply to "} + what};
  if (v.error != headlink::ParamError::ok)
    throw ClientError{ClientError::Kind::refused, std::string{what} + " of parameter " +
                                                      std::to_string(id) +
                                                      " refused: " + enum_name(v.error)};
  return v;
}
}  // namespace

headlink::ParamValue Client::param_get(std::uint16_t param_id) {
  return param_reply(request(headlink::ParamGet{0, param_id}, "ParamGet"), param_id, "ParamGet");
}

headlink::ParamValue Client::param_set(std::uint16_t param_id, headlink::ParamType type,
                                       std::uint32_t raw) {
  return param_reply(request(headlink::ParamSet{0, param_id, type, raw}, "ParamSet"), param_id,
                     "ParamSet");
}

void Client::param_save() {
  expect_ack(request(headlink::ParamSave{0}, "ParamSave"), "ParamSave");
}

void Client::param_reset(std::uint16_t param_id) {
  expect_ack(request(headlink::ParamReset{0, param_id}, "ParamReset"), "ParamReset");
}

void Client::fault_clear(std::uint16_t code, std::uint8_t axis) {
  expect_ack(request(headlink::FaultClear{0, code, axis}, "FaultClear"), "FaultClear");
}

}  // namespace vergence::link

namespace vergence::link {

template <class BootStep>
headlink::BootAck Client::boot_step(BootStep step, transport::Duration timeout) {
  const transport::ReceivedMessage reply = request(step, BootStep::kInfo.name.data(), timeout);
  headlink::BootAck ack{};
  if (reply.message_id == static_cast<std::uint8_t>(MessageId::boot_ack) &&
      headlink::decode(reply.payload, ack) == headlink::Error::ok) {
    return ack;
  }
  headlink::Ack nack{};
  if (reply.message_id == static_cast<std::uint8_t>(MessageId::ack) &&
      headlink::decode(reply.payload, nack) == headlink::Error::ok) {
    throw ClientError{ClientError::Kind::refused, std::string{BootStep::kInfo.name} +
                                                      " refused: " + describe_refusal(nack.code)};
  }
  throw ClientError{ClientError::Kind::link,
                    std::string{"unexpected reply to "} + std::string{BootStep::kInfo.name}};
}

template <class Request>
std::uint16_t Client::send_request(Request request) {
  return send_tagged(request, Request::kInfo.name.data());
}

std::optional<transport::ReceivedMessage> Client::await_reply(std::uint16_t tag,
                                                              transport::Duration timeout) {
  std::unique_lock lock{mutex_};
  const auto it = pending_.find(tag);
  if (it == pending_.end()) return std::nullopt;
  changed_.wait_for(lock, timeout, [&] { return stop_ || pending_[tag].has_value(); });
  auto reply = std::move(pending_[tag]);
  if (reply) pending_.erase(tag);
  return reply;
}

std::optional<std::pair<std::uint16_t, transport::ReceivedMessage>> Client::await_any(
    const std::vector<std::uint16_t>& tags, transport::Duration timeout) {
  std::unique_lock lock{mutex_};
  std::optional<std::pair<std::uint16_t, transport::ReceivedMessage>> out;
  const auto take = [&] {
    for (const std::uint16_t tag : tags) {
      const auto it = pending_.find(tag);
      if (it == pending_.end() || !it->second) continue;
      out.emplace(tag, std::move(*it->second));
      pending_.erase(it);
      return true;
    }
    return stop_;
  };
  changed_.wait_for(lock, timeout, take);
  return out;
}

void Client::forget(std::uint16_t tag) {
  std::lock_guard lock{mutex_};
  pending_.erase(tag);
}

template std::uint16_t Client::send_request(headlink::BootWrite);
template std::uint16_t Client::send_request(headlink::ParamGet);
template std::uint16_t Client::send_request(headlink::ParamSet);

template headlink::BootAck Client::boot_step(headlink::BootEnter, transport::Duration);
template headlink::BootAck Client::boot_step(headlink::BootErase, transport::Duration);
template headlink::BootAck Client::boot_step(headlink::BootWrite, transport::Duration);
template headlink::BootAck Client::boot_step(headlink::BootVerify, transport::Duration);
template headlink::BootAck Client::boot_step(headlink::BootJump, transport::Duration);

}  // namespace vergence::link

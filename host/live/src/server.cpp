// The Foxglove WebSocket server on Boost.Beast: one io_context on one thread; every session's
// state lives on that thread, publish() and advertise() post to it.
#include "vergence/live/server.hpp"

#include "vergence/live/protocol.hpp"

// Boost 1.74's asio uses std::exchange without including <utility> (fixed in later Boosts).
#include <utility>

#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <utility>

namespace vergence::live {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";
// The protocol's binary opcode of message data (server to client).
constexpr std::uint8_t kMessageData = 0x01;
constexpr std::uint8_t kTime = 0x02;
// Status levels of the protocol.
constexpr int kStatusWarning = 1;
constexpr int kStatusError = 2;
// The plain HTTP request a browser or a probe sends: at most this much of it is read.
constexpr std::size_t kMaxHttpRequestBytes = 16 * 1024;

struct Channel {
  std::uint32_t id = 0;
  std::string topic;
  std::string schema_name;
  std::string schema;
};

struct Latched {
  std::uint64_t stamp_ns = 0;
  std::shared_ptr<const std::vector<std::uint8_t>> cdr;
};

json advertise_message(const std::vector<const Channel*>& channels) {
  json list = json::array();
  for (const Channel* c : channels) {
    list.push_back({{"id", c->id},
                    {"topic", c->topic},
                    {"encoding", "cdr"},
                    {"schemaName", c->schema_name},
                    {"schema", c->schema},
                    {"schemaEncoding", "ros2msg"}});
  }
  return {{"op", "advertise"}, {"channels", list}};
}

void put_le(std::vector<std::uint8_t>& out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i)
    out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

}  // namespace

struct Server::Impl {
  class Session;

  ServerOptions options;
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  std::thread thread;
  std::uint16_t bound_port = 0;

  // Channels: written on the io thread, read by subscribed() from any thread.
  mutable std::mutex channels_mutex;
  std::map<std::string, Channel, std::less<>> channels_by_topic;
  std::map<std::uint32_t, const Channel*> channels;
  std::uint32_t next_channel = 1;
  std::map<std::uint32_t, int> subscribers;  // channel → subscriptions over all sessions

  std::set<std::shared_ptr<Session>> sessions;  // io thread only
  std::map<std::uint32_t, Latched> latched;     // io thread only: channel → last latched
  std::atomic<std::uint64_t> stat_connections{0}, stat_http{0}, stat_files{0}, stat_refused{0},
      stat_stalled{0}, stat_status{0}, stat_sent{0}, stat_replaced{0};
  std::atomic<std::size_t> stat_clients{0};
  std::uint32_t next_session = 1;

  explicit Impl(ServerOptions o) : options(std::move(o)) {}

  net::steady_timer stall_timer{ioc};
  net::steady_timer accept_timer{ioc};  // the pause after a failed accept
  std::atomic<std::uint64_t> stat_accept_errors{0};
  bool stopping = false;

  void accept();
  // The stall check, every second.
  void tick();
  void on_subscribe_change(std::uint32_t channel, int delta) {
    const std::lock_guard lock{channels_mutex};
    subscribers[channel] += delta;
  }
  void remove(const std::shared_ptr<Session>& s) {
    if (sessions.erase(s) > 0) stat_clients = sessions.size();
  }
};

// One client: a plain HTTP request first, then (an upgrade asking for the foxglove
// subprotocol) the WebSocket session.
class Server::Impl::Session : public std::enable_shared_from_this<Session> {
 public:
  Session(Impl& server, tcp::socket socket) : server_(server), ws_(std::move(socket)) {
    parser_.header_limit(static_cast<std::uint32_t>(kMaxHttpRequestBytes));
  }

  void start() {
    beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(10));
    http::async_read(
        beast::get_lowest_layer(ws_), buffer_, parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_request(ec); });
  }

  // The channel's newest message, replacing one not yet sent.
  void offer(std::uint32_t channel, std::uint64_t stamp_ns,
             const std::shared_ptr<const std::vector<std::uint8_t>>& cdr) {
    if (!open_) return;
    const auto subs = by_channel_.equal_range(channel);
    for (auto it = subs.first; it != subs.second; ++it)
      offer_to(it->second, stamp_ns, cdr);
  }

  void offer_to(std::uint32_t sub, std::uint64_t stamp_ns,
                const std::shared_ptr<const std::vector<std::uint8_t>>& cdr) {
    auto& slot = pending_[sub];
    if (slot.cdr) {
      ++server_.stat_replaced;
    } else {
      order_.push_back(sub);
    }
    slot = {stamp_ns, cdr};
    pump();
  }

  void offer_time(std::uint64_t stamp_ns) {
    if (!open_) return;
    time_ = stamp_ns;
    pump();
  }

  void send_text(const json& j) {
    if (!open_) return;
    if (text_.size() >= server_.options.max_queued_text) {
      drop();  // it takes nothing while we keep telling it things: stalled
      return;
    }
    text_.push_back(j.dump());
    pump();
  }

  // Every second: a write that has not finished in stall_timeout_s drops the client.
  void check_stall(Clock::time_point now) {
    if (!open_ || !writing_) return;
    const double waited = std::chrono::duration<double>(now - write_started_).count();
    if (waited > server_.options.stall_timeout_s) {
      ++server_.stat_stalled;
      drop();
    }
  }

  void drop() {
    if (!open_) return;
    open_ = false;
    for (const auto& [sub, channel] : subscriptions_)
      server_.on_subscribe_change(channel, -1);
    subscriptions_.clear();
    by_channel_.clear();
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
    beast::get_lowest_layer(ws_).socket().close(ignored);
    server_.remove(shared_from_this());
  }

 private:
  struct Pending {
    std::uint64_t stamp_ns = 0;
    std::shared_ptr<const std::vector<std::uint8_t>> cdr;
  };

  void on_request(beast::error_code ec) {
    if (ec) return;  // not HTTP, too large, or silent: the socket closes with this session
    auto& req = parser_.get();
    if (!websocket::is_upgrade(req)) {
      ++server_.stat_http;
      if (server_.options.www_root.empty()) {
        respond(http::status::ok, "text/plain",
                "vergence live server: connect a Foxglove WebSocket client to ws://<this "
                "address> (subprotocol foxglove.websocket.v1); docs/live.md\n");
      } else {
        serve_file(req);
      }
      return;
    }
    const std::string offered{req[http::field::sec_websocket_protocol]};
    if (offered.find(kSubprotocol) == std::string::npos) {
      ++server_.stat_refused;
      respond(http::status::bad_request, "text/plain",
              "this server speaks the subprotocol foxglove.websocket.v1 only\n");
      return;
    }
    if (server_.sessions.size() >= server_.options.max_clients) {
      ++server_.stat_refused;
      respond(http::status::service_unavailable, "text/plain", "too many clients\n");
      return;
    }
    beast::get_lowest_layer(ws_).expires_never();
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
      res.set(http::field::sec_websocket_protocol, std::string{kSubprotocol});
      res.set(http::field::server, "vergence");
    }));
    ws_.read_message_max(server_.options.max_frame_bytes);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code e) { self->on_accept(e); });
  }

  // The dashboard (ServerOptions::www_root): GET or HEAD of one of its files, nothing else.
  void serve_file(const http::request<http::empty_body>& req) {
    const bool head = req.method() == http::verb::head;
    if (!head && req.method() != http::verb::get) {
      respond(http::status::method_not_allowed, "text/plain", "only GET and HEAD are served here\n",
              false, "GET, HEAD");
      return;
    }
    const auto target = req.target();
    const std::filesystem::path file =
        resolve_www_file(server_.options.www_root, std::string_view{target.data(), target.size()});
    std::ifstream in;
    if (!file.empty()) in.open(file, std::ios::binary);
    if (file.empty() || !in) {
      respond(http::status::not_found, "text/plain", "no such file\n", head);
      return;
    }
    std::ostringstream body;
    body << in.rdbuf();
    ++server_.stat_files;
    respond(http::status::ok, std::string{www_content_type(file)}, std::move(body).str(), head);
  }

  // An answer, then the connection closes. `head`: the headers only (the body's length).
  void respond(http::status status, const std::string& type, std::string body, bool head = false,
               const char* allow = nullptr) {
    auto res = std::make_shared<http::response<http::string_body>>(status, 11);
    res->set(http::field::server, "vergence");
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-cache");
    if (allow != nullptr) res->set(http::field::allow, allow);
    res->keep_alive(false);
    if (head) {
      res->content_length(body.size());
    } else {
      res->body() = std::move(body);
      res->prepare_payload();
    }
    http::async_write(beast::get_lowest_layer(ws_), *res,
                      [self = shared_from_this(), res](beast::error_code, std::size_t) {
                        beast::error_code ignored;
                        beast::get_lowest_layer(self->ws_).socket().shutdown(
                            tcp::socket::shutdown_send, ignored);
                      });
  }

  void on_accept(beast::error_code ec) {
    if (ec) return;
    open_ = true;
    server_.sessions.insert(shared_from_this());
    server_.stat_clients = server_.sessions.size();
    ++server_.stat_connections;
    send_text(
        {{"op", "serverInfo"},
         {"name", server_.options.name},
         {"capabilities", server_.options.announce_time ? json::array({"time"}) : json::array()},
         {"supportedEncodings", json::array()},
         {"metadata", json::object()},
         {"sessionId", std::to_string(server_.next_session++)}});
    std::vector<const Channel*> all;
    {
      const std::lock_guard lock{server_.channels_mutex};
      for (const auto& [id, c] : server_.channels)
        all.push_back(c);
    }
    if (!all.empty()) send_text(advertise_message(all));
    read();
  }

  void read() {
    ws_.async_read(
        in_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (!open_) return;
    if (ec) {
      // A frame over max_frame_bytes, a protocol violation, or the client left.
      drop();
      return;
    }
    const std::string text = beast::buffers_to_string(in_.data());
    in_.consume(in_.size());
    if (!ws_.got_text()) {
      status(kStatusError, "binary messages from a client are not supported (no clientPublish)");
    } else {
      handle(text);
    }
    read();
  }

  void status(int level, const std::string& message) {
    ++server_.stat_status;
    send_text({{"op", "status"}, {"level", level}, {"message", message}});
  }

  void handle(const std::string& text) {
    const ClientRequest r = parse_client_request(text);
    // A request that parses is applied; an unknown channel or subscription is a warning, bad
    // input an error.
    for (const auto& e : r.errors)
      status(kStatusError, e);
    for (const Subscription& s : r.subscriptions) {
      bool known = false;
      {
        const std::lock_guard lock{server_.channels_mutex};
        known = server_.channels.count(s.channel) > 0;
      }
      if (!known) {
        status(kStatusWarning, "subscribe: no channel " + std::to_string(s.channel));
        continue;
      }
      if (subscriptions_.count(s.id) > 0) {
        status(kStatusError,
               "subscribe: subscription id " + std::to_string(s.id) + " is already in use");
        continue;
      }
      subscriptions_[s.id] = s.channel;
      by_channel_.emplace(s.channel, s.id);
      server_.on_subscribe_change(s.channel, +1);
      if (const auto l = server_.latched.find(s.channel); l != server_.latched.end()) {
        offer_to(s.id, l->second.stamp_ns, l->second.cdr);
      }
    }
    for (const std::uint32_t sub : r.subscription_ids) {
      const auto found = subscriptions_.find(sub);
      if (found == subscriptions_.end()) {
        status(kStatusWarning, "unsubscribe: no subscription " + std::to_string(sub));
        continue;
      }
      const std::uint32_t channel = found->second;
      subscriptions_.erase(found);
      for (auto it = by_channel_.lower_bound(channel);
           it != by_channel_.end() && it->first == channel; ++it) {
        if (it->second == sub) {
          by_channel_.erase(it);
          break;
        }
      }
      pending_.erase(sub);
      server_.on_subscribe_change(channel, -1);
    }
  }

  void pump() {
    if (writing_ || !open_) return;
    if (!text_.empty()) {
      out_text_ = std::move(text_.front());
      text_.pop_front();
      begin_write(true);
      ws_.async_write(net::buffer(out_text_),
                      [self = shared_from_this()](beast::error_code ec, std::size_t) {
                        self->on_write(ec, false);
                      });
      return;
    }
    if (time_) {
      out_binary_.clear();
      out_binary_.push_back(kTime);
      put_le(out_binary_, *time_, 8);
      time_.reset();
      begin_write(false);
      ws_.async_write(net::buffer(out_binary_),
                      [self = shared_from_this()](beast::error_code ec, std::size_t) {
                        self->on_write(ec, false);
                      });
      return;
    }
    while (!order_.empty()) {
      const std::uint32_t sub = order_.front();
      order_.pop_front();
      auto found = pending_.find(sub);
      if (found == pending_.end() || !found->second.cdr) continue;  // unsubscribed meanwhile
      // The frame is the 13-byte header and the message's bytes, shared by every client and
      // written from where they are (an image is not copied once per client).
      out_payload_ = std::move(found->second.cdr);
      const std::uint64_t stamp_ns = found->second.stamp_ns;
      pending_.erase(found);
      out_binary_.clear();
      out_binary_.push_back(kMessageData);
      put_le(out_binary_, sub, 4);
      put_le(out_binary_, stamp_ns, 8);
      const std::array<net::const_buffer, 2> frame{net::buffer(out_binary_),
                                                   net::buffer(*out_payload_)};
      begin_write(false);
      ws_.async_write(frame, [self = shared_from_this()](beast::error_code ec, std::size_t) {
        self->on_write(ec, true);
      });
      return;
    }
  }

  void begin_write(bool text) {
    writing_ = true;
    write_started_ = Clock::now();
    ws_.text(text);
  }

  void on_write(beast::error_code ec, bool data) {
    writing_ = false;
    out_payload_.reset();
    if (ec) {
      drop();
      return;
    }
    if (data) ++server_.stat_sent;
    pump();
  }

  Impl& server_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  http::request_parser<http::empty_body> parser_;
  beast::flat_buffer in_;
  bool open_ = false;
  bool writing_ = false;
  Clock::time_point write_started_{};
  std::string out_text_;
  std::vector<std::uint8_t> out_binary_;  // a binary frame's header (or the whole time frame)
  std::shared_ptr<const std::vector<std::uint8_t>> out_payload_;  // its message, while written
  std::deque<std::string> text_;
  std::optional<std::uint64_t> time_;         // the newest time not yet sent
  std::map<std::uint32_t, Pending> pending_;  // subscription → newest unsent message
  std::deque<std::uint32_t> order_;           // subscriptions with a message, oldest first
  std::map<std::uint32_t, std::uint32_t> subscriptions_;    // subscription → channel
  std::multimap<std::uint32_t, std::uint32_t> by_channel_;  // channel → subscriptions
};

void Server::Impl::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || stopping) return;
    if (!ec) {
      std::make_shared<Session>(*this, std::move(socket))->start();
      accept();
      return;
    }
    // No descriptor left (EMFILE, ENFILE) or no memory: the connection waits in the backlog.
    // Accepting again at once would fail at once, a loop at full speed; try again in 100 ms.
    ++stat_accept_errors;
    accept_timer.expires_after(std::chrono::milliseconds(100));
    accept_timer.async_wait([this](beast::error_code e) {
      if (!e && !stopping) accept();
    });
  });
}

void Server::Impl::tick() {
  stall_timer.expires_after(std::chrono::seconds(1));
  stall_timer.async_wait([this](beast::error_code ec) {
    if (ec || stopping) return;
    const auto now = Clock::now();
    const auto copy = sessions;  // a drop removes from the set
    for (const auto& session : copy)
      session->check_stall(now);
    tick();
  });
}

ServerOptions listen_options(std::string_view text) {
  ServerOptions o;
  const auto colon = text.rfind(':');
  const std::string_view port = colon == std::string_view::npos ? text : text.substr(colon + 1);
  if (colon != std::string_view::npos) o.address = std::string{text.substr(0, colon)};
  const bool digits = !port.empty() && port.size() <= 5 &&
                      port.find_first_not_of("0123456789") == std::string_view::npos;
  const unsigned long value = digits ? std::stoul(std::string{port}) : 0UL;
  if (!digits || value > 65535 || o.address.empty()) {
    throw ServerError{"'" + std::string{text} +
                      "': expected [ADDR:]PORT, e.g. 8765 or 0.0.0.0:8765 (port 0 to 65535)"};
  }
  o.port = static_cast<std::uint16_t>(value);
  beast::error_code ec;
  (void)net::ip::make_address(o.address, ec);
  if (ec)
    throw ServerError{"'" + std::string{text} + "': '" + o.address + "' is not an IP address"};
  return o;
}

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  Impl& s = *impl_;
  beast::error_code ec;
  const auto address = net::ip::make_address(s.options.address, ec);
  if (ec) throw ServerError{"live server: '" + s.options.address + "' is not an IP address"};
  const tcp::endpoint endpoint{address, s.options.port};
  const std::string where = s.options.address + ":" + std::to_string(s.options.port);
  s.acceptor.open(endpoint.protocol(), ec);
  if (!ec) s.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(endpoint, ec);
  if (!ec) s.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) throw ServerError{"live server: cannot listen on " + where + ": " + ec.message()};
  s.bound_port = s.acceptor.local_endpoint().port();
  s.accept();
  s.tick();
  s.thread = std::thread([&s] { s.ioc.run(); });
}

Server::~Server() {
  Impl& s = *impl_;
  // Everything ends on the io thread; run() returns when nothing is left to do.
  net::post(s.ioc, [&s] {
    s.stopping = true;
    beast::error_code ignored;
    s.acceptor.close(ignored);
    s.stall_timer.cancel();
    s.accept_timer.cancel();
    const auto sessions = s.sessions;
    for (const auto& session : sessions)
      session->drop();
    s.ioc.stop();
  });
  if (s.thread.joinable()) s.thread.join();
}

std::uint16_t Server::port() const {
  return impl_->bound_port;
}
const ServerOptions& Server::options() const {
  return impl_->options;
}

std::uint32_t Server::advertise(std::string_view topic, std::string_view schema_name,
                                std::string_view schema) {
  Impl& s = *impl_;
  const Channel* added = nullptr;
  {
    const std::lock_guard lock{s.channels_mutex};
    if (const auto found = s.channels_by_topic.find(topic); found != s.channels_by_topic.end())
      return found->second.id;
    Channel c{s.next_channel++, std::string{topic}, std::string{schema_name}, std::string{schema}};
    auto [it, inserted] = s.channels_by_topic.emplace(c.topic, std::move(c));
    s.channels[it->second.id] = &it->second;
    added = &it->second;
  }
  net::post(s.ioc, [&s, added] {
    const json message = advertise_message({added});
    for (const auto& session : s.sessions)
      session->send_text(message);
  });
  return added->id;
}

bool Server::subscribed(std::uint32_t channel) const {
  const std::lock_guard lock{impl_->channels_mutex};
  const auto found = impl_->subscribers.find(channel);
  return found != impl_->subscribers.end() && found->second > 0;
}

void Server::publish(std::uint32_t channel, std::uint64_t stamp_ns,
                     std::shared_ptr<const std::vector<std::uint8_t>> cdr, bool latch) {
  Impl& s = *impl_;
  net::post(s.ioc, [&s, channel, stamp_ns, cdr = std::move(cdr), latch] {
    if (latch) s.latched[channel] = {stamp_ns, cdr};
    for (const auto& session : s.sessions)
      session->offer(channel, stamp_ns, cdr);
  });
}

void Server::broadcast_time(std::uint64_t stamp_ns) {
  Impl& s = *impl_;
  net::post(s.ioc, [&s, stamp_ns] {
    for (const auto& session : s.sessions)
      session->offer_time(stamp_ns);
  });
}

ServerStats Server::stats() const {
  const Impl& s = *impl_;
  ServerStats out;
  out.connections = s.stat_connections;
  out.http_requests = s.stat_http;
  out.files_served = s.stat_files;
  out.refused = s.stat_refused;
  out.dropped_stalled = s.stat_stalled;
  out.status_errors = s.stat_status;
  out.messages_sent = s.stat_sent;
  out.messages_replaced = s.stat_replaced;
  out.clients = s.stat_clients;
  out.accept_errors = s.stat_accept_errors;
  return out;
}

}  // namespace vergence::live

#include "vergence/app/link_options.hpp"

#include "vergence/app/cli_checks.hpp"
#include "vergence/app/command.hpp"
#include "vergence/transport/error.hpp"

namespace vergence::app {

void add_link_options(CLI::App* c, LinkOptions& o) {
  auto* can = c->add_option("--can", o.can, "CAN interface (SocketCAN), e.g. can0 or vcan0");
  auto* usb = c->add_option_function<std::string>(
                   "--usb",
                   [&o](const std::string& s) {
                     o.usb = s;
                     o.usb_given = true;
                   },
                   "USB device VID:PID[:SERIAL] (default 1209:0001)")
                  ->expected(0, 1);
  usb->each([&o](const std::string&) { o.usb_given = true; });
  auto* serial = c->add_option("--serial", o.serial, "serial device, e.g. /dev/ttyACM0");
  can->excludes(usb)->excludes(serial);
  usb->excludes(serial);
  c->add_option("--baud", o.baud, "serial baud rate")
      ->capture_default_str()
      ->check(unsigned_integer(50, 12'000'000));
  c->add_option("--node", o.node, "head controller node id")
      ->capture_default_str()
      ->check(unsigned_integer(1, 126));
  c->add_option("--timeout", o.timeout_s, "seconds to wait for replies")
      ->capture_default_str()
      ->check(finite_number(0.001, 3600.0));
}

bool link_given(const LinkOptions& o) {
  return !o.can.empty() || o.usb_given || !o.serial.empty();
}

transport::LinkSpec spec_of(const LinkOptions& o, bool promiscuous) {
  transport::LinkSpec s;
  s.baud = o.baud;
  s.promiscuous = promiscuous;
  s.node_id = static_cast<std::uint8_t>(o.node);
  if (!o.can.empty()) {
    s.kind = transport::LinkSpec::Kind::can;
    s.target = o.can;
  } else if (o.usb_given) {
    s.kind = transport::LinkSpec::Kind::usb;
    s.target = o.usb;
  } else if (!o.serial.empty()) {
    s.kind = transport::LinkSpec::Kind::serial;
    s.target = o.serial;
  } else {
    throw usage_error(
        "say how to reach the head controller: --can IFACE, --usb [VID:PID[:SERIAL]] "
        "or --serial DEV");
  }
  return s;
}

std::unique_ptr<Session> open_session(const LinkOptions& o, bool heartbeat,
                                      const TapFactory& make_tap) {
  auto s = std::make_unique<Session>();
  try {
    s->connection = transport::open_connection(spec_of(o));
  } catch (const transport::LinkBusyError& e) {
    throw device_error(e.what());  // another program owns the link
  } catch (const transport::LinkError& e) {
    throw device_error(e.what());
  }
  link::ClientOptions co;
  co.node_id = static_cast<std::uint8_t>(o.node);
  co.hello_timeout =
      std::chrono::duration_cast<transport::Duration>(std::chrono::duration<double>{o.timeout_s});
  co.command_timeout = co.hello_timeout;
  co.heartbeat = heartbeat;
  s->client = std::make_unique<link::Client>(*s->connection.channel, co);
  if (make_tap) s->connection.channel->set_frame_tap(make_tap(*s->connection.channel));
  try {
    s->client->connect();
  } catch (const link::ClientError& e) {
    throw device_error(e.what());  // silent, or refused us (version, schema): the device's side
  }
  return s;
}

}  // namespace vergence::app

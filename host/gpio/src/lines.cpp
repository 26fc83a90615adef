#include "vergence/gpio/lines.hpp"

#include "vergence/common/read_file.hpp"
#include "vergence/common/yaml_reader.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <gpiod.hpp>

namespace vergence::gpio {
namespace {

constexpr const char* kConsumer = "vergence";

std::string describe(const LineConfig& c) {
  return c.chip + ":" + (c.offset ? std::to_string(*c.offset) : c.line_name);
}

gpiod::line find(const LineConfig& config) {
  try {
    gpiod::chip chip{config.chip, gpiod::chip::OPEN_LOOKUP};
    if (!chip) throw GpioError{"no GPIO chip '" + config.chip + "' (see `gpiodetect`)"};
    gpiod::line line;
    if (config.offset) {
      if (*config.offset >= chip.num_lines())
        throw GpioError{"GPIO chip " + config.chip + " has " + std::to_string(chip.num_lines()) +
                        " lines; there is no line " + std::to_string(*config.offset)};
      line = chip.get_line(*config.offset);
    } else {
      line = chip.find_line(config.line_name);
      if (!line)
        throw GpioError{"GPIO chip " + config.chip + " has no line named '" + config.line_name +
                        "' (see `gpioinfo " + config.chip + "`)"};
    }
    return line;
  } catch (const std::system_error& e) {
    throw GpioError{"cannot open GPIO " + describe(config) + ": " + e.what()};
  }
}

std::bitset<32> flags_for(const LineConfig& c) {
  return c.active_low ? gpiod::line_request::FLAG_ACTIVE_LOW : std::bitset<32>{};
}

using common::yaml::Reader;

void throw_gpio_error(const common::yaml::Problem& p) {
  throw GpioError{p.message()};
}

LineConfig parse_line(const Reader& r, const YAML::Node& node, const std::string& key) {
  r.expect_map(node, key, "a mapping {chip: ..., line: ..., active_low: ...}");
  r.expect_keys(node, key, {"chip", "line", "active_low"});
  LineConfig c;
  const YAML::Node chip = node["chip"];
  if (!chip.IsDefined() || !chip.IsScalar() || chip.Scalar().empty())
    r.fail(chip.IsDefined() ? chip : node, key + ".chip",
           "expected a chip name such as gpiochip0, got " + Reader::shown(chip));
  c.chip = chip.Scalar();
  const YAML::Node line = node["line"];
  if (!line.IsDefined() || !line.IsScalar() || line.Scalar().empty())
    r.fail(line.IsDefined() ? line : node, key + ".line",
           "expected a line offset (0, 1, ...) or a line name, got " + Reader::shown(line));
  const std::string& text = line.Scalar();
  if (text.find_first_not_of("0123456789") == std::string::npos)
    c.offset = static_cast<unsigned>(r.integer(line, key + ".line", 0, 9999));
  else
    c.line_name = text;
  if (const YAML::Node low = node["active_low"]) c.active_low = r.boolean(low, key + ".active_low");
  return c;
}

template <class T>
T parse_positive(const Reader& r, const YAML::Node& node, const std::string& key) {
  return T{r.integer(node, key, 1, 10'000'000)};
}

}  // namespace

GpioConfig parse_gpio_config(const YAML::Node& gpio, const std::string& source) {
  const Reader r{source, throw_gpio_error};
  GpioConfig config;
  if (!gpio || gpio.IsNull()) return config;
  r.expect_map(gpio, "gpio", "a mapping of named lines");
  r.expect_keys(
      gpio, "gpio",
      {"camera_trigger", "trigger_pulse_us", "estop", "head_reset", "head_boot0", "reset_hold_ms"});
  const auto line = [&](const char* key, std::optional<LineConfig>& out) {
    if (const YAML::Node n = gpio[key]) out = parse_line(r, n, std::string{"gpio."} + key);
  };
  line("camera_trigger", config.camera_trigger);
  line("estop", config.estop);
  line("head_reset", config.head_reset);
  line("head_boot0", config.head_boot0);
  if (const YAML::Node n = gpio["trigger_pulse_us"])
    config.trigger_pulse = parse_positive<std::chrono::microseconds>(r, n, "gpio.trigger_pulse_us");
  if (const YAML::Node n = gpio["reset_hold_ms"])
    config.reset_hold = parse_positive<std::chrono::milliseconds>(r, n, "gpio.reset_hold_ms");
  if (config.head_boot0 && !config.head_reset)
    r.fail(gpio["head_boot0"], "gpio.head_boot0",
           "needs gpio.head_reset (BOOT0 is sampled at reset)");
  return config;
}

GpioConfig parse_gpio_text(const std::string& yaml_text, const std::string& source) {
  const Reader r{source, throw_gpio_error};
  const YAML::Node root = r.load(yaml_text, common::kMaxYamlFileBytes, 16, "a robot file");
  if (!root.IsMap()) return {};
  return parse_gpio_config(root["gpio"], source);
}

GpioConfig load_gpio_config(const std::string& yaml_file) {
  const common::FileText file = common::read_file_bounded(yaml_file, common::kMaxYamlFileBytes);
  if (!file.ok) throw GpioError{yaml_file + ": the GPIO file " + file.error};
  return parse_gpio_text(file.text, yaml_file);
}

struct OutputLine::Impl {
  gpiod::line line;
};

OutputLine::OutputLine(const LineConfig& config, const std::string& consumer, bool initial_active)
    : impl_{std::make_unique<Impl>()}, description_{describe(config)} {
  impl_->line = find(config);
  try {
    impl_->line.request({consumer, gpiod::line_request::DIRECTION_OUTPUT, flags_for(config)},
                        initial_active ? 1 : 0);
  } catch (const std::system_error& e) {
    throw GpioError{"cannot request GPIO " + description_ + " as an output (is it used by " +
                    impl_->line.consumer() + "?): " + e.what()};
  }
}

OutputLine::~OutputLine() = default;

void OutputLine::set(bool active) {
  impl_->line.set_value(active ? 1 : 0);
}
bool OutputLine::get() const {
  return impl_->line.get_value() != 0;
}

CameraTrigger::CameraTrigger(const LineConfig& config, std::chrono::microseconds pulse_width)
    : line_{config, std::string{kConsumer} + "-trigger", false}, width_{pulse_width} {}

std::uint64_t CameraTrigger::begin_pulse() {
  line_.set(true);
  return ++pulses_;
}

void CameraTrigger::end_pulse() {
  line_.set(false);
}

std::uint64_t CameraTrigger::pulse() {
  const auto n = begin_pulse();
  std::this_thread::sleep_for(width_);
  end_pulse();
  return n;
}

struct EstopMonitor::Impl {
  gpiod::line line;
  int stop_fd = -1;
  std::atomic<bool> engaged{false};
  ~Impl() {
    if (stop_fd >= 0) ::close(stop_fd);
  }
};

EstopMonitor::EstopMonitor(const LineConfig& config, Callback on_edge)
    : impl_{std::make_unique<Impl>()} {
  impl_->line = find(config);
  try {
    impl_->line.request({std::string{kConsumer} + "-estop", gpiod::line_request::EVENT_BOTH_EDGES,
                         flags_for(config)});
  } catch (const std::system_error& e) {
    throw GpioError{"cannot request GPIO " + describe(config) + " for e-stop edges: " + e.what()};
  }
  impl_->engaged = impl_->line.get_value() != 0;
  impl_->stop_fd = eventfd(0, EFD_CLOEXEC);
  if (impl_->stop_fd < 0) throw GpioError{"eventfd for the e-stop monitor failed"};
  thread_ = std::thread{[this, on_edge = std::move(on_edge)] {
    std::array<pollfd, 2> fds{
        {{impl_->line.event_get_fd(), POLLIN, 0}, {impl_->stop_fd, POLLIN, 0}}};
    for (;;) {
      if (::poll(fds.data(), fds.size(), -1) < 0) continue;
      if ((fds[1].revents & POLLIN) != 0) return;
      if ((fds[0].revents & POLLIN) == 0) continue;
      const auto event = impl_->line.event_read();
      // With FLAG_ACTIVE_LOW libgpiod reports edges of the logical value: rising = engaged.
      const EstopEvent e{event.event_type == gpiod::line_event::RISING_EDGE, event.timestamp};
      impl_->engaged = e.engaged;
      edges_.fetch_add(1);
      if (on_edge) on_edge(e);
    }
  }};
}

EstopMonitor::~EstopMonitor() {
  const std::uint64_t one = 1;
  [[maybe_unused]] auto r = ::write(impl_->stop_fd, &one, sizeof one);
  if (thread_.joinable()) thread_.join();
}

bool EstopMonitor::engaged() const {
  return impl_->engaged.load();
}

HeadRecovery::HeadRecovery(const LineConfig& reset, const std::optional<LineConfig>& boot0,
                           std::chrono::milliseconds reset_hold)
    : reset_{reset, std::string{kConsumer} + "-head-reset", false}, hold_{reset_hold} {
  if (boot0) boot0_.emplace(*boot0, std::string{kConsumer} + "-head-boot0", false);
}

void HeadRecovery::pulse_reset() {
  reset_.set(true);
  std::this_thread::sleep_for(hold_);  // NRST must be held for a minimum time: a timed output
  reset_.set(false);
}

void HeadRecovery::reset_to_application() {
  if (boot0_) boot0_->set(false);
  pulse_reset();
}

void HeadRecovery::reset_to_rom_bootloader() {
  if (!boot0_)
    throw GpioError{"no head_boot0 line is configured: the ROM bootloader cannot be selected"};
  boot0_->set(true);
  pulse_reset();
}

void HeadRecovery::release_boot0() {
  if (boot0_) boot0_->set(false);
}

bool HeadRecovery::boot0_active() const {
  return boot0_ && boot0_->get();
}

}  // namespace vergence::gpio

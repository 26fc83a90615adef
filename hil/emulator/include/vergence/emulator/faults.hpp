// Fault injection: what can go wrong, when, and how it is described in YAML or on the command
// line. The emulator applies the faults of a schedule at their times, in simulated time, drawing
// every random decision from the run's seed, so a faulty run is as reproducible as a clean one.
//
// Link faults act on whole frames of a direction (host_to_node, node_to_host or both):
//   frame_loss    probability   each frame is dropped with this probability
//   corruption    probability, bits
//                               each frame gets `bits` random bit flips with this probability;
//                               on the message-level in-process link the receiver's CRC check is
//                               modelled (the frame is dropped and counted as corrupt)
//   delay         delay_s, jitter_s
//                               each frame is delivered delay_s + U(0, jitter_s) later (frames may
//                               overtake each other when the jitter exceeds their spacing)
//   duplication   probability   each frame is delivered twice with this probability
//   reorder       probability   a frame is held back and delivered after the next one
//   bus_off       —             the bus is off: nothing is delivered, the node's sends fail
//   host_silence  —             the host's frames never arrive (the watchdog's test)
// Plant faults act on an axis (by name):
//   encoder_glitch counts       the counter jumps by `counts` at start_s (instantaneous)
//   encoder_dead   —            the counter freezes
//   motor_jam      —            the load seizes; the motor stalls against it
//   limit_stuck    switch, state
//                               the named switch (e.g. max) reads `active` or `inactive`
// And:
//   reset          —            power cycle of the head controller at start_s
//
// Every fault has start_s (default 0) and duration_s (default: to the end of the run;
// instantaneous faults ignore it).
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace vergence::emulator {

enum class FaultKind : std::uint8_t {
  frame_loss,
  corruption,
  delay,
  duplication,
  reorder,
  bus_off,
  host_silence,
  encoder_glitch,
  encoder_dead,
  motor_jam,
  limit_stuck,
  reset,
};

enum class LinkDirection : std::uint8_t { both, host_to_node, node_to_host };

struct FaultSpec {
  FaultKind kind = FaultKind::frame_loss;
  double start_s = 0.0;
  double duration_s = std::numeric_limits<double>::infinity();
  LinkDirection direction = LinkDirection::both;
  double probability = 1.0;
  std::uint32_t bits = 1;
  double delay_s = 0.0;
  double jitter_s = 0.0;
  std::string axis;
  std::int64_t counts = 1;
  std::string limit_switch;
  bool stuck_active = true;

  bool is_link_fault() const { return kind <= FaultKind::host_silence; }
  bool is_instant() const { return kind == FaultKind::encoder_glitch || kind == FaultKind::reset; }
  bool active_at(double t_s) const { return t_s >= start_s && t_s < start_s + duration_s; }
};

const char* to_string(FaultKind kind);

// Parses a `faults:` list (the whole file may also be just the list). Errors are
// plant::ConfigError naming the file, line, key and what was expected.
std::vector<FaultSpec> parse_faults_yaml(std::string_view yaml_text, std::string_view source_name);
std::vector<FaultSpec> load_faults_yaml(const std::filesystem::path& path);

// Parses one --fault flag: "kind,key=value,..." with the YAML keys, e.g.
//   "frame_loss,start_s=1,duration_s=2,probability=0.2,direction=node_to_host"
//   "motor_jam,axis=pan,start_s=0.5"
// Errors are plant::ConfigError with file "--fault".
FaultSpec parse_fault_flag(std::string_view text);

// Checks that axis faults name axes of the robot (and switches of that axis).
struct AxisNames {
  std::string axis;
  std::vector<std::string> switches;
};
void check_fault_targets(const std::vector<FaultSpec>& faults, const std::vector<AxisNames>& axes,
                         std::string_view source_name);

// The help text that lists every fault and its keys (for vergence-hil --help).
std::string fault_help();

}  // namespace vergence::emulator

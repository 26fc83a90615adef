// The emulated head controller (firmware core, the board's bootloader logic, the default robot's
// plant) on its own thread, paced to the wall clock, serving headlink's stream framing on an
// in-process stream pair — a node for tests that drive it with a real, threaded link::Client.
#pragma once

#include <atomic>
#include <string>
#include <thread>

#include "vergence/emulator/core_firmware.hpp"
#include "vergence/emulator/emulator.hpp"
#include "vergence/emulator/stream_bridge.hpp"
#include "vergence/plant/config.hpp"
#include "vergence/transport/inprocess.hpp"

namespace vergence::test {

class EmulatedNode {
 public:
  static constexpr std::uint8_t kNode = 10;

  EmulatedNode(const std::string& robot_file, emulator::EmulatorOptions options = {})
      : robot_(plant::load_robot_config(robot_file)),
        emu_(robot_, std::move(options),
             emulator::core_firmware(emulator::controller_config_for(robot_), nullptr,
                                     fw::NodeIdentity{.node_id = kNode})),
        pipe_(transport::make_in_process_stream_pair()),
        bridge_(*pipe_.b, emu_.link(), kNode),
        thread_([this] {
          emu_.run_realtime(0.0, stop_, [this] {
            bridge_.pump(emu_.now_us());
            if (power_cut_.exchange(false)) emu_.power_cycle();
            in_bootloader_ = emu_.in_bootloader();
            running_major_ = emu_.running_image().version.major;
            const auto pan = emu_.plant().find_axis("pan");
            if (pan) {
              pan_rad_ = emu_.plant().axis(*pan).state().output_angle_rad;
              pan_rad_s_ = emu_.plant().axis(*pan).state().output_speed_rad_s;
            }
          });
        }) {}
  ~EmulatedNode() {
    stop_ = true;
    thread_.join();
  }
  EmulatedNode(const EmulatedNode&) = delete;
  EmulatedNode& operator=(const EmulatedNode&) = delete;

  transport::StreamTransport& host_end() { return *pipe_.a; }
  void cut_power() { power_cut_ = true; }
  bool in_bootloader() const { return in_bootloader_; }
  int running_major() const { return running_major_; }
  // The pan axis's true angle and speed (the plant's ground truth).
  double pan_rad() const { return pan_rad_; }
  double pan_rad_s() const { return pan_rad_s_; }

 private:
  plant::RobotParams robot_;
  emulator::Emulator emu_;
  transport::InProcessStreamPair pipe_;
  emulator::StreamBridge bridge_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> power_cut_{false};
  std::atomic<bool> in_bootloader_{false};
  std::atomic<int> running_major_{0};
  std::atomic<double> pan_rad_{0.0};
  std::atomic<double> pan_rad_s_{0.0};
  std::thread thread_;
};

}  // namespace vergence::test

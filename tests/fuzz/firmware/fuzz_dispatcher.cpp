// Fuzzes the headlink dispatcher with arbitrary message sequences: input = repeated
// { u8 message id, u8 length, length payload bytes }. Nothing may crash, and whatever the
// messages do, a faulted axis never has its bridge on.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "../../firmware/core/sim_hal.hpp"
#include "vergence/fw/dispatcher.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vergence::fw;
  test::SimHal sim;
  Hal hal = sim.hal();
  ControllerConfig cfg = test::sim_config();
  test::configure_sim_motors(sim, cfg);
  Controller c(hal);
  c.start(cfg);
  Dispatcher d(c, hal, cfg);
  d.begin(NodeIdentity{}, 1);
  std::size_t at = 0;
  while (at + 2 <= size) {
    const std::uint8_t id = data[at];
    const std::size_t len = std::min<std::size_t>(data[at + 1], size - at - 2);
    sim.incoming.push_back({id, std::vector<std::uint8_t>(data + at + 2, data + at + 2 + len)});
    at += 2 + len;
    for (int k = 0; k < 20; ++k) {
      c.tick();
      sim.advance_plant();
      const ControllerStatus s = c.status();
      for (std::size_t i = 0; i < kAxisCount; ++i) {
        if (s.axes[i].state == DriveState::fault &&
            (sim.last_out.gpio_out & gpio_out::axis_enable(i)) != 0) {
          std::abort();
        }
      }
    }
    d.poll();
  }
  return 0;
}

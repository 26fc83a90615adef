// Firmware update throughput: `vergence head flash`'s updater (host/link/updater.hpp) writing an
// image that fills the application slot (190 KiB) to the emulated head controller (firmware core
// + the board's bootloader logic, paced to the wall clock) over the in-process stream link, with
// 0 % and 5 % of the frames lost in each direction, one BootWrite in flight at a time (window 1,
// stop-and-wait) and eight (the default).
//   bytes_per_second       image bytes / wall seconds of the whole update (BootEnter to the new
//                          application's Hello; parameters not kept)
//   seconds_per_image      the same, as the time one update takes
// The in-process link has no bandwidth limit of its own: what bounds the rate is the round trip
// to the emulated node (and, with loss, the waits for lost answers), which is what the window
// hides; window 1 is the stop-and-wait the updater did before.
// BM_FlashOverSerialLine runs the same update over a link of known capacity (tests/support/
// paced_stream.hpp: a 1 Mbaud serial line, 100 kB/s each way) and adds
//   line_bytes_per_second  the line's capacity host -> node
//   share_of_line          bytes_per_second / line_bytes_per_second: how much of what the line
//                          could carry became image bytes (framing, the answers' waits and lost
//                          frames take the rest)
//   wire_bytes_per_image_byte  everything the host wrote per image byte: framing, heartbeats,
//                          time sync and chunks sent again after a lost or late answer
// Measured, never asserted.
#include <benchmark/benchmark.h>

#include <string>

#include "emulated_node.hpp"
#include "paced_stream.hpp"
#include "test_image.hpp"
#include "vergence/link/client.hpp"
#include "vergence/link/updater.hpp"
#include "vergence/plant/config.hpp"
#include "vergence/transport/channel.hpp"

namespace {

using namespace vergence;
using namespace std::chrono_literals;

// One update per iteration over `host_end` (the emulated node's, or a paced wrapper of it).
void flash_full_slot(benchmark::State& state, bool paced_line) {
  const int loss_percent = static_cast<int>(state.range(0));
  const auto window = static_cast<std::size_t>(state.range(1));
  emulator::EmulatorOptions options;
  if (loss_percent > 0) {
    options.faults.push_back(emulator::parse_fault_flag("frame_loss,probability=" +
                                                        std::to_string(loss_percent / 100.0)));
  }
  test::EmulatedNode node(plant::default_robot_config_path(VERGENCE_SOURCE_DIR), options);
  test::PacedStream line{node.host_end(), 1'000'000.0};
  auto channel = paced_line ? transport::make_stream_channel(line)
                            : transport::make_stream_channel(node.host_end());
  link::ClientOptions client_options;
  client_options.command_timeout = 100ms;
  link::Client client(*channel, client_options);
  client.connect();
  std::uint8_t major = 10;
  double image_bytes = 0, seconds = 0;
  for (auto _ : state) {
    const auto img = link::check_firmware_image(
        boot::test::make_image({++major, 0, 0}, 190u * 1024u), "bench image");
    link::UpdateOptions update;
    update.keep_params = false;
    update.window = window;
    update.retries = 30;
    const auto start = std::chrono::steady_clock::now();
    const link::UpdateResult r = link::update_firmware(client, img, update);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    benchmark::DoNotOptimize(r);
    image_bytes += static_cast<double>(img.bytes.size());
  }
  state.counters["bytes_per_second"] = image_bytes / seconds;
  state.counters["seconds_per_image"] = seconds / static_cast<double>(state.iterations());
  if (paced_line) {
    state.counters["line_bytes_per_second"] = line.bytes_per_second();
    state.counters["share_of_line"] = image_bytes / seconds / line.bytes_per_second();
    state.counters["wire_bytes_per_image_byte"] =
        static_cast<double>(line.bytes_written()) / image_bytes;
  }
}

void BM_FlashFullSlot(benchmark::State& state) {
  flash_full_slot(state, false);
}
void BM_FlashOverSerialLine(benchmark::State& state) {
  flash_full_slot(state, true);
}

BENCHMARK(BM_FlashOverSerialLine)
    ->ArgNames({"loss_percent", "window"})
    ->Args({0, 1})
    ->Args({0, 8})
    ->Args({5, 1})
    ->Args({5, 8})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();
BENCHMARK(BM_FlashFullSlot)
    ->ArgNames({"loss_percent", "window"})
    ->Args({0, 1})
    ->Args({0, 8})
    ->Args({5, 1})
    ->Args({5, 8})
    ->Iterations(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
BENCHMARK_MAIN();

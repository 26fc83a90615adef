// headlink benchmarks: encode and decode of every message, CAN fragmentation and reassembly
// at classic and FD MTUs, stream framing and deframing throughput. Measured here, never
// asserted on in a test. Run with --benchmark_format=json for machine-readable numbers.
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "headlink/can.hpp"
#include "headlink/messages.hpp"
#include "headlink/stream.hpp"

namespace {

using namespace headlink;

// A message with every byte of its payload set (not all zeros, not the defaults).
template <Message M>
M busy_message() {
  std::array<std::uint8_t, kMaxPayloadBytes> bytes{};
  for (std::size_t i = 0; i < bytes.size(); ++i)
    bytes[i] = static_cast<std::uint8_t>(i * 37U);
  M m{};
  // Keep only what decodes: enums and bools have a narrow range, so fall back to defaults.
  if (decode(std::span<const std::uint8_t>(bytes.data(), max_payload_size<M>()), m) != Error::ok) {
    m = M{};
  }
  return m;
}

template <Message M>
void BM_Encode(benchmark::State& state) {
  const M m = busy_message<M>();
  std::array<std::uint8_t, kMaxPayloadBytes> buf{};
  for (auto _ : state) {
    auto r = encode(m, buf);
    benchmark::DoNotOptimize(r);
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(max_payload_size<M>()));
}

template <Message M>
void BM_Decode(benchmark::State& state) {
  const M m = busy_message<M>();
  std::array<std::uint8_t, kMaxPayloadBytes> buf{};
  const auto enc = encode(m, buf);
  const std::span<const std::uint8_t> payload(buf.data(), enc.value);
  for (auto _ : state) {
    M out{};
    auto e = decode(payload, out);
    benchmark::DoNotOptimize(e);
    benchmark::DoNotOptimize(out);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(enc.value));
}

template <class... Ms>
void register_codec(MessageList<Ms...> /*list*/) {
  (benchmark::RegisterBenchmark((std::string("encode/") + std::string(Ms::kInfo.name)).c_str(),
                                BM_Encode<Ms>),
   ...);
  (benchmark::RegisterBenchmark((std::string("decode/") + std::string(Ms::kInfo.name)).c_str(),
                                BM_Decode<Ms>),
   ...);
}

void BM_CanRoundTrip(benchmark::State& state) {
  const auto mtu = static_cast<std::size_t>(state.range(0));
  const auto size = static_cast<std::size_t>(state.range(1));
  std::vector<std::uint8_t> payload(size);
  for (std::size_t i = 0; i < size; ++i)
    payload[i] = static_cast<std::uint8_t>(i);
  can::Reassembler<8> rx;
  const can::CanId id{can::Priority::nominal, 0x20, 10, 1};
  std::uint8_t tid = 0;
  std::uint64_t now = 0;
  std::size_t delivered = 0;
  for (auto _ : state) {
    (void)can::send_transfer(id, tid, payload, mtu, [&](const can::Frame& f) {
      delivered += rx.push(f, now).complete ? 1U : 0U;
    });
    tid = static_cast<std::uint8_t>((tid + 1U) & can::kTransferIdMask);
    now += 5000;
  }
  if (delivered != static_cast<std::size_t>(state.iterations()))
    state.SkipWithError("a transfer was lost");
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(size));
  state.counters["frames_per_transfer"] = static_cast<double>(can::frame_count(size, mtu));
}
BENCHMARK(BM_CanRoundTrip)
    ->ArgNames({"mtu", "bytes"})
    ->Args({8, 4})
    ->Args({8, 54})
    ->Args({8, 160})
    ->Args({64, 54})
    ->Args({64, 160});

void BM_StreamEncode(benchmark::State& state) {
  const auto size = static_cast<std::size_t>(state.range(0));
  std::vector<std::uint8_t> payload(size);
  for (std::size_t i = 0; i < size; ++i)
    payload[i] = static_cast<std::uint8_t>(i % 7U);
  std::array<std::uint8_t, stream::kMaxEncodedBytes> out{};
  for (auto _ : state) {
    auto r = stream::encode_frame(0x20, 10, 1, payload, out);
    benchmark::DoNotOptimize(r);
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(size));
}
BENCHMARK(BM_StreamEncode)->Arg(4)->Arg(54)->Arg(160);

void BM_StreamDeframe(benchmark::State& state) {
  const auto size = static_cast<std::size_t>(state.range(0));
  std::vector<std::uint8_t> payload(size);
  for (std::size_t i = 0; i < size; ++i)
    payload[i] = static_cast<std::uint8_t>(i % 7U);
  std::array<std::uint8_t, stream::kMaxEncodedBytes> out{};
  const auto enc = stream::encode_frame(0x20, 10, 1, payload, out);
  const std::span<const std::uint8_t> bytes(out.data(), enc.value);
  stream::Deframer d;
  std::size_t frames = 0;
  for (auto _ : state) {
    frames += d.push(bytes, 0, [](const Envelope& e) { benchmark::DoNotOptimize(e); });
  }
  if (frames != static_cast<std::size_t>(state.iterations()))
    state.SkipWithError("a frame was lost");
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(enc.value));
}
BENCHMARK(BM_StreamDeframe)->Arg(4)->Arg(54)->Arg(160);

[[maybe_unused]] const int kRegistered = (register_codec(Catalogue{}), 0);

}  // namespace

BENCHMARK_MAIN();

// Fuzz target: the stream deframer, fed the input a byte at a time. Every good frame must
// re-encode and deframe to itself, and is handed to the decoders.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "headlink/messages.hpp"
#include "headlink/stream.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  headlink::stream::Deframer d;
  for (std::size_t i = 0; i < size; ++i) {
    const auto r = d.push(data[i], i);
    if (!r.complete) continue;
    const headlink::Envelope& e = r.frame;
    if (e.payload.size() > headlink::kMaxPayloadBytes) __builtin_trap();
    (void)headlink::dispatch(e.message_id, e.payload, [](const auto&) {});
    std::array<std::uint8_t, headlink::stream::kMaxEncodedBytes> out{};
    const auto enc =
        headlink::stream::encode_frame(e.message_id, e.source, e.destination, e.payload, out);
    if (!enc.ok()) __builtin_trap();
    headlink::stream::Deframer again;
    std::size_t frames = 0;
    again.push(std::span<const std::uint8_t>(out.data(), enc.value), 0,
               [&](const headlink::Envelope& back) {
                 if (back.payload.size() != e.payload.size()) __builtin_trap();
                 for (std::size_t k = 0; k < e.payload.size(); ++k) {
                   if (back.payload[k] != e.payload[k]) __builtin_trap();
                 }
                 ++frames;
               });
    if (frames != 1) __builtin_trap();
  }
  return 0;
}

// Fuzz target: the CAN reassembler. Input = frames, each as flags (bit 0 FD), 29-bit id (4
// bytes LE), data length, data, time step in ms (the format headlink-vectors writes seeds
// in). Every frame must be accepted or refused with a typed error; completed transfers must
// fit the capacity and are handed to the decoders.
#include <cstddef>
#include <cstdint>
#include <span>

#include "headlink/can.hpp"
#include "headlink/messages.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  headlink::can::Reassembler<3> rx({headlink::kHostNodeId, (size & 1U) != 0U, 50'000});
  std::uint64_t now_us = 0;
  std::size_t i = 0;
  while (i + 6 <= size) {
    headlink::can::Frame f;
    f.fd = (data[i] & 1U) != 0U;
    f.id = static_cast<std::uint32_t>(data[i + 1]) | static_cast<std::uint32_t>(data[i + 2]) << 8 |
           static_cast<std::uint32_t>(data[i + 3]) << 16 |
           static_cast<std::uint32_t>(data[i + 4]) << 24;
    const std::size_t n = data[i + 5];
    i += 6;
    const std::size_t avail = size - i < n ? size - i : n;
    f.size = static_cast<std::uint8_t>(avail < f.data.size() ? avail : f.data.size());
    for (std::size_t k = 0; k < f.size; ++k)
      f.data[k] = data[i + k];
    i += avail;
    if (i < size) now_us += 1000U * data[i++];
    const auto r = rx.push(f, now_us);
    if (r.complete) {
      if (r.error != headlink::Error::ok) __builtin_trap();
      if (r.transfer.payload.size() > headlink::kMaxPayloadBytes + 2) __builtin_trap();
      (void)headlink::dispatch(r.transfer.message_id, r.transfer.payload, [](const auto&) {});
    }
    if ((data[0] & 0x80U) != 0U) (void)rx.expire(now_us);
  }
  return 0;
}

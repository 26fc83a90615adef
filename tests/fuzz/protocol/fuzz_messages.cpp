// Fuzz target: the message decoders. Input = message id byte, then the payload. Every input
// must decode or be refused with a typed error, and whatever decodes must re-encode to bytes
// that decode to the same message.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "headlink/messages.hpp"

namespace {

struct ReEncode {
  template <class M>
  void operator()(const M& m) const {
    std::array<std::uint8_t, headlink::kMaxPayloadBytes> buf{};
    const auto enc = headlink::encode(m, buf);
    if (!enc.ok() || enc.value > headlink::max_payload_size<M>()) __builtin_trap();
    M back{};
    if (headlink::decode(std::span<const std::uint8_t>(buf.data(), enc.value), back) !=
            headlink::Error::ok ||
        !(back == m)) {
      __builtin_trap();
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::span<const std::uint8_t> payload(data + 1, size - 1);
  const headlink::Error e = headlink::dispatch(data[0], payload, ReEncode{});
  if (e == headlink::Error::unknown_message && headlink::is_known_message(data[0])) {
    __builtin_trap();
  }
  return 0;
}

// Instantiates the whole of headlink once with the project's warnings (see CMakeLists.txt).
// It links nothing in; a firmware that needs a symbol from here has a bug.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "headlink/can.hpp"
#include "headlink/crc.hpp"
#include "headlink/link.hpp"
#include "headlink/messages.hpp"
#include "headlink/stream.hpp"

namespace headlink::selfcheck {

namespace {

template <class M>
std::size_t round_trip(std::span<std::uint8_t> buf) {
  const M m{};
  const auto r = encode(m, buf);
  M back{};
  return r.ok() && decode(std::span<const std::uint8_t>(buf.data(), r.value), back) == Error::ok &&
                 back == m
             ? 1U
             : 0U;
}

template <class... Ms>
std::size_t round_trip_all(MessageList<Ms...> /*list*/, std::span<std::uint8_t> buf) {
  return (round_trip<Ms>(buf) + ...);
}

class CountingFrames final : public can::FrameSink {
 public:
  bool send_frame(const can::Frame& f) override {
    bytes_ += f.size;
    return true;
  }
  [[nodiscard]] std::size_t bytes() const { return bytes_; }

 private:
  std::size_t bytes_ = 0;
};

}  // namespace

std::size_t run(std::span<std::uint8_t> buf);
std::size_t run(std::span<std::uint8_t> buf) {
  std::size_t count = round_trip_all(Catalogue{}, buf);
  count += static_cast<std::size_t>(
      dispatch(MessageId::heartbeat, buf.first(4), [](const auto& /*m*/) {}) == Error::ok);
  can::Reassembler<4> rx;
  can::TransferIds ids;
  (void)can::send_message(Odometry{}, kDefaultHeadNodeId, kHostNodeId, ids, can::kClassicMtu,
                          [&](const can::Frame& f) { count += rx.push(f, 0).complete ? 1U : 0U; });
  stream::Deframer deframer;
  std::array<std::uint8_t, stream::kMaxEncodedBytes> out{};
  const auto enc = stream::encode_message(Heartbeat{}, kHostNodeId, kDefaultHeadNodeId, out);
  count += deframer.push(std::span<const std::uint8_t>(out.data(), enc.value), 0,
                         [](const Envelope& /*e*/) {});
  CountingFrames frames;
  can::Transmitter tx(frames, kDefaultHeadNodeId);
  (void)send(tx, AxisStates{}, kHostNodeId);
  return count + frames.bytes() + crc32(buf);
}

}  // namespace headlink::selfcheck

// CAN mapping: identifiers, fragmentation over every MTU, reassembly of interleaved transfers
// through a channel that loses, reorders and duplicates frames, timeouts and typed errors.
#include "headlink/can.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <vector>

namespace headlink::can {
namespace {

constexpr std::array<std::size_t, 8> kMtus{8, 12, 16, 20, 24, 32, 48, 64};

std::vector<Frame> fragment(const CanId& id, std::uint8_t tid,
                            const std::vector<std::uint8_t>& payload, std::size_t mtu) {
  std::vector<Frame> frames;
  EXPECT_EQ(send_transfer(id, tid, payload, mtu, [&](const Frame& f) { frames.push_back(f); }),
            Error::ok);
  return frames;
}

std::vector<std::uint8_t> random_payload(std::mt19937_64& rng, std::size_t n) {
  std::vector<std::uint8_t> p(n);
  for (auto& b : p)
    b = static_cast<std::uint8_t>(rng());
  return p;
}

TEST(CanId, PacksEveryFieldAndRoundTrips) {
  const CanId id{Priority::fast, 0x11, 10, 1};
  const std::uint32_t raw = pack_id(id, 5);
  EXPECT_EQ(raw, (2U << 26) | (0x11U << 18) | (1U << 11) | (10U << 4) | 5U);
  const auto back = unpack_id(raw);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back.value.id, id);
  EXPECT_EQ(back.value.padding, 5);
  EXPECT_EQ(unpack_id(0x20000000U).error, Error::bad_framing);
  EXPECT_EQ(unpack_id(pack_id(CanId{Priority::low, 1, kNodeBroadcast, 1})).error,
            Error::bad_framing);
  // A lower identifier wins arbitration: priority dominates the message id.
  EXPECT_LT(pack_id(CanId{Priority::exceptional, 0xFF, 127 - 1, 127}),
            pack_id(CanId{Priority::immediate, 0x00, 0, 0}));
}

TEST(CanLengths, FdLengthsAreValidDlcs) {
  for (std::size_t n = 0; n <= 64; ++n) {
    const std::size_t up = fd_round_up(n);
    EXPECT_GE(up, n);
    EXPECT_TRUE(is_valid_length(up, true)) << n;
    EXPECT_EQ(kDlcToLength[length_to_dlc(up)], up);
  }
  EXPECT_FALSE(is_valid_length(9, false));
  EXPECT_FALSE(is_valid_length(13, true));
  EXPECT_FALSE(is_valid_mtu(7));
  EXPECT_FALSE(is_valid_mtu(13));
  EXPECT_TRUE(is_valid_mtu(64));
}

TEST(CanFragment, SingleFrameHasNoCrcAndStartEndToggle) {
  const std::vector<std::uint8_t> payload{1, 2, 3, 4, 5, 6, 7};
  const auto frames = fragment(CanId{Priority::nominal, 0x02, 10, 1}, 3, payload, kClassicMtu);
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].size, 8);
  EXPECT_EQ(frames[0].data[7], kTailStart | kTailEnd | kTailToggle | 3);
  EXPECT_FALSE(frames[0].fd);
}

TEST(CanFragment, EveryMtuEverySizeRoundTrips) {
  std::mt19937_64 rng(1);
  for (const std::size_t mtu : kMtus) {
    for (std::size_t n = 0; n <= kMaxPayloadBytes; ++n) {
      const auto payload = random_payload(rng, n);
      const CanId id{Priority::nominal, 0x20, 10, 1};
      const auto frames = fragment(id, static_cast<std::uint8_t>(n & 31U), payload, mtu);
      ASSERT_EQ(frames.size(), frame_count(n, mtu)) << "mtu " << mtu << " size " << n;
      std::array<std::size_t, 32> sizes{};
      ASSERT_EQ(frame_sizes(n, mtu, sizes), frames.size());
      Reassembler<2> rx({1, false, 100'000});
      PushResult last;
      for (std::size_t i = 0; i < frames.size(); ++i) {
        EXPECT_EQ(frames[i].size, sizes[i]) << "mtu " << mtu << " size " << n << " frame " << i;
        EXPECT_TRUE(is_valid_length(frames[i].size, frames[i].fd));
        EXPECT_EQ(frames[i].fd, mtu > 8);
        last = rx.push(frames[i], 1000 + i);
        ASSERT_EQ(last.error, Error::ok) << "mtu " << mtu << " size " << n << " frame " << i;
        EXPECT_EQ(last.complete, i + 1 == frames.size());
      }
      ASSERT_TRUE(last.complete);
      EXPECT_EQ(
          std::vector<std::uint8_t>(last.transfer.payload.begin(), last.transfer.payload.end()),
          payload)
          << "mtu " << mtu << " size " << n;
      EXPECT_EQ(last.transfer.source, 10);
      EXPECT_EQ(last.transfer.message_id, 0x20);
      EXPECT_EQ(last.transfer.timestamp_us, 1000U);
    }
  }
}

TEST(CanFragment, RefusesBadArguments) {
  const std::vector<std::uint8_t> big(kMaxPayloadBytes + 1, 0);
  auto ignore = [](const Frame&) {};
  EXPECT_EQ(send_transfer(CanId{}, 0, big, 8, ignore), Error::too_long);
  EXPECT_EQ(send_transfer(CanId{}, 0, {}, 13, ignore), Error::out_of_range);
  EXPECT_EQ(send_transfer(CanId{Priority::low, 1, kNodeBroadcast, 1}, 0, {}, 8, ignore),
            Error::out_of_range);
}

TEST(CanReassembler, InterleavedSourcesAndMessages) {
  std::mt19937_64 rng(2);
  const auto a = random_payload(rng, 60);
  const auto b = random_payload(rng, 45);
  const auto c = random_payload(rng, 30);
  const auto fa = fragment(CanId{Priority::nominal, 0x20, 10, 1}, 1, a, 8);
  const auto fb = fragment(CanId{Priority::nominal, 0x20, 11, 1}, 1, b, 8);
  const auto fc = fragment(CanId{Priority::nominal, 0x22, 10, kNodeBroadcast}, 9, c, 8);
  Reassembler<4> rx;
  std::map<std::pair<int, int>, std::vector<std::uint8_t>> got;
  const std::size_t n = std::max({fa.size(), fb.size(), fc.size()});
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto* fs : {&fa, &fb, &fc}) {
      if (i >= fs->size()) continue;
      const auto r = rx.push((*fs)[i], 10 * i);
      ASSERT_EQ(r.error, Error::ok);
      if (r.complete) {
        got[{r.transfer.source, r.transfer.message_id}] =
            std::vector<std::uint8_t>(r.transfer.payload.begin(), r.transfer.payload.end());
      }
    }
  }
  EXPECT_EQ((got[{10, 0x20}]), a);
  EXPECT_EQ((got[{11, 0x20}]), b);
  EXPECT_EQ((got[{10, 0x22}]), c);
}

TEST(CanReassembler, TypedErrors) {
  std::mt19937_64 rng(3);
  const auto p = random_payload(rng, 30);
  const CanId id{Priority::nominal, 0x20, 10, 1};
  auto frames = fragment(id, 4, p, 8);
  ASSERT_GE(frames.size(), 4U);

  {  // a corrupted byte in a middle frame
    Reassembler<2> rx;
    auto bad = frames;
    bad[1].data[2] ^= 0x10;
    PushResult r;
    for (const auto& f : bad)
      r = rx.push(f, 0);
    EXPECT_EQ(r.error, Error::bad_crc);
    EXPECT_FALSE(r.complete);
    EXPECT_EQ(rx.counters()[Error::bad_crc], 1U);
  }
  {  // a middle frame repeated: ignored as duplicate, transfer still completes
    Reassembler<2> rx;
    EXPECT_EQ(rx.push(frames[0], 0).error, Error::ok);
    EXPECT_EQ(rx.push(frames[1], 0).error, Error::ok);
    EXPECT_EQ(rx.push(frames[1], 0).error, Error::duplicate);
    PushResult r;
    for (std::size_t i = 2; i < frames.size(); ++i)
      r = rx.push(frames[i], 0);
    EXPECT_TRUE(r.complete);
    // the whole transfer again: every frame is a duplicate
    EXPECT_EQ(rx.push(frames[0], 1).error, Error::duplicate);
    EXPECT_EQ(rx.push(frames[1], 1).error, Error::duplicate);
  }
  {  // swapped frames
    Reassembler<2> rx;
    EXPECT_EQ(rx.push(frames[0], 0).error, Error::ok);
    EXPECT_EQ(rx.push(frames[2], 0).error, Error::out_of_order);
    EXPECT_EQ(rx.push(frames[1], 0).error, Error::out_of_order);
  }
  {  // a continuation without its start
    Reassembler<2> rx;
    EXPECT_EQ(rx.push(frames[1], 0).error, Error::out_of_order);
  }
  {  // frames stop for longer than the timeout
    Reassembler<2> rx({1, false, 1000});
    EXPECT_EQ(rx.push(frames[0], 0).error, Error::ok);
    EXPECT_EQ(rx.push(frames[1], 500).error, Error::ok);
    EXPECT_EQ(rx.push(frames[2], 2000).error, Error::out_of_order);
    EXPECT_EQ(rx.counters()[Error::timeout], 1U);
    EXPECT_EQ(rx.push(frames[0], 2100).error, Error::ok);
    EXPECT_EQ(rx.expire(5000), 1U);
    EXPECT_EQ(rx.counters()[Error::timeout], 2U);
  }
  {  // a new start replaces an unfinished transfer
    Reassembler<2> rx;
    EXPECT_EQ(rx.push(frames[0], 0).error, Error::ok);
    const auto other = fragment(id, 5, p, 8);
    PushResult r;
    for (const auto& f : other)
      r = rx.push(f, 0);
    EXPECT_TRUE(r.complete);
    EXPECT_EQ(rx.counters()[Error::incomplete], 1U);
  }
  {  // addressed elsewhere
    Reassembler<2> rx;
    const auto f = fragment(CanId{Priority::nominal, 0x20, 10, 42}, 0, {1, 2}, 8);
    EXPECT_EQ(rx.push(f[0], 0).error, Error::wrong_destination);
    Reassembler<2> monitor({1, true, 1000});
    EXPECT_TRUE(monitor.push(f[0], 0).complete);
  }
  {  // malformed frames
    Reassembler<2> rx;
    Frame empty;
    empty.id = pack_id(id);
    EXPECT_EQ(rx.push(empty, 0).error, Error::bad_framing);
    Frame padded_classic = frames.back();
    padded_classic.id = pack_id(id, 1);
    EXPECT_EQ(rx.push(padded_classic, 0).error, Error::bad_framing);
    Frame no_toggle = fragment(id, 7, {1}, 8)[0];
    no_toggle.data[1] &= static_cast<std::uint8_t>(~kTailToggle);
    EXPECT_EQ(rx.push(no_toggle, 0).error, Error::bad_framing);
  }
  {  // every session busy
    Reassembler<2> rx;
    for (std::uint8_t src = 10; src < 13; ++src) {
      const auto f = fragment(CanId{Priority::nominal, 0x20, src, 1}, 0, p, 8);
      EXPECT_EQ(rx.push(f[0], 0).error, src < 12 ? Error::ok : Error::no_capacity);
    }
  }
}

// Property: over a channel that drops, duplicates and swaps frames, the reassembler never
// delivers a transfer twice and never delivers a wrong payload; without loss or reordering
// it delivers every transfer.
struct ChannelCase {
  double drop;
  double duplicate;
  double swap;
};

void run_channel(std::size_t mtu, const ChannelCase& channel, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  constexpr int kTransfers = 300;
  // (source, seq) -> payload; the payload starts with its seq so a delivery names itself.
  std::map<std::pair<int, int>, std::vector<std::uint8_t>> sent;
  std::vector<Frame> wire;
  std::map<int, std::vector<Frame>> by_source;  // each source's frames in the order it sent
  std::array<TransferIds, 3> ids{};
  for (int t = 0; t < kTransfers; ++t) {
    const int src = 10 + t % 3;
    std::vector<std::uint8_t> payload = random_payload(rng, 4 + rng() % (kMaxPayloadBytes - 4));
    payload[0] = static_cast<std::uint8_t>(t & 0xFF);
    payload[1] = static_cast<std::uint8_t>(t >> 8);
    sent[{src, t}] = payload;
    const CanId id{Priority::nominal, 0x20, static_cast<std::uint8_t>(src), 1};
    std::vector<Frame> frames;
    ASSERT_EQ(send_transfer(id, ids[static_cast<std::size_t>(t % 3)].next(0x20), payload, mtu,
                            [&](const Frame& f) { frames.push_back(f); }),
              Error::ok);
    by_source[src].insert(by_source[src].end(), frames.begin(), frames.end());
    // The three sources' transfers overlap on the bus.
    const std::size_t base = wire.size() > 2 * frames.size() ? wire.size() - frames.size() : 0;
    std::size_t at = base;
    for (const Frame& f : frames) {
      at = std::min(wire.size(), at + 1 + rng() % 2);
      wire.insert(wire.begin() + static_cast<long>(at), f);
    }
  }
  // A source sends its frames in order on a real bus: keep the interleaving pattern of the
  // sources from above, but give each slot the source's next frame in send order.
  std::vector<Frame> ordered;
  std::map<int, std::size_t> next;
  for (const Frame& f : wire) {
    const int s = unpack_id(f.id).value.id.source;
    ordered.push_back(by_source[s][next[s]++]);
  }
  // The channel.
  std::vector<Frame> received;
  for (std::size_t i = 0; i < ordered.size(); ++i) {
    if (u(rng) < channel.drop) continue;
    received.push_back(ordered[i]);
    if (u(rng) < channel.duplicate) received.push_back(ordered[i]);
  }
  for (std::size_t i = 0; i + 1 < received.size(); ++i) {
    if (u(rng) < channel.swap) std::swap(received[i], received[i + 1]);
  }
  Reassembler<4> rx({1, false, 1'000'000});
  std::set<std::pair<int, int>> delivered;
  std::uint64_t now = 0;
  for (const Frame& f : received) {
    const auto r = rx.push(f, now += 100);
    if (!r.complete) continue;
    ASSERT_GE(r.transfer.payload.size(), 2U);
    const int seq = r.transfer.payload[0] | (r.transfer.payload[1] << 8);
    const std::pair<int, int> key{r.transfer.source, seq};
    ASSERT_TRUE(sent.count(key)) << "delivered a transfer that was never sent";
    EXPECT_EQ(std::vector<std::uint8_t>(r.transfer.payload.begin(), r.transfer.payload.end()),
              sent[key])
        << "corrupted delivery, mtu " << mtu;
    EXPECT_TRUE(delivered.insert(key).second) << "delivered twice, mtu " << mtu;
  }
  if (channel.drop == 0.0 && channel.swap == 0.0) {
    EXPECT_EQ(delivered.size(), sent.size()) << "mtu " << mtu;
  } else {
    EXPECT_GT(delivered.size(), 0U);
    EXPECT_GT(rx.counters().errors(), 0U) << "impairments must be seen";
  }
  if (channel.duplicate > 0.0) {
    EXPECT_GT(rx.counters()[Error::duplicate], 0U);
  }
}

TEST(CanReassembler, LossReorderDuplicationOverEveryMtu) {
  const std::array<ChannelCase, 5> cases{ChannelCase{0.0, 0.0, 0.0}, ChannelCase{0.0, 0.2, 0.0},
                                         ChannelCase{0.05, 0.0, 0.0}, ChannelCase{0.0, 0.0, 0.05},
                                         ChannelCase{0.03, 0.1, 0.03}};
  std::uint64_t seed = 100;
  for (const std::size_t mtu : kMtus) {
    for (const auto& c : cases) {
      SCOPED_TRACE(::testing::Message() << "mtu " << mtu << " drop " << c.drop << " dup "
                                        << c.duplicate << " swap " << c.swap);
      run_channel(mtu, c, ++seed);
    }
  }
}

TEST(CanSend, MessageUsesDefaultPriorityAndCountsTransferIds) {
  TransferIds ids;
  std::vector<Frame> frames;
  auto emit = [&](const Frame& f) { frames.push_back(f); };
  ASSERT_EQ(send_message(QuickStop{}, 1, 10, ids, 8, emit), Error::ok);
  ASSERT_EQ(send_message(QuickStop{}, 1, 10, ids, 8, emit), Error::ok);
  ASSERT_EQ(frames.size(), 2U);
  const auto id = unpack_id(frames[0].id).value.id;
  EXPECT_EQ(id.priority, Priority::exceptional);
  EXPECT_EQ(id.message_id, static_cast<std::uint8_t>(MessageId::quick_stop));
  EXPECT_EQ(frames[0].data[frames[0].size - 1U] & kTransferIdMask, 0);
  EXPECT_EQ(frames[1].data[frames[1].size - 1U] & kTransferIdMask, 1);
}

}  // namespace
}  // namespace headlink::can

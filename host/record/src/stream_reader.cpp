// A recording as the typed stream (stream_reader.hpp).
#include "vergence/record/stream_reader.hpp"

#include <memory>
#include <optional>
#include <span>
#include <utility>
#include <variant>

#include "vergence/record/error.hpp"
#include "vergence/topics/cdr.hpp"

namespace vergence::record {
namespace {

using Decoder = std::function<topics::Payload(std::span<const std::uint8_t>)>;

// The decoder of the stream's type named `ros_type`, if it is one.
template <std::size_t... I>
std::optional<Decoder> decoder_for(std::string_view ros_type, std::index_sequence<I...>) {
  std::optional<Decoder> found;
  const auto try_one = [&]<std::size_t K>(std::integral_constant<std::size_t, K>) {
    using T = std::variant_alternative_t<K, topics::Payload>;
    if (!found && T::kRosType == ros_type)
      found = [](std::span<const std::uint8_t> bytes) {
        return topics::Payload{topics::cdr_decode<T>(bytes)};
      };
  };
  (try_one(std::integral_constant<std::size_t, I>{}), ...);
  return found;
}

topics::Time time_of(std::uint64_t ns) {
  topics::Time t;
  t.sec = static_cast<std::int32_t>(ns / 1'000'000'000u);
  t.nanosec = static_cast<std::uint32_t>(ns % 1'000'000'000u);
  return t;
}

}  // namespace

StreamReadStats read_stream(const Reader& reader, const ReadFilter& filter,
                            const std::function<void(const topics::Message&)>& visit) {
  std::map<std::uint16_t, std::optional<Decoder>> decoders;
  for (const auto& [id, ch] : reader.channels()) {
    const auto schema = reader.schemas().find(ch.schema_id);
    if (ch.message_encoding != "cdr" || schema == reader.schemas().end()) {
      decoders[id] = std::nullopt;
      continue;
    }
    decoders[id] = decoder_for(schema->second.name,
                               std::make_index_sequence<std::variant_size_v<topics::Payload>>{});
  }
  StreamReadStats stats;
  reader.for_each_message(filter, [&](const MessageView& m) {
    const auto d = decoders.find(m.channel.id);
    if (d == decoders.end() || !d->second) {
      ++stats.unknown_channels[m.channel.topic];
      return;
    }
    topics::Message msg;
    msg.topic = m.channel.topic;
    msg.stamp = time_of(m.publish_time_ns);
    try {
      msg.payload = std::make_shared<const topics::Payload>((*d->second)(m.data));
    } catch (const topics::CdrError& e) {
      if (stats.undecodable[m.channel.topic]++ == 0)
        stats.first_error[m.channel.topic] =
            "sequence " + std::to_string(m.sequence) + ": " + e.what();
      return;
    }
    ++stats.delivered;
    visit(msg);
  });
  return stats;
}

}  // namespace vergence::record

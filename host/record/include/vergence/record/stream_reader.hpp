// A recording as the typed stream again: each message decoded from its CDR into the host/topics
// type its channel's schema names, handed on as a topics::Message — the source a replay reads.
// What cannot be read is skipped and counted, never fatal: a channel of a type this build does
// not know (or not in cdr), a message whose bytes do not decode (the first error of each
// channel kept, with its sequence, to say what was skipped).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>

#include "vergence/record/reader.hpp"
#include "vergence/topics/bus.hpp"

namespace vergence::record {

struct StreamReadStats {
  std::uint64_t delivered = 0;
  // Topic → messages skipped: its type is not one of the stream's, or it is not cdr.
  std::map<std::string, std::uint64_t> unknown_channels;
  // Topic → messages that did not decode, and the first error ("sequence 12: ...").
  std::map<std::string, std::uint64_t> undecodable;
  std::map<std::string, std::string> first_error;
};

// Reads the messages `filter` selects, in log-time order. RecordError on a corrupt chunk.
StreamReadStats read_stream(const Reader& reader, const ReadFilter& filter,
                            const std::function<void(const topics::Message&)>& visit);

}  // namespace vergence::record

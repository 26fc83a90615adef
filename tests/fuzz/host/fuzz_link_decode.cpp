// Fuzz target for the link's parsers of outside input: candump -L lines and logs, stream
// captures, parameter YAML files, and message decoding for display. Nothing may crash, hang or
// trip a sanitizer; bad input only ever yields an error.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "vergence/link/decode.hpp"
#include "vergence/link/params.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string error;
  (void)vergence::link::parse_candump_line(text, error);
  std::size_t messages = 0;
  const auto sink = [&](const vergence::link::DecodedMessage& m) {
    ++messages;
    (void)vergence::link::describe_message(m.message_id, m.payload);
  };
  {
    std::istringstream in{text};
    (void)vergence::link::decode_candump_log(in, sink);
  }
  {
    std::istringstream in{text};
    (void)vergence::link::decode_stream_capture(in, sink);
  }
  if (size > 0) (void)vergence::link::describe_message(data[0], {data + 1, size - 1});
  try {
    (void)vergence::link::params_from_yaml(text, "fuzz.yaml");
  } catch (const std::runtime_error&) {
  }
  return 0;
}

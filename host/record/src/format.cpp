#include "vergence/record/format.hpp"

#include <cstdio>

namespace vergence::record {

std::string opcode_name(std::uint8_t opcode) {
  switch (static_cast<Opcode>(opcode)) {
    case Opcode::header:
      return "header";
    case Opcode::footer:
      return "footer";
    case Opcode::schema:
      return "schema";
    case Opcode::channel:
      return "channel";
    case Opcode::message:
      return "message";
    case Opcode::chunk:
      return "chunk";
    case Opcode::message_index:
      return "message index";
    case Opcode::chunk_index:
      return "chunk index";
    case Opcode::attachment:
      return "attachment";
    case Opcode::attachment_index:
      return "attachment index";
    case Opcode::statistics:
      return "statistics";
    case Opcode::metadata:
      return "metadata";
    case Opcode::metadata_index:
      return "metadata index";
    case Opcode::summary_offset:
      return "summary offset";
    case Opcode::data_end:
      return "data end";
  }
  char text[16];
  std::snprintf(text, sizeof text, "opcode 0x%02x", static_cast<unsigned>(opcode));
  return text;
}

std::string_view compression_name(Compression compression) {
  switch (compression) {
    case Compression::none:
      return "";
    case Compression::zstd:
      return "zstd";
    case Compression::lz4:
      return "lz4";
  }
  return "";
}

}  // namespace vergence::record

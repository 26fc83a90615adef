// Golden vectors: the encoders must reproduce the checked-in bytes of every message in both
// framings, and the decoders must read the checked-in bytes back. A difference is a wire
// change: if it is intended, bump the protocol version and regenerate the vectors with
//   build/<dir>/protocol/tools/headlink-vectors --vectors tests/protocol/vectors
// (never automatically).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "headlink/can.hpp"
#include "headlink/messages.hpp"
#include "headlink/stream.hpp"
#include "vectors.hpp"

namespace headlink {
namespace {

namespace fs = std::filesystem;

const fs::path kDir = fs::path(VERGENCE_SOURCE_DIR) / "tests/protocol/vectors";

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::uint8_t> parse_hex(const std::string& text) {
  std::vector<std::uint8_t> out;
  std::istringstream in(text);
  std::string tok;
  while (in >> tok)
    out.push_back(static_cast<std::uint8_t>(std::stoul(tok, nullptr, 16)));
  return out;
}

TEST(GoldenVectors, EncodersReproduceTheCheckedInBytes) {
  const auto files = vectors::all_vectors();
  for (const auto& [name, text] : files) {
    const fs::path p = kDir / name;
    ASSERT_TRUE(fs::exists(p)) << p << " is missing: run headlink-vectors --vectors " << kDir;
    EXPECT_EQ(read(p), text) << name
                             << " differs from the encoder output. This is a wire change: if it "
                                "is intended, bump the protocol version and regenerate with "
                                "headlink-vectors --vectors tests/protocol/vectors";
  }
  std::size_t on_disk = 0;
  for (const auto& e : fs::directory_iterator(kDir)) {
    EXPECT_TRUE(files.count(e.path().filename().string()))
        << e.path() << " is not produced by the catalogue any more";
    ++on_disk;
  }
  EXPECT_EQ(on_disk, files.size());
}

template <Message M>
void check_file_decodes() {
  const std::string id =
      vectors::hex(std::array<std::uint8_t, 1>{static_cast<std::uint8_t>(M::kInfo.id)});
  const std::string text = read(kDir / (id + "_" + vectors::snake_name(M::kInfo.name) + ".txt"));
  ASSERT_FALSE(text.empty()) << M::kInfo.name;
  // The second block is the pattern instance.
  const std::string pattern = text.substr(text.find("\n\n") + 2);
  std::istringstream lines(pattern);
  std::string line;
  can::Reassembler<2> rx8({kDefaultHeadNodeId, true, 1000});
  can::Reassembler<2> rx64({kDefaultHeadNodeId, true, 1000});
  stream::Deframer deframer;
  const M expected = vectors::pattern_message<M>();
  int checked = 0;
  while (std::getline(lines, line)) {
    const auto colon = line.find(':');
    if (line.empty() || line[0] == '#' || colon == std::string::npos) continue;
    const std::string key = line.substr(0, colon);
    auto bytes = parse_hex(line.substr(colon + 1));
    M back{};
    if (key == "payload") {
      ASSERT_EQ(decode(std::span<const std::uint8_t>(bytes), back), Error::ok) << M::kInfo.name;
      EXPECT_EQ(back, expected) << M::kInfo.name;
      ++checked;
    } else if (key == "can8" || key == "can64") {
      // "can8: 0x<29-bit id> <data bytes>"
      std::istringstream fields(line.substr(colon + 1));
      std::string id_text;
      fields >> id_text;
      std::string rest;
      std::getline(fields, rest);
      bytes = parse_hex(rest);
      can::Frame f;
      f.id = static_cast<std::uint32_t>(std::stoul(id_text, nullptr, 16));
      f.fd = key == "can64";
      f.size = static_cast<std::uint8_t>(bytes.size());
      std::copy(bytes.begin(), bytes.end(), f.data.begin());
      const auto r = (f.fd ? rx64 : rx8).push(f, 0);
      ASSERT_EQ(r.error, Error::ok) << M::kInfo.name << " " << line;
      if (r.complete) {
        ASSERT_EQ(decode(r.transfer.payload, back), Error::ok);
        EXPECT_EQ(back, expected) << M::kInfo.name << " over " << key;
        ++checked;
      }
    } else if (key == "stream") {
      deframer.push(bytes, 0, [&](const Envelope& e) {
        EXPECT_EQ(e.message_id, static_cast<std::uint8_t>(M::kInfo.id));
        EXPECT_EQ(decode(e.payload, back), Error::ok);
        EXPECT_EQ(back, expected) << M::kInfo.name << " over the stream";
        ++checked;
      });
    }
  }
  EXPECT_EQ(checked, 4) << M::kInfo.name << ": payload, classic, FD and stream";
}

TEST(GoldenVectors, DecodersReadTheCheckedInBytes) {
  []<class... Ms>(MessageList<Ms...>) { (check_file_decodes<Ms>(), ...); }(Catalogue{});
}

TEST(GoldenVectors, SchemaHashIsPinned) {
  // The schema hash changes with any change of the catalogue; schema.txt pins it so such a
  // change is a conscious one (and comes with a version bump).
  const std::string text = read(kDir / "schema.txt");
  EXPECT_NE(text.find(vectors::hex32(kSchemaHash)), std::string::npos)
      << "kSchemaHash = " << vectors::hex32(kSchemaHash) << " but schema.txt says:\n"
      << text;
}

}  // namespace
}  // namespace headlink

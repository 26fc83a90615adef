// headlink-vectors: writes the golden vectors (tests/protocol/vectors/) and the fuzz seed
// corpora (tests/fuzz/corpus/fuzz_headlink_*/) from the catalogue. Run it only when a wire
// change is intended; the vector test fails until you do, and says so.
//   headlink-vectors --vectors tests/protocol/vectors --corpus tests/fuzz/corpus
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "run_tool.hpp"
#include "vectors.hpp"

namespace {

namespace fs = std::filesystem;
using namespace headlink;

bool write_file(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  if (!out) {
    std::fprintf(stderr, "headlink-vectors: cannot write %s\n", path.c_str());
    return false;
  }
  return true;
}

std::string as_string(const std::vector<std::uint8_t>& v) {
  return {v.begin(), v.end()};
}

// Seed format of fuzz_headlink_can: per frame 1 byte flags (bit 0 FD), 4 bytes id LE, 1 byte
// size, the data, then 1 byte time step in ms.
std::string can_seed(const std::vector<can::Frame>& frames) {
  std::string s;
  for (const can::Frame& f : frames) {
    s += static_cast<char>(f.fd ? 1 : 0);
    for (int i = 0; i < 4; ++i)
      s += static_cast<char>((f.id >> (8 * i)) & 0xFFU);
    s += static_cast<char>(f.size);
    s.append(reinterpret_cast<const char*>(f.data.data()), f.size);
    s += static_cast<char>(1);
  }
  return s;
}

bool write_corpus(const fs::path& root) {
  bool ok = true;
  const fs::path msg = root / "fuzz_headlink_messages";
  const fs::path can_dir = root / "fuzz_headlink_can";
  const fs::path stream_dir = root / "fuzz_headlink_stream";
  for (const auto& d : {msg, can_dir, stream_dir})
    fs::create_directories(d);
  [&]<class... Ms>(MessageList<Ms...> /*list*/) {
    (
        [&] {
          const Ms m = vectors::pattern_message<Ms>();
          const std::string name = vectors::snake_name(Ms::kInfo.name);
          // fuzz_headlink_messages: message id, then the payload.
          ok = write_file(msg / name, std::string(1, static_cast<char>(Ms::kInfo.id)) +
                                          as_string(vectors::payload_of(m))) &&
               ok;
        }(),
        ...);
  }(Catalogue{});
  ok = write_file(can_dir / "axis_states_classic",
                  can_seed(vectors::can_frames(vectors::example_axis_states(), 8))) &&
       ok;
  ok = write_file(can_dir / "axis_states_fd",
                  can_seed(vectors::can_frames(vectors::example_axis_states(), 64))) &&
       ok;
  ok = write_file(can_dir / "boot_write_classic",
                  can_seed(vectors::can_frames(vectors::pattern_message<BootWrite>(), 8))) &&
       ok;
  ok = write_file(can_dir / "heartbeat",
                  can_seed(vectors::can_frames(vectors::example_heartbeat(), 8))) &&
       ok;
  ok = write_file(stream_dir / "move_axis",
                  as_string(vectors::stream_bytes(vectors::example_move_axis()))) &&
       ok;
  ok = write_file(stream_dir / "two_frames_and_garbage",
                  "\x13\x37garbage" + std::string(1, '\0') +
                      as_string(vectors::stream_bytes(vectors::example_heartbeat())) +
                      as_string(vectors::stream_bytes(vectors::example_axis_states()))) &&
       ok;
  return ok;
}

}  // namespace

static int tool_main(int argc, char** argv) {
  CLI::App app{"Write headlink's golden vectors and fuzz seed corpora"};
  std::string vectors_dir;
  std::string corpus_dir;
  app.add_option("--vectors", vectors_dir, "directory for the golden vectors");
  app.add_option("--corpus", corpus_dir, "root of the fuzz corpora (tests/fuzz/corpus)");
  CLI11_PARSE(app, argc, argv);
  if (vectors_dir.empty() && corpus_dir.empty()) {
    std::fprintf(stderr,
                 "headlink-vectors: nothing to do; give --vectors DIR and/or --corpus DIR\n");
    return 2;
  }
  bool ok = true;
  if (!vectors_dir.empty()) {
    fs::create_directories(vectors_dir);
    for (const auto& [name, text] : vectors::all_vectors()) {
      ok = write_file(fs::path(vectors_dir) / name, text) && ok;
    }
  }
  if (!corpus_dir.empty()) ok = write_corpus(corpus_dir) && ok;
  return ok ? 0 : 1;
}

int main(int argc, char** argv) {
  return headlink::tools::run_tool("headlink-vectors", tool_main, argc, argv);
}

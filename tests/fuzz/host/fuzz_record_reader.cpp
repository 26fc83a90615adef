// Fuzz target: any bytes as an MCAP file (a recording cut short, damaged on a disk, or made
// by someone else) give either a Reader — whose messages are then read, all of them and by a
// topic and time range — or a RecordError: never a crash, a hang, another exception, a huge
// allocation or a sanitizer report.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "vergence/record/error.hpp"
#include "vergence/record/reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

// The reader reads files: one scratch file per fuzzing process.
const std::filesystem::path& scratch_file() {
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("fuzz_record_reader." + std::to_string(getpid()));
  return path;
}

void read_everything(const vergence::record::Reader& r) {
  std::size_t bytes = 0;
  r.for_each_message({}, [&](const vergence::record::MessageView& m) { bytes += m.data.size(); });
  if (r.channels().empty()) return;
  vergence::record::ReadFilter f;
  f.topics = {r.channels().begin()->second.topic};
  f.start_ns = 1;
  f.end_ns = 1'000'000'000'000;
  (void)r.read_messages(f);
  (void)bytes;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (std::FILE* f = std::fopen(scratch_file().c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  } else {
    return 0;
  }
  vergence::record::ReaderOptions options;
  // A chunk that claims more is refused, not allocated; many overlapping chunks held at once
  // stay within the fuzzer's memory limit.
  options.max_chunk_bytes = 4u << 20;
  try {
    const vergence::record::Reader r{scratch_file(), options};
    try {
      read_everything(r);
    } catch (const vergence::record::RecordError&) {
    }
  } catch (const vergence::record::RecordError&) {
  }
  return 0;
}

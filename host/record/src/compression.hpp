// The chunk compressions of the MCAP registry, through their libraries: zstd (libzstd) and
// lz4 (liblz4's frame format), or none.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vergence/record/format.hpp"

struct ZSTD_CCtx_s;
struct ZSTD_DCtx_s;

namespace vergence::record::detail {

// "", "zstd", "lz4" → the enum; anything else → nullopt.
std::optional<Compression> compression_from_name(std::string_view name);

// One per writer: keeps its zstd context and output buffer from chunk to chunk.
class ChunkCompressor {
 public:
  ChunkCompressor(Compression compression, int zstd_level);
  ~ChunkCompressor();
  ChunkCompressor(const ChunkCompressor&) = delete;
  ChunkCompressor& operator=(const ChunkCompressor&) = delete;

  // The compressed records (for none, `records` itself). Valid until the next call.
  std::span<const std::uint8_t> compress(std::span<const std::uint8_t> records);

 private:
  Compression compression_;
  int zstd_level_;
  ZSTD_CCtx_s* zstd_ = nullptr;
  std::vector<std::uint8_t> out_;
};

// The records of a chunk, decompressed. The output never grows beyond what the data really
// decompresses to, nor beyond `uncompressed_size` or `limit`, so a lying size field cannot make
// it allocate; a size mismatch or corrupt data is a RecordError beginning with `where`.
std::vector<std::uint8_t> decompress_chunk(Compression compression,
                                           std::span<const std::uint8_t> compressed,
                                           std::uint64_t uncompressed_size, std::uint64_t limit,
                                           const std::string& where);

}  // namespace vergence::record::detail

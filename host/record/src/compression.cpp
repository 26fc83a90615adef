#include "compression.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <memory>

#include "vergence/record/error.hpp"

namespace vergence::record::detail {

std::optional<Compression> compression_from_name(std::string_view name) {
  if (name.empty()) return Compression::none;
  if (name == "zstd") return Compression::zstd;
  if (name == "lz4") return Compression::lz4;
  return std::nullopt;
}

ChunkCompressor::ChunkCompressor(Compression compression, int zstd_level)
    : compression_(compression), zstd_level_(zstd_level) {
  if (compression_ == Compression::zstd) {
    zstd_ = ZSTD_createCCtx();
    if (zstd_ == nullptr) throw RecordError{"zstd: cannot create a compression context"};
    ZSTD_CCtx_setParameter(zstd_, ZSTD_c_compressionLevel, zstd_level_);
    // The chunk carries its own CRC; zstd's content checksum would only repeat it.
    ZSTD_CCtx_setParameter(zstd_, ZSTD_c_checksumFlag, 0);
  }
}

ChunkCompressor::~ChunkCompressor() {
  ZSTD_freeCCtx(zstd_);
}

std::span<const std::uint8_t> ChunkCompressor::compress(std::span<const std::uint8_t> records) {
  switch (compression_) {
    case Compression::none:
      return records;
    case Compression::zstd: {
      out_.resize(ZSTD_compressBound(records.size()));
      const std::size_t n =
          ZSTD_compress2(zstd_, out_.data(), out_.size(), records.data(), records.size());
      if (ZSTD_isError(n) != 0)
        throw RecordError{std::string{"zstd: cannot compress a chunk: "} + ZSTD_getErrorName(n)};
      return {out_.data(), n};
    }
    case Compression::lz4: {
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = records.size();  // lets a reader size its buffer
      prefs.compressionLevel = 0;                    // the fast default
      out_.resize(LZ4F_compressFrameBound(records.size(), &prefs));
      const std::size_t n =
          LZ4F_compressFrame(out_.data(), out_.size(), records.data(), records.size(), &prefs);
      if (LZ4F_isError(n) != 0)
        throw RecordError{std::string{"lz4: cannot compress a chunk: "} + LZ4F_getErrorName(n)};
      return {out_.data(), n};
    }
  }
  return records;
}

namespace {

// The output buffer of a streaming decompression: starts small, doubles as the data fills it,
// never beyond `cap`.
class GrowingOutput {
 public:
  GrowingOutput(std::uint64_t expected, std::size_t compressed) : cap_(expected) {
    const std::uint64_t first = std::max<std::uint64_t>(std::uint64_t{64} * 1024, 8 * compressed);
    out_.resize(static_cast<std::size_t>(std::min(cap_, first)));
  }
  // Room for more output; false when the buffer is at its cap and full.
  bool make_room() {
    if (filled_ < out_.size()) return true;
    if (out_.size() >= cap_) return false;
    out_.resize(static_cast<std::size_t>(std::min<std::uint64_t>(cap_, 2 * out_.size())));
    return true;
  }
  std::uint8_t* free_space() { return out_.data() + filled_; }
  std::size_t free_bytes() const { return out_.size() - filled_; }
  void produced(std::size_t n) { filled_ += n; }
  std::size_t filled() const { return filled_; }
  std::vector<std::uint8_t> take() {
    out_.resize(filled_);
    return std::move(out_);
  }

 private:
  std::uint64_t cap_;
  std::vector<std::uint8_t> out_;
  std::size_t filled_ = 0;
};

struct ZstdDctxFree {
  void operator()(ZSTD_DCtx* d) const { ZSTD_freeDCtx(d); }
};
struct Lz4DctxFree {
  void operator()(LZ4F_dctx* d) const { LZ4F_freeDecompressionContext(d); }
};

[[noreturn]] void too_much(const std::string& where, std::uint64_t expected) {
  throw RecordError{where + "decompresses to more than the " + std::to_string(expected) +
                    " bytes its header says"};
}

std::vector<std::uint8_t> unzstd(std::span<const std::uint8_t> in, std::uint64_t expected,
                                 const std::string& where) {
  const std::unique_ptr<ZSTD_DCtx, ZstdDctxFree> dctx{ZSTD_createDCtx()};
  if (!dctx) throw RecordError{where + "zstd: cannot create a decompression context"};
  GrowingOutput out{expected, in.size()};
  ZSTD_inBuffer input{in.data(), in.size(), 0};
  std::size_t last = 1;  // 0 once a frame is complete
  while (input.pos < input.size || last != 0) {
    std::uint8_t spill = 0;  // one byte past a full buffer: is there more than expected?
    const bool room = out.make_room();
    ZSTD_outBuffer output{room ? out.free_space() : &spill, room ? out.free_bytes() : 1, 0};
    const std::size_t before = input.pos;
    last = ZSTD_decompressStream(dctx.get(), &output, &input);
    if (ZSTD_isError(last) != 0)
      throw RecordError{where + "zstd data are corrupt: " + ZSTD_getErrorName(last)};
    if (!room && output.pos > 0) too_much(where, expected);
    if (room) out.produced(output.pos);
    if (input.pos == input.size && last != 0 && output.pos == 0 && input.pos == before)
      throw RecordError{where + "the zstd data end inside a frame"};
  }
  if (out.filled() != expected)
    throw RecordError{where + "decompresses to " + std::to_string(out.filled()) +
                      " bytes, its header says " + std::to_string(expected)};
  return out.take();
}

std::vector<std::uint8_t> unlz4(std::span<const std::uint8_t> in, std::uint64_t expected,
                                const std::string& where) {
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION)) != 0)
    throw RecordError{where + "lz4: cannot create a decompression context"};
  const std::unique_ptr<LZ4F_dctx, Lz4DctxFree> dctx{raw};
  GrowingOutput out{expected, in.size()};
  std::size_t at = 0;
  std::size_t hint = 1;  // 0 once a frame is complete
  while (at < in.size() || hint != 0) {
    std::uint8_t spill = 0;
    const bool room = out.make_room();
    std::size_t produced = room ? out.free_bytes() : 1;
    std::size_t consumed = in.size() - at;
    hint = LZ4F_decompress(dctx.get(), room ? out.free_space() : &spill, &produced, in.data() + at,
                           &consumed, nullptr);
    if (LZ4F_isError(hint) != 0)
      throw RecordError{where + "lz4 data are corrupt: " + LZ4F_getErrorName(hint)};
    if (!room && produced > 0) too_much(where, expected);
    if (room) out.produced(produced);
    at += consumed;
    if (at == in.size() && hint != 0 && produced == 0 && consumed == 0)
      throw RecordError{where + "the lz4 data end inside a frame"};
  }
  if (out.filled() != expected)
    throw RecordError{where + "decompresses to " + std::to_string(out.filled()) +
                      " bytes, its header says " + std::to_string(expected)};
  return out.take();
}

}  // namespace

std::vector<std::uint8_t> decompress_chunk(Compression compression,
                                           std::span<const std::uint8_t> compressed,
                                           std::uint64_t uncompressed_size, std::uint64_t limit,
                                           const std::string& where) {
  if (uncompressed_size > limit)
    throw RecordError{where + "says it holds " + std::to_string(uncompressed_size) +
                      " bytes uncompressed, more than this reader's limit of " +
                      std::to_string(limit)};
  switch (compression) {
    case Compression::none:
      if (compressed.size() != uncompressed_size)
        throw RecordError{where + "holds " + std::to_string(compressed.size()) +
                          " bytes of records uncompressed, its header says " +
                          std::to_string(uncompressed_size)};
      return {compressed.begin(), compressed.end()};
    case Compression::zstd:
      return unzstd(compressed, uncompressed_size, where);
    case Compression::lz4:
      return unlz4(compressed, uncompressed_size, where);
  }
  return {};
}

}  // namespace vergence::record::detail

#include "vergence/boot/updater.hpp"

#include "headlink/crc.hpp"
#include "headlink/sha256.hpp"

namespace vergence::boot {
namespace {

using headlink::BootError;
using headlink::MessageId;
namespace image = headlink::image;

constexpr std::uint32_t kHeaderBytes = static_cast<std::uint32_t>(image::kHeaderAreaBytes);

}  // namespace

std::uint32_t Updater::capacity() const {
  std::uint32_t total = 0;
  for (const SectorSpan& s : config_.sectors)
    total += s.bytes;
  return total < config_.slot.capacity ? total : config_.slot.capacity;
}

SlotCheck Updater::check_slot() const {
  SlotCheck out;
  const auto head = flash_.read(config_.slot.address, kHeaderBytes);
  if (head.size() != kHeaderBytes) {
    out.check = image::Check::truncated;
    return out;
  }
  const auto decoded = image::decode(head);
  out.header = decoded.header;
  out.check = decoded.check;
  if (out.check != image::Check::ok) return out;
  out.check = image::check_header(decoded.header, config_.slot);
  if (out.check != image::Check::ok) return out;
  // check_header bounds image_size by the slot: the whole image is inside the flash read.
  const auto whole = flash_.read(config_.slot.address, kHeaderBytes + decoded.header.image_size);
  if (whole.size() != kHeaderBytes + decoded.header.image_size) {
    out.check = image::Check::truncated;
    return out;
  }
  // The one check the host runs on the file too (headlink/image.hpp).
  out.check = image::check_image(whole, target()).check;
  const image::VectorTable vt = image::vector_table(whole.subspan(kHeaderBytes));
  out.initial_sp = vt.initial_sp;
  out.reset_vector = vt.reset_vector;
  return out;
}

headlink::BootAck Updater::ack(std::uint16_t tag, MessageId request, BootError error,
                               std::uint32_t detail) const {
  headlink::BootAck a;
  a.tag = tag;
  a.request = request;
  a.error = error;
  a.detail = detail;
  return a;
}

headlink::BootAck Updater::erase(const headlink::BootErase& m) {
  state_ = State::idle;
  next_offset_ = 0;
  if (m.image_size <= kHeaderBytes || m.image_size > capacity()) {
    return ack(m.tag, MessageId::boot_erase, BootError::image_too_large, capacity());
  }
  // In address order: the header's sector goes first, so the old image is invalid from the
  // first erase on, whatever happens next.
  for (const SectorSpan& s : config_.sectors) {
    if (s.base >= config_.slot.address + m.image_size) break;
    if (!flash_.erase_sector(s.base)) {
      return ack(m.tag, MessageId::boot_erase, BootError::flash_error, s.base);
    }
  }
  header_area_.fill(0xFF);
  image_bytes_ = m.image_size;
  state_ = State::erased;
  return ack(m.tag, MessageId::boot_erase, BootError::ok, 0);
}

headlink::BootAck Updater::write(const headlink::BootWrite& m) {
  const auto data = m.data.view();
  if (state_ != State::erased) {
    return ack(m.tag, MessageId::boot_write, BootError::bad_offset, next_offset_);
  }
  const bool last = m.offset + data.size() == image_bytes_;
  if (m.offset != next_offset_ || data.empty() || m.offset + data.size() > image_bytes_ ||
      (data.size() % 4 != 0 && !last)) {
    return ack(m.tag, MessageId::boot_write, BootError::bad_offset, next_offset_);
  }
  std::size_t i = 0;
  // The header area stays in RAM until verify.
  for (; i < data.size() && m.offset + i < kHeaderBytes; ++i)
    header_area_[m.offset + i] = data[i];
  if (i < data.size()) {
    // Word-align the rest: pad a short last chunk with 0xFF (erased flash).
    std::array<std::uint8_t, headlink::kBootChunkBytes + 4> buf{};
    buf.fill(0xFF);
    const std::size_t rest = data.size() - i;
    for (std::size_t k = 0; k < rest; ++k)
      buf[k] = data[i + k];
    const std::size_t padded = (rest + 3) & ~std::size_t{3};
    const std::uint32_t address = config_.slot.address + m.offset + static_cast<std::uint32_t>(i);
    if (!flash_.program(address, std::span<const std::uint8_t>(buf.data(), padded))) {
      state_ = State::idle;
      return ack(m.tag, MessageId::boot_write, BootError::flash_error, next_offset_);
    }
  }
  next_offset_ = m.offset + static_cast<std::uint32_t>(data.size());
  return ack(m.tag, MessageId::boot_write, BootError::ok, next_offset_);
}

headlink::BootAck Updater::verify(const headlink::BootVerify& m) {
  if (state_ == State::verified && m.image_size == image_bytes_) {
    // A repeated verify (the host lost our ack): the slot speaks for itself.
    const SlotCheck c = check_slot();
    return ack(m.tag, MessageId::boot_verify, c.valid() ? BootError::ok : BootError::bad_image,
               static_cast<std::uint32_t>(c.check));
  }
  if (state_ != State::erased || m.image_size != image_bytes_ || next_offset_ != image_bytes_) {
    return ack(m.tag, MessageId::boot_verify, BootError::not_verified, next_offset_);
  }
  // The image as the host sent it: header area from RAM, payload from flash.
  const std::uint32_t payload_bytes = image_bytes_ - kHeaderBytes;
  const auto payload = flash_.read(config_.slot.address + kHeaderBytes, payload_bytes);
  if (payload.size() != payload_bytes) {
    return ack(m.tag, MessageId::boot_verify, BootError::flash_error, 0);
  }
  headlink::Crc32 crc;
  crc.update(header_area_);
  crc.update(payload);
  if (crc.value() != m.crc32) {
    return ack(m.tag, MessageId::boot_verify, BootError::crc_mismatch, crc.value());
  }
  headlink::Sha256 sha;
  sha.update(header_area_);
  sha.update(payload);
  if (sha.finish() != m.sha256) {
    return ack(m.tag, MessageId::boot_verify, BootError::sha256_mismatch, crc.value());
  }
  // The image's own header: for this board and slot, and describing exactly these bytes.
  const auto decoded = image::decode(header_area_);
  image::Check check = decoded.check;
  if (check == image::Check::ok) check = image::check_header(decoded.header, config_.slot);
  if (check == image::Check::ok && decoded.header.image_size != payload_bytes) {
    check = image::Check::bad_size;
  }
  if (check == image::Check::ok) check = image::check_payload(decoded.header, payload);
  // The jump's own check, before the header makes the slot look valid.
  if (check == image::Check::ok)
    check = image::check_vector_table(decoded.header, payload, target());
  if (check != image::Check::ok) {
    return ack(m.tag, MessageId::boot_verify, BootError::bad_image,
               static_cast<std::uint32_t>(check));
  }
  // Everything checks: the header makes the slot valid.
  if (!flash_.program(config_.slot.address, header_area_)) {
    state_ = State::idle;
    return ack(m.tag, MessageId::boot_verify, BootError::flash_error, 0);
  }
  const SlotCheck c = check_slot();
  if (!c.valid()) {
    state_ = State::idle;
    return ack(m.tag, MessageId::boot_verify, BootError::bad_image,
               static_cast<std::uint32_t>(c.check));
  }
  state_ = State::verified;
  return ack(m.tag, MessageId::boot_verify, BootError::ok, crc.value());
}

headlink::BootAck Updater::jump(const headlink::BootJump& m) {
  const SlotCheck c = check_slot();
  if (!c.valid()) {
    return ack(m.tag, MessageId::boot_jump,
               state_ == State::erased ? BootError::not_verified : BootError::bad_image,
               static_cast<std::uint32_t>(c.check));
  }
  return ack(m.tag, MessageId::boot_jump, BootError::ok, 0);
}

}  // namespace vergence::boot

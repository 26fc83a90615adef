#include "vergence/emulator/bootloader.hpp"

#include <algorithm>
#include <exception>

#include "headlink/crc.hpp"
#include "headlink/sha256.hpp"
#include "vergence/board/flash_layout.hpp"
#include "vergence/emulator/flash.hpp"

namespace vergence::emulator {

namespace layout = board::layout;

namespace {

constexpr std::uint32_t kSlotBase = layout::kAppSlotBase;
constexpr std::uint32_t kSlotBytes = layout::kAppSlotBytes;

// The sectors the slot covers, in address order (sectors 4 and 5).
constexpr std::array<boot::SectorSpan, 2> kSlotSectors{{
    {layout::kSectors[4].base, layout::kSectors[4].bytes},
    {layout::kSectors[5].base, layout::kSectors[5].bytes},
}};
static_assert(kSlotSectors[0].base == kSlotBase);
static_assert(kSlotSectors[0].bytes + kSlotSectors[1].bytes == kSlotBytes);

bool inside(std::uint32_t address, std::size_t bytes) {
  return address >= kSlotBase && address - kSlotBase <= kSlotBytes &&
         bytes <= kSlotBytes - (address - kSlotBase);
}

}  // namespace

SlotFlash::SlotFlash(std::filesystem::path backing_file)
    : bytes_(load_flash_file(backing_file, kSlotBytes, "application slot image")),
      backing_file_(std::move(backing_file)) {}

SlotFlash::~SlotFlash() {
  // A clean exit keeps every programmed word (a kill keeps what the last persist() stored).
  if (unstored_programs_ == 0) return;
  try {
    persist();
  } catch (const std::exception&) {
    // Nothing to report to from a destructor; the file holds the last stored state.
  }
}

bool SlotFlash::erase_sector(std::uint32_t sector_base) {
  for (const auto& s : kSlotSectors) {
    if (s.base != sector_base) continue;
    std::fill_n(bytes_.begin() + (s.base - kSlotBase), s.bytes, std::uint8_t{0xFF});
    ++erase_count_;
    persist();
    return true;
  }
  return false;
}

bool SlotFlash::program(std::uint32_t address, std::span<const std::uint8_t> data) {
  if (address % 4 != 0 || data.size() % 4 != 0 || !inside(address, data.size())) return false;
  const auto begin = bytes_.begin() + (address - kSlotBase);
  // Programming a word that is not erased is a programming-sequence error on the STM32F4.
  if (!std::all_of(begin, begin + static_cast<std::ptrdiff_t>(data.size()),
                   [](std::uint8_t b) { return b == 0xFF; })) {
    return false;
  }
  std::copy(data.begin(), data.end(), begin);
  ++program_count_;
  // Each store is a whole snapshot, so the file always holds the slot as it was at one moment.
  // Erases and the header (written last, by verify: it makes the slot valid) are stored at once;
  // payload words every kProgramsPerStore programs, as a power cut a moment earlier would have
  // left them (the bootloader's session does not survive a restart: the update starts over).
  ++unstored_programs_;
  if (address < kSlotBase + headlink::image::kHeaderAreaBytes ||
      unstored_programs_ >= kProgramsPerStore) {
    persist();
  }
  return true;
}

std::span<const std::uint8_t> SlotFlash::read(std::uint32_t address, std::size_t bytes) const {
  if (!inside(address, bytes)) return {};
  return std::span<const std::uint8_t>(bytes_).subspan(address - kSlotBase, bytes);
}

void SlotFlash::persist() {
  store_flash_file(backing_file_, bytes_);
  unstored_programs_ = 0;
}

boot::UpdaterConfig head_controller_updater_config() {
  return {layout::kAppSlot, kSlotSectors, layout::kSramBase, layout::kSramBytes};
}

std::vector<std::uint8_t> stand_in_image(headlink::image::Version version) {
  constexpr std::size_t kPayload = 1024;
  std::vector<std::uint8_t> image(headlink::image::kHeaderAreaBytes + kPayload, 0);
  auto put_u32 = [&](std::size_t at, std::uint32_t v) {
    for (std::size_t i = 0; i < 4; ++i)
      image[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  };
  const std::size_t vt = headlink::image::kHeaderAreaBytes;
  put_u32(vt + 0, layout::kSramBase + layout::kSramBytes);  // initial stack pointer
  put_u32(vt + 4, layout::kAppVectorsBase + 0x200u + 1u);   // reset handler, Thumb
  headlink::image::stamp(image, layout::kAppSlot, version, "vergence-hil");
  return image;
}

bool program_image(boot::Updater& updater, std::span<const std::uint8_t> image) {
  headlink::BootErase erase;
  erase.image_size = static_cast<std::uint32_t>(image.size());
  if (updater.erase(erase).error != headlink::BootError::ok) return false;
  for (std::size_t off = 0; off < image.size(); off += headlink::kBootChunkBytes) {
    headlink::BootWrite w;
    w.offset = static_cast<std::uint32_t>(off);
    w.data.assign(
        image.subspan(off, std::min<std::size_t>(headlink::kBootChunkBytes, image.size() - off)));
    if (updater.write(w).error != headlink::BootError::ok) return false;
  }
  headlink::BootVerify v;
  v.image_size = static_cast<std::uint32_t>(image.size());
  v.crc32 = headlink::crc32(image);
  v.sha256 = headlink::Sha256::digest(image);
  return updater.verify(v).error == headlink::BootError::ok;
}

BootloaderFirmware::BootloaderFirmware(fw::Hal& hal, SlotFlash& slot, const headlink::Hello& hello)
    : hal_(hal), updater_(slot, head_controller_updater_config()), server_(updater_, hello, *this) {
  server_.begin(hal_.clock.now_us());
}

void BootloaderFirmware::servo_tick() {
  // Nothing in the bootloader drives a motor: every output stays off.
  fw::ServoInputs in;
  hal_.servo.read_servo_inputs(in);
  hal_.servo.write_servo_outputs(fw::ServoOutputs{});
}

void BootloaderFirmware::poll() {
  fw::ReceivedMessage m;
  while (hal_.transport.receive(m)) {
    server_.handle(static_cast<std::uint8_t>(m.message_id), m.payload, hal_.clock.now_us());
  }
  const std::uint64_t now = hal_.clock.now_us();
  server_.poll(now);
  if (server_.reset_due(now)) reset_ = ResetRequest::reset;
}

template <class M>
void BootloaderFirmware::send_message(const M& m) {
  std::array<std::uint8_t, headlink::max_payload_size<M>()> buf{};
  const auto n = headlink::encode(m, buf);
  if (!n.ok()) return;
  hal_.transport.send(static_cast<std::uint16_t>(M::kInfo.id),
                      std::span<const std::uint8_t>(buf.data(), n.value));
}

}  // namespace vergence::emulator

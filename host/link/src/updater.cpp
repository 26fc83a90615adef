#include "vergence/link/updater.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <thread>

#include "headlink/crc.hpp"
#include "headlink/sha256.hpp"

namespace vergence::link {

namespace {

namespace image = headlink::image;
using headlink::BootError;
using Phase = UpdateProgress::Phase;

constexpr std::uint32_t kProbeOffset = 0xFFFF'FFFFu;

std::string boot_error_text(BootError e) {
  switch (e) {
    case BootError::ok:
      return "ok";
    case BootError::not_in_bootloader:
      return "the node is not in its bootloader";
    case BootError::bad_magic:
      return "BootEnter without the magic number";
    case BootError::image_too_large:
      return "the image does not fit the application slot";
    case BootError::bad_offset:
      return "a chunk out of order";
    case BootError::flash_error:
      return "the flash controller reported an error";
    case BootError::crc_mismatch:
      return "the CRC-32 of what was written differs from the image's";
    case BootError::sha256_mismatch:
      return "the SHA-256 of what was written differs from the image's";
    case BootError::not_verified:
      return "the image is not verified";
    case BootError::bad_image:
      return "the image was refused";
  }
  return "unknown error " + std::to_string(static_cast<int>(e));
}

image::Version firmware_version(const headlink::Hello& h) {
  return {h.firmware_major, h.firmware_minor, h.firmware_patch};
}

// The wait for the n-th try of a step: the first timeout, then half as long again each time
// (capped at 8 times the first), so a lossy link is retried quickly and a slow one given time.
transport::Duration backoff(transport::Duration first, int attempt) {
  transport::Duration d = first;
  for (int i = 0; i < attempt && d < 8 * first; ++i)
    d = d * 3 / 2;
  return std::min(d, 8 * first);
}

std::string ms(transport::Duration d) {
  return std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(d).count()) + " ms";
}

// The parameter ids of the head controller's table (the layout read_all_params() reads: node
// parameters at 0x00-0x3F, axis a's at 0x100 (a + 1) + 0x00-0x3F, six axes).
std::vector<std::uint16_t> parameter_ids() {
  constexpr std::uint32_t kBlock = 0x100, kFieldsPerBlock = 0x40, kBlocks = 1 + 6;
  std::vector<std::uint16_t> ids;
  for (std::uint32_t b = 0; b < kBlocks; ++b) {
    for (std::uint32_t f = 0; f < kFieldsPerBlock; ++f)
      ids.push_back(static_cast<std::uint16_t>(b * kBlock + f));
  }
  return ids;
}

class Session {
 public:
  Session(Client& client, const FirmwareImage& img, const UpdateOptions& options)
      : client_(client),
        image_(img),
        options_(options),
        reply_timeout_(options.reply_timeout > transport::Duration::zero()
                           ? options.reply_timeout
                           : client.command_timeout()),
        retries_(std::max(1, options.retries)),
        window_(std::max<std::size_t>(1, options.window)) {}

  UpdateResult run();

 private:
  void report(Phase phase, std::size_t done) const {
    if (options_.progress) options_.progress({phase, done, image_.bytes.size()});
  }
  void check_cancelled(std::size_t at) const {
    if (options_.cancelled && options_.cancelled()) {
      throw UpdateInterrupted("update interrupted at " + std::to_string(at) + " of " +
                              std::to_string(image_.bytes.size()) +
                              " bytes; the head controller stays in its bootloader — run the same "
                              "`vergence head flash` again to resume");
    }
  }
  // Calls `f(timeout)` until it returns without a timeout, at most retries_ times, the timeout
  // growing from `first` (backoff()). Any other error ends it at once.
  template <class F>
  auto with_retries(transport::Duration first, const char* what, F f, bool grow = true) {
    for (int attempt = 0;; ++attempt) {
      try {
        return f(grow ? backoff(first, attempt) : first);
      } catch (const ClientError& e) {
        if (e.kind() != ClientError::Kind::timeout) throw;
        if (attempt + 1 >= retries_) {
          throw UpdateError(std::string{"no answer from the head controller to "} + what +
                            " after " + std::to_string(retries_) + " tries (" + e.what() +
                            "); check the link, then run the same `vergence head flash` again");
        }
      }
    }
  }
  // A boot step with retries on a missing answer (every boot step may be repeated: see
  // docs/flashing.md). A step with a timeout of its own (erase, verify: already what the
  // slowest board needs) keeps it; the others start at reply_timeout_ and grow.
  template <class M>
  headlink::BootAck step(M m, transport::Duration own_timeout = transport::Duration::zero()) {
    const bool own = own_timeout != transport::Duration::zero();
    return with_retries(
        own ? own_timeout : reply_timeout_, M::kInfo.name.data(),
        [&](transport::Duration t) { return client_.boot_step(m, t); }, !own);
  }
  // The bootloader's next expected offset, or nothing when the application answers.
  std::optional<std::uint32_t> probe(transport::Duration timeout) {
    headlink::BootWrite w;
    w.offset = kProbeOffset;
    const headlink::BootAck a = client_.boot_step(w, timeout);
    if (a.error == BootError::not_in_bootloader) return std::nullopt;
    return a.detail;
  }
  // Waits until the node answers as its bootloader (want_bootloader) or as its application.
  std::optional<std::uint32_t> wait_for(bool want_bootloader, const char* what) {
    const auto deadline = transport::SteadyClock::now() + options_.reboot_timeout;
    const transport::Duration poll =
        std::min<transport::Duration>(reply_timeout_, std::chrono::milliseconds{200});
    while (transport::SteadyClock::now() < deadline) {
      try {
        const auto p = probe(poll);
        if (p.has_value() == want_bootloader) return p;
      } catch (const ClientError& e) {
        if (e.kind() != ClientError::Kind::timeout) throw;
      }
      // Not yet rebooted: the old side answered at once, ask again after a moment.
      std::this_thread::sleep_for(std::chrono::milliseconds{20});
    }
    throw UpdateError(std::string{"the head controller did not come back "} + what + " within " +
                      ms(options_.reboot_timeout) +
                      " (check the link; if it stays silent, recover it over SWD or the ROM "
                      "DFU: docs/flashing.md)");
  }
  // The node's Hello as it is now (asked for: the one it sent at boot may have been lost).
  headlink::Hello hello() {
    return with_retries(reply_timeout_, "Hello",
                        [&](transport::Duration t) { return client_.request_hello(t); });
  }
  // Sends the bootloader back to the application it still holds (nothing was erased) and waits
  // for the application's Hello; then throws `why` saying where the node is.
  [[noreturn]] void refuse_before_erase(const std::string& why);
  bool write_from(std::size_t offset);
  void erase_and_write();
  BootError verify();
  ParamSet read_params();
  void restore_params(const ParamSet& before);

  Client& client_;
  const FirmwareImage& image_;
  const UpdateOptions& options_;
  transport::Duration reply_timeout_;
  int retries_;
  std::size_t window_;
  UpdateResult result_;
};

void Session::refuse_before_erase(const std::string& why) {
  const headlink::BootAck j = step(headlink::BootJump{});
  if (j.error != BootError::ok) {
    throw UpdateError(why + "; nothing was erased, but the head controller stays in its " +
                      "bootloader: its slot holds no valid application (" +
                      boot_error_text(j.error) + "); flash a valid image");
  }
  wait_for(false, "with its application");
  const headlink::Hello h = hello();
  throw UpdateError(why + "; nothing was erased: the head controller runs its application " +
                    version_string(firmware_version(h)) + " again");
}

// Writes the image from `offset` with up to window_ BootWrites in flight (go-back-N). The
// bootloader takes writes in order and answers each with the next offset it expects, so
//   - an ok answer acknowledges everything up to its chunk's end;
//   - bad_offset naming a later offset means chunks landed whose answers were lost: go on there;
//   - bad_offset naming an earlier offset (not below what it acknowledged) means a chunk was
//     lost: send again from there at once;
//   - no answer at all within the (growing) timeout: send again from the last acknowledged
//     offset, up to retries_ times without progress.
// Returns false when the node does not hold what it acknowledged before (its session is gone)
// and writing started at a resumed offset; the caller then starts over.
bool Session::write_from(std::size_t offset) {
  struct InFlight {
    std::uint16_t tag;
    std::size_t offset;
    std::size_t end;
  };
  const auto& bytes = image_.bytes;
  std::vector<InFlight> flight;
  std::size_t acked = offset;  // the node holds [0, acked)
  std::size_t next = offset;   // the next chunk to send
  int silent = 0;              // timeouts in a row without progress
  const auto rewind = [&](std::size_t to) {
    for (const InFlight& f : flight)
      client_.forget(f.tag);
    flight.clear();
    next = to;
  };
  const auto advance = [&](std::size_t to) {
    if (to <= acked) return;
    result_.bytes_sent += to - acked;
    acked = to;
    silent = 0;
    report(Phase::writing, acked);
    std::erase_if(flight, [&](const InFlight& f) {
      if (f.end > acked) return false;
      client_.forget(f.tag);
      return true;
    });
    if (next < acked) rewind(acked);
  };
  while (acked < bytes.size()) {
    if (options_.cancelled && options_.cancelled()) {
      rewind(acked);  // the answers still to come are dropped
      check_cancelled(acked);
    }
    while (flight.size() < window_ && next < bytes.size()) {
      const std::size_t n = std::min<std::size_t>(headlink::kBootChunkBytes, bytes.size() - next);
      headlink::BootWrite w;
      w.offset = static_cast<std::uint32_t>(next);
      w.data.assign(std::span<const std::uint8_t>(bytes).subspan(next, n));
      flight.push_back({client_.send_request(w), next, next + n});
      next += n;
    }
    std::vector<std::uint16_t> tags;
    for (const InFlight& f : flight)
      tags.push_back(f.tag);
    const auto reply = client_.await_any(tags, backoff(reply_timeout_, silent));
    if (!reply) {
      if (++silent >= retries_) {
        rewind(acked);
        throw UpdateError("no answer from the head controller to BootWrite at offset " +
                          std::to_string(acked) + " after " + std::to_string(retries_) +
                          " tries; check the link, then run the same `vergence head flash` "
                          "again to resume");
      }
      rewind(acked);
      continue;
    }
    const auto it = std::find_if(flight.begin(), flight.end(),
                                 [&](const InFlight& f) { return f.tag == reply->first; });
    const InFlight f = *it;
    flight.erase(it);
    headlink::BootAck a{};
    if (reply->second.message_id != static_cast<std::uint8_t>(headlink::MessageId::boot_ack) ||
        headlink::decode(reply->second.payload, a) != headlink::Error::ok) {
      rewind(acked);
      throw UpdateError("unexpected reply to BootWrite at offset " + std::to_string(f.offset));
    }
    const std::size_t node_next = a.detail;
    if (a.error == BootError::ok && node_next == f.end) {
      advance(f.end);
      continue;
    }
    if (a.error == BootError::bad_offset && node_next != f.offset && node_next >= acked &&
        node_next <= bytes.size()) {
      if (node_next > f.offset) {
        advance(node_next);  // landed before (its answer was lost)
      } else {
        rewind(node_next);  // an earlier chunk was lost on the way
        silent = 0;
      }
      continue;
    }
    rewind(acked);
    if (a.error == BootError::bad_offset && acked == offset && offset != 0) return false;
    throw UpdateError("writing at offset " + std::to_string(f.offset) +
                      " failed: " + boot_error_text(a.error) + " (node expects offset " +
                      std::to_string(a.detail) +
                      "); the head controller stays in its bootloader — run the same "
                      "`vergence head flash` again");
  }
  for (const InFlight& f : flight)
    client_.forget(f.tag);
  return true;
}

void Session::erase_and_write() {
  report(Phase::erasing, 0);
  headlink::BootErase e;
  e.image_size = static_cast<std::uint32_t>(image_.bytes.size());
  const headlink::BootAck a = step(e, options_.erase_timeout);
  if (a.error == BootError::image_too_large) {
    // Refused before anything was erased: the application in the slot is intact.
    refuse_before_erase(
        "the head controller refused the image: " + std::to_string(image_.bytes.size()) +
        " bytes, its slot holds " + std::to_string(a.detail));
  }
  if (a.error != BootError::ok) {
    throw UpdateError("erasing failed: " + boot_error_text(a.error) +
                      "; the head controller stays in its bootloader — run the same `vergence "
                      "head flash` again, or recover it over SWD (docs/flashing.md)");
  }
  result_.resumed_at = 0;
  write_from(0);
}

BootError Session::verify() {
  report(Phase::verifying, image_.bytes.size());
  headlink::BootVerify v;
  v.image_size = static_cast<std::uint32_t>(image_.bytes.size());
  v.crc32 = headlink::crc32(image_.bytes);
  v.sha256 = headlink::Sha256::digest(image_.bytes);
  const headlink::BootAck a = step(v, options_.verify_timeout);
  if (a.error == BootError::bad_image) {
    throw UpdateError("the bootloader refused the image: " +
                      std::string{image::to_string(static_cast<image::Check>(a.detail))} +
                      "; the head controller stays in its bootloader — flash a valid image");
  }
  return a.error;
}

// Every parameter of the table, with up to window_ ParamGets in flight; a question whose answer
// has not come within its (growing) timeout is asked again, the others go on meanwhile.
ParamSet Session::read_params() {
  struct Question {
    std::uint16_t id;
    int tries;
    transport::SteadyClock::time_point deadline;
  };
  const std::vector<std::uint16_t> ids = parameter_ids();
  ParamSet params;
  std::map<std::uint16_t, Question> flight;  // by tag
  std::size_t next = 0;
  const auto ask = [&](std::uint16_t id, int tries) {
    const auto deadline = transport::SteadyClock::now() + backoff(reply_timeout_, tries - 1);
    flight[client_.send_request(headlink::ParamGet{0, id})] = {id, tries, deadline};
  };
  while (next < ids.size() || !flight.empty()) {
    while (flight.size() < window_ && next < ids.size())
      ask(ids[next++], 1);
    std::vector<std::uint16_t> tags;
    auto first_deadline = transport::SteadyClock::time_point::max();
    for (const auto& [tag, q] : flight) {
      tags.push_back(tag);
      first_deadline = std::min(first_deadline, q.deadline);
    }
    const auto now = transport::SteadyClock::now();
    const auto reply = client_.await_any(
        tags, first_deadline > now ? first_deadline - now : transport::Duration::zero());
    if (!reply) {
      // The answers that are overdue were lost (or the node is slow): ask those again.
      const auto overdue = transport::SteadyClock::now();
      std::vector<Question> again;
      for (auto it = flight.begin(); it != flight.end();) {
        if (it->second.deadline > overdue) {
          ++it;
          continue;
        }
        client_.forget(it->first);
        again.push_back(it->second);
        it = flight.erase(it);
      }
      for (const Question& q : again) {
        if (q.tries >= retries_) {
          throw UpdateError("no answer from the head controller to ParamGet of parameter " +
                            std::to_string(q.id) + " after " + std::to_string(retries_) +
                            " tries; check the link, or flash with --no-keep-params");
        }
        ask(q.id, q.tries + 1);
      }
      continue;
    }
    const std::uint16_t id = flight.at(reply->first).id;
    flight.erase(reply->first);
    headlink::ParamValue v{};
    if (reply->second.message_id != static_cast<std::uint8_t>(headlink::MessageId::param_value) ||
        headlink::decode(reply->second.payload, v) != headlink::Error::ok) {
      throw UpdateError("unexpected reply to ParamGet of parameter " + std::to_string(id));
    }
    if (v.error == headlink::ParamError::ok) params[id] = {v.type, v.raw};  // else: no such id
  }
  return params;
}

void Session::restore_params(const ParamSet& before) {
  report(Phase::parameters, image_.bytes.size());
  const ParamSet after = read_params();
  ParamSet changed;
  for (const auto& [id, entry] : before) {
    const auto it = after.find(id);
    if (it == after.end()) continue;  // the new firmware has no such parameter
    if (it->second.raw != entry.raw || it->second.type != entry.type) changed[id] = entry;
  }
  result_.params_checked = before.size();
  if (changed.empty()) return;
  std::vector<std::string> refusals;
  for (const auto& [id, wanted] : changed) {
    // A repeated ParamSet sets the same value: safe to retry.
    const std::uint16_t param = id;
    const ParamEntry e = wanted;
    try {
      with_retries(reply_timeout_, "ParamSet", [&](transport::Duration t) {
        const std::uint16_t tag = client_.send_request(headlink::ParamSet{0, param, e.type, e.raw});
        auto reply = client_.await_reply(tag, t);
        if (!reply) {
          client_.forget(tag);
          throw ClientError{ClientError::Kind::timeout, "no reply to ParamSet within " + ms(t)};
        }
        headlink::ParamValue v{};
        if (reply->message_id != static_cast<std::uint8_t>(headlink::MessageId::param_value) ||
            headlink::decode(reply->payload, v) != headlink::Error::ok) {
          throw UpdateError("unexpected reply to ParamSet of parameter " + std::to_string(param));
        }
        if (v.error != headlink::ParamError::ok) {
          refusals.push_back("param " + std::to_string(param) + ": " +
                             std::to_string(static_cast<int>(v.error)));
        }
        return 0;
      });
    } catch (const UpdateError& error) {
      throw UpdateError(std::string{"the update worked, but restoring the parameters failed: "} +
                        error.what());
    }
  }
  if (!refusals.empty()) {
    throw UpdateError("the update worked, but " + std::to_string(refusals.size()) +
                      " parameters could not be restored (first: " + refusals.front() +
                      "); `vergence head params load` a saved dump to set them");
  }
  // ParamSave again is harmless: it writes the same table.
  with_retries(reply_timeout_, "ParamSave", [&](transport::Duration) {
    client_.param_save();
    return 0;
  });
  result_.params_restored = changed.size();
}

UpdateResult Session::run() {
  report(Phase::entering, 0);
  // The first question (is the node in its bootloader?), asked again when its answer is lost.
  std::optional<std::uint32_t> next = with_retries(reply_timeout_, "BootWrite (probe)",
                                                   [&](transport::Duration t) { return probe(t); });
  ParamSet params_before;
  if (!next) {
    // The application runs: remember its parameters, then reboot into the bootloader.
    result_.before = firmware_version(hello());
    if (options_.keep_params) params_before = read_params();
    const headlink::BootAck a = step(headlink::BootEnter{});
    if (a.error != BootError::ok) {
      throw UpdateError(
          "the head controller refused to enter its bootloader: " + boot_error_text(a.error) +
          (a.error == BootError::flash_error && a.detail == 1 ? " (this board has no bootloader)"
                                                              : std::string{}));
    }
    next = wait_for(true, "in its bootloader");
  } else {
    result_.was_in_bootloader = true;
  }
  const headlink::Hello boot_hello = hello();
  if (boot_hello.board_id != static_cast<std::uint16_t>(image_.header.board_id)) {
    refuse_before_erase("the image is built for board " + std::to_string(image_.header.board_id) +
                        ", the head controller's bootloader is board " +
                        std::to_string(boot_hello.board_id));
  }

  const std::size_t chunk = headlink::kBootChunkBytes;
  bool written = false;
  if (options_.resume && *next > 0 && *next < image_.bytes.size() && *next % chunk == 0) {
    result_.resumed_at = *next;
    written = write_from(*next);
  }
  if (!written) erase_and_write();
  BootError v = verify();
  if (v != BootError::ok && result_.resumed_at != 0) {
    // What the earlier run left was not this image: start over once.
    erase_and_write();
    v = verify();
  }
  if (v != BootError::ok) {
    throw UpdateError("verifying failed: " + boot_error_text(v) +
                      "; the head controller stays in its bootloader — run the same `vergence "
                      "head flash` again");
  }

  report(Phase::rebooting, image_.bytes.size());
  // A BootJump whose ack was lost has been taken: its repeat reaches the new application, which
  // answers not_in_bootloader. That is success.
  int jumps = 0;
  const headlink::BootAck j = with_retries(reply_timeout_, "BootJump", [&](transport::Duration t) {
    ++jumps;
    return client_.boot_step(headlink::BootJump{}, t);
  });
  if (j.error != BootError::ok && !(jumps > 1 && j.error == BootError::not_in_bootloader))
    throw UpdateError("starting the image failed: " + boot_error_text(j.error));
  wait_for(false, "with its new application");
  result_.after = firmware_version(hello());
  if (!(result_.after == image_.header.version)) {
    throw UpdateError("after the update the head controller reports version " +
                      version_string(result_.after) + ", the image is " +
                      version_string(image_.header.version));
  }
  if (options_.keep_params && !params_before.empty()) restore_params(params_before);
  return result_;
}

}  // namespace

const char* to_string(UpdateProgress::Phase phase) {
  switch (phase) {
    case Phase::entering:
      return "entering the bootloader";
    case Phase::erasing:
      return "erasing";
    case Phase::writing:
      return "writing";
    case Phase::verifying:
      return "verifying";
    case Phase::rebooting:
      return "rebooting";
    case Phase::parameters:
      return "checking parameters";
  }
  return "?";
}

std::string version_string(const image::Version& v) {
  return std::to_string(v.major) + "." + std::to_string(v.minor) + "." + std::to_string(v.patch);
}

FirmwareImage check_firmware_image(std::vector<std::uint8_t> bytes, const std::string& source) {
  const auto fail = [&](const std::string& why) {
    throw UpdateError(source + ": not a head-controller image: " + why);
  };
  if (bytes.size() < image::kHeaderAreaBytes) {
    fail(std::to_string(bytes.size()) + " bytes, shorter than the " +
         std::to_string(image::kHeaderAreaBytes) + "-byte header area");
  }
  const auto decoded =
      image::decode(std::span<const std::uint8_t>(bytes).first(image::kHeaderAreaBytes));
  if (decoded.check != image::Check::ok) fail(std::string{image::to_string(decoded.check)});
  const auto& h = decoded.header;
  if (bytes.size() != image::kHeaderAreaBytes + h.image_size) {
    fail("the header says " + std::to_string(h.image_size) + " payload bytes, the file has " +
         std::to_string(bytes.size() - image::kHeaderAreaBytes));
  }
  // Everything the bootloader will refuse after the erase is refused here, before it: the very
  // check it runs (headlink/image.hpp), against the board the image names.
  const image::Target* target = image::target_for(h.board_id);
  if (target == nullptr) {
    fail("it is built for board " + std::to_string(h.board_id) +
         ", which this vergence does not know (board " +
         std::to_string(static_cast<std::uint32_t>(image::kHeadControllerTarget.slot.board)) +
         " is the STM32F405 head controller); build the image for the head controller's board");
  }
  const image::Check check = image::check_image(bytes, *target).check;
  const auto hex = [](std::uint32_t v) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%08X", v);
    return std::string{buf};
  };
  const image::VectorTable vt =
      image::vector_table(std::span<const std::uint8_t>(bytes).subspan(image::kHeaderAreaBytes));
  switch (check) {
    case image::Check::ok:
      break;
    case image::Check::wrong_load_address:
      fail("it is linked for flash address " + hex(h.load_address) +
           ", the head controller's application slot is at " + hex(target->slot.address) +
           "; link it with the board's linker script (firmware/board/stm32f405/ld)");
      break;
    case image::Check::bad_size:
      fail("its payload of " + std::to_string(h.image_size) +
           " bytes is empty, not a multiple of 4, or larger than the " +
           std::to_string(target->slot.capacity - image::kHeaderAreaBytes) +
           " bytes the application slot holds after its header area");
      break;
    case image::Check::bad_vector_table:
      fail("its vector table cannot start: initial stack pointer " + hex(vt.initial_sp) +
           " (must be 8-byte aligned in RAM, " + hex(target->ram_base) + " to " +
           hex(target->ram_base + target->ram_bytes) + "), reset vector " + hex(vt.reset_vector) +
           " (must be odd, a Thumb address, inside the image: " +
           hex(target->slot.address + static_cast<std::uint32_t>(image::kHeaderAreaBytes)) +
           " to " +
           hex(target->slot.address + static_cast<std::uint32_t>(image::kHeaderAreaBytes) +
               h.image_size) +
           ")");
      break;
    default:
      fail(std::string{image::to_string(check)});
  }
  return {std::move(bytes), h};
}

FirmwareImage load_firmware_image(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw UpdateError(path.string() + ": no such image file");
  }
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size > 16u * 1024u * 1024u) {
    throw UpdateError(path.string() + ": not a head-controller image (" +
                      (ec ? ec.message() : std::to_string(size) + " bytes") + ")");
  }
  std::ifstream in(path, std::ios::binary);
  std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                  std::istreambuf_iterator<char>()};
  if (!in.good() && !in.eof()) throw UpdateError(path.string() + ": cannot read the file");
  return check_firmware_image(std::move(bytes), path.string());
}

UpdateResult update_firmware(Client& client, const FirmwareImage& image,
                             const UpdateOptions& options) {
  Session session(client, image, options);
  return session.run();
}

}  // namespace vergence::link

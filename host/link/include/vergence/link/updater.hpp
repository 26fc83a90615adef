// The host's firmware updater (`vergence head flash`): writes an image file to the head
// controller through its bootloader, over whichever transport the client runs on.
//
//   1. The image file is checked before anything is sent, by the very check the bootloader runs
//      after its erase (headlink::image::check_image against the target of the image's board:
//      header, board, load address, size, CRC-32, SHA-256, vector table), and the
//      application's parameters are read.
//   2. BootEnter; the node reboots into its bootloader (a new Hello, boot_* steps answered).
//      The bootloader's board must be the image's; if not — or if BootErase is refused as too
//      large — nothing was erased: the node is sent back to its application (BootJump), the
//      updater waits until the application answers and fails saying so.
//   3. BootErase, BootWrite in order (128-byte chunks, up to `window` in flight, each
//      acknowledged with the next offset; go-back-N from the offset the node names), BootVerify
//      (CRC-32 and SHA-256 over what the node wrote), BootJump.
//   4. After the reboot the node's Hello must report the image's version; its parameters are
//      compared with those read in step 1 and any that differ are set back and saved.
// Every step is asked again when its answer does not come, each wait half as long again as the
// one before (all of them are safe to repeat: docs/flashing.md).
// Resuming: when the node is already in its bootloader with part of an image written (the
// previous run was interrupted), writing continues at the node's next offset; if the bytes
// already there were of another image, the verify fails and the update starts over once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "headlink/image.hpp"
#include "vergence/link/client.hpp"
#include "vergence/link/params.hpp"

namespace vergence::link {

// A firmware update that failed (an image that cannot be used, a step the node refused or did
// not answer): a ClientError of Kind::update, so that a caller catching ClientError sees it too.
class UpdateError : public ClientError {
 public:
  explicit UpdateError(const std::string& text) : ClientError{Kind::update, text} {}

 protected:
  UpdateError(Kind kind, const std::string& text) : ClientError{kind, text} {}
};
// The update was stopped by UpdateOptions::cancelled (the node stays in its bootloader, the
// same update resumes it): Kind::interrupted.
class UpdateInterrupted : public UpdateError {
 public:
  explicit UpdateInterrupted(const std::string& text) : UpdateError{Kind::interrupted, text} {}
};

struct FirmwareImage {
  std::vector<std::uint8_t> bytes;  // header area + payload, as the slot holds it
  headlink::image::Header header;
};

// Reads and checks an image file. Throws UpdateError naming the file and what is wrong.
FirmwareImage load_firmware_image(const std::filesystem::path& path);
// The same check over bytes already in memory (`source` names them in errors).
FirmwareImage check_firmware_image(std::vector<std::uint8_t> bytes, const std::string& source);

struct UpdateProgress {
  enum class Phase { entering, erasing, writing, verifying, rebooting, parameters };
  Phase phase = Phase::entering;
  std::size_t bytes_done = 0;
  std::size_t bytes_total = 0;
};
const char* to_string(UpdateProgress::Phase phase);

struct UpdateOptions {
  bool resume = true;       // continue a partly written image the bootloader still holds
  bool keep_params = true;  // read the parameters before, restore any that changed after
  transport::Duration reboot_timeout = std::chrono::seconds{5};
  transport::Duration erase_timeout =
      std::chrono::seconds{10};  // a 128 KiB sector takes ~2 s on an F405
  transport::Duration verify_timeout =
      std::chrono::seconds{2};  // SHA-256 over the slot, header write
  // Per step, on a missing answer: each try waits half as long again as the one before
  // (from reply_timeout, at most 8 times it).
  int retries = 8;
  transport::Duration reply_timeout =
      transport::Duration::zero();  // first wait for an answer; 0 = the client's
  std::size_t window = 8;           // BootWrites (and ParamGets) in flight at once
  std::function<void(const UpdateProgress&)> progress;
  // Polled between steps; true stops the update (it can be resumed).
  std::function<bool()> cancelled;
};

struct UpdateResult {
  headlink::image::Version before{};  // the application's version before (0.0.0 if none ran)
  headlink::image::Version after{};
  std::size_t bytes_sent = 0;
  std::size_t resumed_at = 0;  // offset writing started at (0 = from the start)
  bool was_in_bootloader = false;
  std::size_t params_checked = 0;
  std::size_t params_restored = 0;
};

// Runs the whole update on a connected client. Throws UpdateError (with what happened and what
// to do) or ClientError.
UpdateResult update_firmware(Client& client, const FirmwareImage& image,
                             const UpdateOptions& options = {});

std::string version_string(const headlink::image::Version& v);

}  // namespace vergence::link

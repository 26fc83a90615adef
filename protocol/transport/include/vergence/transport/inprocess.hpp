// In-process links: two connected endpoints in one process, for tests and for the emulator when
// host and node run together. A frame pair behaves like a CAN bus between two nodes (no local
// echo); a stream pair like a serial line. Each direction has a bounded queue, so a writer that
// outruns its reader sees the same back-pressure as on a real link.
#pragma once

#include <memory>
#include <utility>

#include "vergence/transport/transport.hpp"

namespace vergence::transport {

struct InProcessOptions {
  std::size_t max_payload = CanFrame::kMaxFd;  // 8 models a classic CAN bus, 64 CAN FD
  std::size_t queue_frames = 1024;             // frames buffered per direction
  std::size_t queue_bytes = 1 << 20;           // bytes buffered per direction (stream pair)
};

struct InProcessFramePair {
  std::unique_ptr<FrameTransport> a;
  std::unique_ptr<FrameTransport> b;
};
struct InProcessStreamPair {
  std::unique_ptr<StreamTransport> a;
  std::unique_ptr<StreamTransport> b;
};

InProcessFramePair make_in_process_frame_pair(InProcessOptions options = {});
InProcessStreamPair make_in_process_stream_pair(InProcessOptions options = {});

// Closing one end (destroying it) makes the other end's calls return IoStatus::disconnected once
// its receive queue is drained.

}  // namespace vergence::transport

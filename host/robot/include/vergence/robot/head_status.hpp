// The head controller's status as the host sees it on the link — topic /head/status
// (topics::HeadStatus) — made from the headlink frames themselves, both directions: the node's
// mode, health and faults (NodeStatus), each head axis's mode, faults and position
// (AxisStates), the target the host last sent each axis (Saccade, MoveAxis) and the link's
// counters. Because it reads only frames, a run (simulated or on a robot), `vergence head
// monitor` and a replay of a recording's /headlink/frames give the same status.
#pragma once

#include <memory>
#include <optional>

#include "headlink/messages.hpp"
#include "vergence/topics/vergence_messages.hpp"
#include "vergence/transport/channel.hpp"

namespace vergence::robot {

struct HeadStatusOptions {
  std::uint8_t node_id = headlink::kDefaultHeadNodeId;  // the head controller's frames
  double period_s = 0.1;  // a status at most this often (stamps), but at once on a change
  // The node is lost when nothing came from it for this long (headlink's offline time).
  double offline_after_s = headlink::kNodeOfflineAfterUs * 1e-6;
};

class HeadStatusTracker {
 public:
  explicit HeadStatusTracker(HeadStatusOptions options = {});
  ~HeadStatusTracker();
  HeadStatusTracker(const HeadStatusTracker&) = delete;
  HeadStatusTracker& operator=(const HeadStatusTracker&) = delete;

  // One frame as it crossed the link, at `stamp` (the stream's clock; stamps never go back).
  // Returns the status to publish when one is due: when period_s has passed since the last, or
  // at once when the link comes or goes, the node's mode or health or an axis's mode changes,
  // or a fault is raised or cleared. Not thread-safe: the caller serialises the frames.
  std::optional<topics::HeadStatus> push(const transport::WireFrame& frame, topics::Time stamp);
  // The time passing without a frame (a monitor that sends nothing: no heartbeat to carry the
  // news): returns the status when it is due, as push() does — at once when the node's silence
  // now passes the offline time.
  std::optional<topics::HeadStatus> tick(topics::Time stamp);
  // The status as of the last frame.
  topics::HeadStatus status() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace vergence::robot

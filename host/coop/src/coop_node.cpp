#include "vergence/coop/coop_node.hpp"

#include <spdlog/spdlog.h>

#include <array>

namespace vergence::coop {
namespace {

dds_entity_t check(dds_entity_t e, const std::string& what) {
  if (e < 0) throw DdsError("DDS: " + what + " failed: " + dds_strretcode(e));
  return e;
}

struct Qos {
  dds_qos_t* q = dds_create_qos();
  ~Qos() { dds_delete_qos(q); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  Qos() = default;
};

// ROS 2 profiles: maps like map_server's (reliable, transient local, keep last 1), odometry the
// default (reliable, volatile, keep last 10), objects sensor data (best effort, keep last 5).
void map_qos(dds_qos_t* q) {
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
}
void pose_qos(dds_qos_t* q) {
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
}
void objects_qos(dds_qos_t* q) {
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 5);
}

dds_entity_t make_topic(dds_entity_t participant, const dds_topic_descriptor_t* desc,
                        const std::string& name) {
  return check(dds_create_topic(participant, desc, name.c_str(), nullptr, nullptr),
               "create_topic " + name);
}

// Takes every sample the reader holds: each valid one copied into the stream's message type
// (to_stream) and checked as the vehicle will convert it (from_message) goes to `out`; an invalid
// one is counted and logged.
template <class Msg, class Out>
void take_all(dds_entity_t reader, std::vector<Out>& out, std::uint64_t& dropped,
              const ValidationLimits& limits, const char* what) {
  constexpr std::size_t kBatch = 16;
  std::array<void*, kBatch> samples{};
  std::array<dds_sample_info_t, kBatch> infos{};
  const auto drop = [&](const Rejected& r) {
    ++dropped;
    spdlog::warn("coop: dropped an invalid {} sample: {}", what, r.reason);
  };
  for (;;) {
    samples.fill(nullptr);
    const dds_return_t n =
        dds_take(reader, samples.data(), infos.data(), kBatch, static_cast<std::uint32_t>(kBatch));
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (!infos[k].valid_data) continue;
      auto copied = to_stream(*static_cast<const Msg*>(samples[k]), limits);
      if (const auto* r = std::get_if<Rejected>(&copied)) {
        drop(*r);
        continue;
      }
      const auto checked = from_message(std::get<Out>(copied), limits);
      if (const auto* r = std::get_if<Rejected>(&checked)) {
        drop(*r);
        continue;
      }
      out.push_back(std::move(std::get<Out>(copied)));
    }
    dds_return_loan(reader, samples.data(), n);
    if (static_cast<std::size_t>(n) < kBatch) break;
  }
}

// The taken messages converted (they were checked when taken).
template <class Stamped, class Message>
std::vector<Stamped> converted(const std::vector<Message>& messages, const ValidationLimits& lim) {
  std::vector<Stamped> out;
  out.reserve(messages.size());
  for (const auto& m : messages)
    out.push_back(std::get<Stamped>(from_message(m, lim)));
  return out;
}

}  // namespace

CoopNode::CoopNode(CoopNodeOptions options) : options_(std::move(options)) {
  participant_ = check(dds_create_participant(options_.domain_id, nullptr, nullptr),
                       "create_participant (check CYCLONEDDS_URI)");
  try {
    map_topic_ = make_topic(participant_, &nav_msgs_msg_dds__OccupancyGrid__desc,
                            topic(options_.robot, "map"));
    pose_topic_ =
        make_topic(participant_, &nav_msgs_msg_dds__Odometry__desc, topic(options_.robot, "odom"));
    objects_topic_ = make_topic(participant_, &vergence_msgs_msg_dds__MovingObjects__desc,
                                topic(options_.robot, "moving_objects"));
    Qos mq;
    map_qos(mq.q);
    map_writer_ = check(dds_create_writer(participant_, map_topic_, mq.q, nullptr), "map writer");
    Qos pq;
    pose_qos(pq.q);
    pose_writer_ =
        check(dds_create_writer(participant_, pose_topic_, pq.q, nullptr), "odometry writer");
    Qos oq;
    objects_qos(oq.q);
    objects_writer_ =
        check(dds_create_writer(participant_, objects_topic_, oq.q, nullptr), "objects writer");
  } catch (...) {
    dds_delete(participant_);
    throw;
  }
}

CoopNode::~CoopNode() {
  dds_delete(participant_);
}

void CoopNode::publish_map(const grid::OccupancyGrid& map, double stamp_s) {
  OccupancyGridMessage m;
  to_message(map, stamp_s, options_.robot + "/map", m);
  check(dds_write(map_writer_, &m.msg), "write map");
}

void CoopNode::publish_pose(const grid::Pose2& pose, const Eigen::Matrix3d& covariance,
                            double stamp_s, const std::string& child_frame) {
  OdometryMessage m;
  to_message(pose, covariance, stamp_s, "map",
             child_frame.empty() ? options_.robot + "/base_link" : child_frame, m);
  check(dds_write(pose_writer_, &m.msg), "write odometry");
}

void CoopNode::publish_objects(const std::vector<grid::MovingObject>& objects, double stamp_s) {
  MovingObjectsMessage m;
  to_message(objects, stamp_s, options_.robot + "/map", m);
  check(dds_write(objects_writer_, &m.msg), "write moving objects");
}

void CoopNode::subscribe(const std::string& other) {
  const dds_entity_t mt =
      make_topic(participant_, &nav_msgs_msg_dds__OccupancyGrid__desc, topic(other, "map"));
  const dds_entity_t pt =
      make_topic(participant_, &nav_msgs_msg_dds__Odometry__desc, topic(other, "odom"));
  const dds_entity_t ot = make_topic(participant_, &vergence_msgs_msg_dds__MovingObjects__desc,
                                     topic(other, "moving_objects"));
  Qos mq;
  map_qos(mq.q);
  map_readers_.push_back(check(dds_create_reader(participant_, mt, mq.q, nullptr), "map reader"));
  Qos pq;
  pose_qos(pq.q);
  pose_readers_.push_back(
      check(dds_create_reader(participant_, pt, pq.q, nullptr), "odometry reader"));
  Qos oq;
  objects_qos(oq.q);
  objects_readers_.push_back(
      check(dds_create_reader(participant_, ot, oq.q, nullptr), "objects reader"));
  // Wake wait_for_data() when any of the new readers has data.
  if (waitset_ == 0) waitset_ = check(dds_create_waitset(participant_), "create_waitset");
  for (const dds_entity_t r :
       {map_readers_.back(), pose_readers_.back(), objects_readers_.back()}) {
    check(dds_set_status_mask(r, DDS_DATA_AVAILABLE_STATUS), "set_status_mask");
    check(dds_waitset_attach(waitset_, r, r), "waitset_attach");
  }
}

std::vector<topics::OccupancyGrid> CoopNode::take_map_messages() {
  std::vector<topics::OccupancyGrid> out;
  for (auto r : map_readers_)
    take_all<nav_msgs_msg_dds__OccupancyGrid_>(r, out, drops_.maps, options_.limits, "map");
  return out;
}

std::vector<topics::Odometry> CoopNode::take_pose_messages() {
  std::vector<topics::Odometry> out;
  for (auto r : pose_readers_)
    take_all<nav_msgs_msg_dds__Odometry_>(r, out, drops_.poses, options_.limits, "odometry");
  return out;
}

std::vector<topics::MovingObjects> CoopNode::take_object_messages() {
  std::vector<topics::MovingObjects> out;
  for (auto r : objects_readers_) {
    take_all<vergence_msgs_msg_dds__MovingObjects_>(r, out, drops_.objects, options_.limits,
                                                    "moving objects");
  }
  return out;
}

std::vector<StampedMap> CoopNode::take_maps() {
  return converted<StampedMap>(take_map_messages(), options_.limits);
}

std::vector<StampedPose> CoopNode::take_poses() {
  return converted<StampedPose>(take_pose_messages(), options_.limits);
}

std::vector<StampedObjects> CoopNode::take_objects() {
  return converted<StampedObjects>(take_object_messages(), options_.limits);
}

std::uint32_t CoopNode::map_subscribers() const {
  dds_publication_matched_status_t s{};
  return dds_get_publication_matched_status(map_writer_, &s) == DDS_RETCODE_OK ? s.current_count
                                                                               : 0;
}

std::uint32_t CoopNode::map_publishers() const {
  std::uint32_t n = 0;
  for (auto r : map_readers_) {
    dds_subscription_matched_status_t s{};
    if (dds_get_subscription_matched_status(r, &s) == DDS_RETCODE_OK) n += s.current_count;
  }
  return n;
}

bool CoopNode::wait_for_data(double timeout_s) {
  if (waitset_ == 0) waitset_ = check(dds_create_waitset(participant_), "create_waitset");
  const dds_return_t n =
      dds_waitset_wait(waitset_, nullptr, 0, static_cast<dds_duration_t>(timeout_s * 1e9));
  if (n < 0) throw DdsError(std::string("DDS: waitset_wait failed: ") + dds_strretcode(n));
  return n > 0;
}

bool CoopNode::peers_matched() const {
  for (const dds_entity_t w : {map_writer_, pose_writer_, objects_writer_}) {
    dds_publication_matched_status_t s{};
    if (dds_get_publication_matched_status(w, &s) != DDS_RETCODE_OK || s.current_count == 0)
      return false;
  }
  for (const auto* readers : {&map_readers_, &pose_readers_, &objects_readers_}) {
    if (readers->empty()) return false;
    for (const dds_entity_t r : *readers) {
      dds_subscription_matched_status_t s{};
      if (dds_get_subscription_matched_status(r, &s) != DDS_RETCODE_OK || s.current_count == 0)
        return false;
    }
  }
  return true;
}

}  // namespace vergence::coop

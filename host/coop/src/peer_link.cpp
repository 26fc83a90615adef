// The vehicle's link to the other over DDS (peer_link.hpp).
#include "vergence/coop/peer_link.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace vergence::coop {
namespace {

bool at(const topics::Header& h, double t) {
  return std::abs(h.stamp.seconds() - t) < 1e-6;
}

class DdsPeerLink final : public PeerLink {
 public:
  explicit DdsPeerLink(const DdsPeerLinkOptions& o)
      : options_(o), node_(CoopNodeOptions{o.robot, o.domain_id, {}}) {
    node_.subscribe(o.other_robot);
  }

  void connect(const std::function<bool()>& stop) override {
    const auto deadline = std::chrono::steady_clock::now() + seconds(options_.timeout_s);
    while (!node_.peers_matched()) {
      if (stop && stop()) return;
      if (std::chrono::steady_clock::now() > deadline)
        throw std::runtime_error("the other vehicle (" + options_.other_robot +
                                 ") did not appear on DDS within " +
                                 std::to_string(static_cast<int>(options_.timeout_s)) + " s");
      node_.wait_for_data(0.02);
    }
  }

  void publish_map(const grid::OccupancyGrid& map, double stamp_s) override {
    node_.publish_map(map, stamp_s);
  }
  void publish_pose(const grid::Pose2& pose, const Eigen::Matrix3d& covariance, double stamp_s,
                    const std::string& child_frame) override {
    node_.publish_pose(pose, covariance, stamp_s, child_frame);
  }
  void publish_objects(const std::vector<grid::MovingObject>& objects, double stamp_s) override {
    node_.publish_objects(objects, stamp_s);
  }

  std::optional<PeerSamples> receive(double t, bool map_expected,
                                     const std::function<bool()>& stop) override {
    PeerSamples taken;
    bool got_pose = false;
    bool got_map = !map_expected;
    bool got_objects = false;
    const std::string map_frame = options_.other_robot + "/map";
    const auto deadline = std::chrono::steady_clock::now() + seconds(options_.timeout_s);
    std::optional<std::chrono::steady_clock::time_point> grace;
    while (!(got_pose && got_map && got_objects)) {
      for (auto& m : node_.take_map_messages()) {
        got_map = got_map || at(m.header, t);
        taken.maps.push_back(std::move(m));
      }
      for (auto& p : node_.take_pose_messages()) {
        got_pose = got_pose || (p.child_frame_id == map_frame && at(p.header, t));
        taken.poses.push_back(std::move(p));
      }
      for (auto& o : node_.take_object_messages()) {
        got_objects = got_objects || at(o.header, t);
        taken.objects.push_back(std::move(o));
      }
      if (got_pose && got_map && !got_objects) {
        if (!grace) grace = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
        if (std::chrono::steady_clock::now() > *grace) break;
      }
      if (stop && stop()) return std::nullopt;
      if (std::chrono::steady_clock::now() > deadline)
        throw std::runtime_error("no data from the other vehicle (" + options_.other_robot +
                                 ") for t = " + std::to_string(t) + " s within " +
                                 std::to_string(static_cast<int>(options_.timeout_s)) + " s");
      if (!(got_pose && got_map && got_objects)) node_.wait_for_data(0.05);
    }
    return taken;
  }

  DropCounts drops() const override { return node_.drops(); }
  const std::string& other_robot() const override { return options_.other_robot; }
  const std::string& robot() const override { return options_.robot; }

 private:
  static std::chrono::steady_clock::duration seconds(double s) {
    return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(s));
  }

  DdsPeerLinkOptions options_;
  CoopNode node_;
};

}  // namespace

std::unique_ptr<PeerLink> make_dds_peer_link(const DdsPeerLinkOptions& options) {
  return std::make_unique<DdsPeerLink>(options);
}

}  // namespace vergence::coop

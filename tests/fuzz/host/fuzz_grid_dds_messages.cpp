// Fuzz target: validation of incoming DDS messages (host/coop messages.cpp). The input fills an
// OccupancyGrid, an Odometry and a MovingObjects sample field by field — sizes, resolution,
// origins, covariances and payloads chosen by the fuzzer, sequences as long as the bytes left —
// and each must be accepted into a consistent value or rejected with a reason, never crash.
#include "vergence/coop/messages.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace {

class Bytes {
 public:
  Bytes(const std::uint8_t* d, std::size_t n) : d_(d), n_(n) {}
  template <typename T>
  T take() {
    T v{};
    const std::size_t k = std::min(sizeof(T), n_ - pos_);
    std::memcpy(&v, d_ + pos_, k);
    pos_ += k;
    return v;
  }
  std::size_t left() const { return n_ - pos_; }
  const std::uint8_t* here() const { return d_ + pos_; }

 private:
  const std::uint8_t* d_;
  std::size_t n_;
  std::size_t pos_ = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vergence::coop;
  Bytes in(data, size);
  char frame[] = "fuzz/map";

  nav_msgs_msg_dds__OccupancyGrid_ map{};
  map.header.frame_id = frame;
  map.header.stamp.sec = in.take<std::int32_t>();
  map.info.resolution = in.take<float>();
  map.info.width = in.take<std::uint16_t>();
  map.info.height = in.take<std::uint16_t>();
  map.info.origin.position.x = in.take<double>();
  map.info.origin.orientation.z = in.take<double>();
  map.info.origin.orientation.w = in.take<double>();
  std::vector<std::int8_t> cells(in.left());
  if (!cells.empty()) std::memcpy(cells.data(), in.here(), cells.size());
  map.data._length = static_cast<std::uint32_t>(cells.size());
  map.data._maximum = map.data._length;
  map.data._buffer = cells.data();
  const auto m = from_message(map);
  if (const auto* ok = std::get_if<StampedMap>(&m)) {
    if (ok->map.width() * ok->map.height() != static_cast<int>(cells.size())) __builtin_trap();
  }

  Bytes in2(data, size);
  nav_msgs_msg_dds__Odometry_ odom{};
  odom.header.frame_id = frame;
  odom.child_frame_id = frame;
  odom.pose.pose.position.x = in2.take<double>();
  odom.pose.pose.orientation.z = in2.take<double>();
  odom.pose.pose.orientation.w = in2.take<double>();
  for (double& c : odom.pose.covariance)
    c = in2.take<double>();
  (void)from_message(odom);

  Bytes in3(data, size);
  std::vector<vergence_msgs_msg_dds__MovingObject_> objs(
      in3.left() / sizeof(vergence_msgs_msg_dds__MovingObject_));
  if (!objs.empty()) std::memcpy(objs.data(), in3.here(), objs.size() * sizeof(objs[0]));
  vergence_msgs_msg_dds__MovingObjects_ mo{};
  mo.header.frame_id = frame;
  mo.objects._length = static_cast<std::uint32_t>(objs.size());
  mo.objects._maximum = mo.objects._length;
  mo.objects._buffer = objs.data();
  (void)from_message(mo);
  return 0;
}

// Fuzz target: any bytes given to the CDR reader (a recording or a peer's message; the first
// byte picks the type) give either a message — which then encodes and decodes again — or a
// CdrError: never a crash, a hang, another exception, a huge allocation or a sanitizer report.
#include <cstddef>
#include <cstdint>
#include <span>
#include <tuple>

#include "vergence/topics/bus.hpp"
#include "vergence/topics/cdr.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

template <class T>
void round_trip(std::span<const std::uint8_t> bytes) {
  namespace topics = vergence::topics;
  try {
    const T m = topics::cdr_decode<T>(bytes);
    const auto again = topics::cdr_encode(m);
    (void)topics::cdr_decode<T>(again);  // what we write we read
  } catch (const topics::CdrError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::span<const std::uint8_t> bytes{data + 1, size - 1};
  std::size_t k = 0;
  const std::size_t pick = data[0] % std::variant_size_v<vergence::topics::Payload>;
  const auto one = [&](auto tag) {
    if (k++ == pick) round_trip<decltype(tag)>(bytes);
  };
  namespace t = vergence::topics;
  std::apply(
      [&](auto... tags) { (one(tags), ...); },
      std::tuple<t::PoseWithCovarianceStamped, t::TFMessage, t::Odometry, t::OccupancyGrid,
                 t::Image, t::CameraInfo, t::JointState, t::LaserScan, t::NavSatFix, t::MarkerArray,
                 t::Log, t::ActiveStep, t::FeatureMap, t::RunInfo, t::RunSummary, t::PortCall,
                 t::VehicleStep, t::MergeStep, t::VehicleSummary, t::VehicleInput, t::PeerExchange,
                 t::FeatureSearch, t::HeadlinkFrame, t::HeadStatus>{});
  return 0;
}

// Fuzz target: a CARMEN laser log, as `vergence grid slam` reads it (grid/laser_log.hpp): parsed
// with every laser kind, checked, the odometry looked up for every scan, written back as CARMEN
// and read again. Only LaserLogError may come out: never a crash, another exception, a hang or a
// sanitizer report; a log written back reads back with as many scans.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "vergence/grid/laser_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace grid = vergence::grid;
  const std::string_view text{reinterpret_cast<const char*>(data), size};
  (void)grid::looks_like_carmen(text);
  for (const char* laser : {"", "RLASER", "RAWLASER2", "ROBOTLASER2"}) {
    grid::CarmenOptions o;
    o.laser = laser;
    try {
      const grid::LaserLog log = grid::parse_carmen_log(text, "fuzz.log", o);
      for (const auto& s : log.scans)
        (void)grid::odometry_at(log, s);
      grid::check_laser_log(log);
      const grid::LaserLog again = grid::parse_carmen_log(grid::carmen_text(log), "again.log");
      if (again.scans.size() != log.scans.size()) std::abort();
    } catch (const grid::LaserLogError&) {
    }
  }
  return 0;
}

// Sensor sources: the interfaces through which the host reads its cameras, laser scanner and
// GPS receiver. A real robot's drivers and the simulation (hil/world, wired by the emulator or
// the app through an adapter; hil never includes host) both implement them.
#pragma once

#include "vergence/vision/head.hpp"

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace vergence::vision {

// One stereo exposure: both images (8-bit grayscale), the exposure time and the head's joint
// angles the firmware latched at the trigger edge.
struct StereoFrame {
  cv::Mat left;
  cv::Mat right;
  double time_s = 0.0;
  common::HeadAngles joints;
  bool joints_latched = false;  // false when the source knows no head angles (e.g. a video)
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  // The next stereo frame; nullopt at the end of a finite stream. Throws VisionError on a
  // device or decoding error.
  virtual std::optional<StereoFrame> next() = 0;
  virtual std::string describe() const = 0;
};

// One 2D laser scan in the sensor's frame: ranges[i] along angle_min + i * increment (radians,
// counter-clockwise from the sensor's forward axis); a range >= max_range_m means no return.
struct LaserScan {
  double time_s = 0.0;
  double angle_min_rad = 0.0;
  double angle_increment_rad = 0.0;
  double max_range_m = 0.0;
  std::vector<float> ranges_m;
};

class ScanSource {
 public:
  virtual ~ScanSource() = default;
  virtual std::optional<LaserScan> next() = 0;
  virtual std::string describe() const = 0;
};

// One GPS fix, already in the world frame W's ground plane (x left, z forward at the start).
struct GpsFix {
  double time_s = 0.0;
  double x_m = 0.0;
  double z_m = 0.0;
  double sigma_m = 0.0;  // the receiver's stated horizontal SD
};

class GpsSource {
 public:
  virtual ~GpsSource() = default;
  virtual std::optional<GpsFix> next() = 0;
  virtual std::string describe() const = 0;
};

}  // namespace vergence::vision

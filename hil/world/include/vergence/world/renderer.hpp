// Stereo camera renderer: ray casting of the scene's textured rectangles with a depth buffer,
// pinhole cameras with optional radial distortion (k1, k2), 8-bit grayscale, additive Gaussian
// photometric noise. Each camera's pose comes from the head rig's forward kinematics at the
// joint angles latched for the exposure; moving objects are placed at the exposure time.
#pragma once

#include "vergence/world/rig.hpp"
#include "vergence/world/scene.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace vergence::world {

struct RenderOptions {
  double noise_sigma = 2.0;  // grey levels, white Gaussian per pixel
  bool distortion = true;    // apply the intrinsics' k1, k2
  std::uint64_t seed = 1;    // of the photometric noise
  double near_m = 0.05;      // nothing nearer than this is drawn
};

struct StereoImages {
  cv::Mat left;   // CV_8UC1
  cv::Mat right;  // CV_8UC1
};

class Renderer {
 public:
  // Keeps a reference to the scene, which must outlive the renderer.
  explicit Renderer(const Scene& scene, RenderOptions options = {});

  // One image from a camera whose pose (camera frame x right, y down, z forward -> W) is given.
  cv::Mat render(const Eigen::Isometry3d& camera_in_world, const Intrinsics& intrinsics,
                 double t_s);

  // Both cameras of the rig for the robot at `robot` with joint angles q, at time t_s.
  StereoImages render_stereo(const HeadRig& rig, const GroundPose& robot, const RigJoints& q,
                             double t_s);

  // Depth (camera z, metres) of the last render, +inf where nothing was hit.
  const cv::Mat& last_depth() const { return depth_; }

 private:
  struct RayTable {
    Intrinsics intrinsics;
    bool distorted = false;
    cv::Mat rays;  // CV_32FC2: undistorted normalised (x/z, y/z) of each pixel centre
  };
  const RayTable& rays_for(const Intrinsics& in);
  void draw_quad(const Quad& q, const Eigen::Isometry3d& world_to_cam, const RayTable& rays,
                 cv::Mat& shade);

  const Scene& scene_;
  RenderOptions options_;
  cv::RNG rng_;
  std::vector<RayTable> ray_tables_;
  cv::Mat depth_;
  // draw_quad's work space: the outline's extent on each row (kept to spare the allocations).
  std::vector<double> line_lo_, line_hi_, row_lo_, row_hi_;
};

}  // namespace vergence::world

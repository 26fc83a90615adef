// The seam between the simulated world and the host's front end: a vision::CameraSource that
// renders the world's stereo head. hil/ never includes host/, so this adapter lives with the
// code that wires both (here the tests; the emulator/app would hold the same few lines).
#pragma once

#include "vergence/vision/sources.hpp"
#include "vergence/world/renderer.hpp"

#include <functional>
#include <string>

namespace vergence::testing {

class SimCameraSource : public vision::CameraSource {
 public:
  // `joints_at` gives the head's true joint angles at time t (the plant in the emulator);
  // frames are exposed every period_s starting at t0_s.
  SimCameraSource(world::Renderer& renderer, const world::HeadRig& rig, world::GroundPose robot,
                  std::function<common::HeadAngles(double)> joints_at, double t0_s = 0.0,
                  double period_s = 1.0 / 30.0)
      : renderer_(renderer),
        rig_(rig),
        robot_(robot),
        joints_at_(std::move(joints_at)),
        t_s_(t0_s),
        period_s_(period_s) {}

  std::optional<vision::StereoFrame> next() override {
    vision::StereoFrame f = expose(joints_at_(t_s_), t_s_);
    t_s_ += period_s_;
    return f;
  }
  std::string describe() const override { return "simulated stereo head"; }

  // One exposure at given joint angles (what the trigger latches) and time.
  vision::StereoFrame expose(const common::HeadAngles& q, double t_s) {
    const world::RigJoints rq{q.pan_rad, q.elevation_rad, q.vergence_left_rad,
                              q.vergence_right_rad};
    const world::StereoImages im = renderer_.render_stereo(rig_, robot_, rq, t_s);
    vision::StereoFrame f;
    f.left = im.left;
    f.right = im.right;
    f.time_s = t_s;
    f.joints = q;
    f.joints_latched = true;
    return f;
  }

  void set_robot(const world::GroundPose& p) { robot_ = p; }

 private:
  world::Renderer& renderer_;
  const world::HeadRig& rig_;
  world::GroundPose robot_;
  std::function<common::HeadAngles(double)> joints_at_;
  double t_s_;
  double period_s_;
};

}  // namespace vergence::testing

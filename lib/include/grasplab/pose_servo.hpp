// Header-only helper for position-controlled primitives (the geometric baseline): a proportional
// pose servo that turns the palm's pose error into a world-frame palm twist, speed limited. It
// is what a robot's Cartesian position interface does on top of the velocity-level arm control.
#pragma once

#include <Eigen/Geometry>

#include <cmath>

#include "grasplab/primitive.hpp"

namespace grasplab::plugin {

// `v` scaled down to at most `limit` in length (unchanged when shorter).
inline Vec3 clampedTo(Vec3 v, double limit) {
  if (v.norm() > limit) v *= limit / v.norm();
  return v;
}

struct PoseServo {
  double gain_per_s = 4.0;       // 1/s: m/s per m of position error and rad/s per rad of angle error
  double max_speed_mps = 0.05;   // m/s, palm origin
  double max_turn_radps = 0.6;   // rad/s
  double reach_m = 0.003;        // a target is reached within this distance ...
  double reach_rad = 0.03;       // ... and this angle

  // Commands the twist (world frame, about the palm origin) toward `target` (palm pose in world);
  // true once the palm is there within the tolerances. `speed_mps` < 0: max_speed_mps.
  bool moveTo(const SensorFrame& frame, const Eigen::Isometry3d& target, Command& command, double speed_mps = -1.0) const {
    const Eigen::Isometry3d palm = frame.palmPose();
    const Vec3 e = target.translation() - palm.translation();
    const Eigen::AngleAxisd r(target.linear() * palm.linear().transpose());
    const double speed = speed_mps >= 0 ? speed_mps : max_speed_mps;
    const Vec3 w_err = r.axis() * r.angle();
    command.handTwist(clampedTo(gain_per_s * e, speed), clampedTo(gain_per_s * w_err, max_turn_radps), TwistFrame::World);
    return e.norm() < reach_m && std::fabs(r.angle()) < reach_rad;
  }
  // Position only (orientation held by a zero angular velocity).
  bool moveTo(const SensorFrame& frame, const Vec3& target, Command& command, double speed_mps = -1.0) const {
    const Vec3 e = target - frame.palmPose().translation();
    const double speed = speed_mps >= 0 ? speed_mps : max_speed_mps;
    command.handTwist(clampedTo(gain_per_s * e, speed), Vec3::Zero(), TwistFrame::World);
    return e.norm() < reach_m;
  }
};

}  // namespace grasplab::plugin

// Velocity-based operational-space control of the hand through the arm (paper Eq. 1 and 2):
//   qdot_d = J+ xdot_d + lambda (I - J+ J) grad H(q)        (H: joint-limit avoidance)
//   tau    = M(q) qddot_d + C(q, qdot) + g(q) + K (qdot_d - qdot),   K = k M(q)
// with xdot_d = commanded twist + pose-hold correction + u * up (u >= 0, see OscParams::
// load_integral_gain_per_s: the held load the model does not know, learnt along the vertical).
// with M, C, g and J from Orocos KDL, built from the same btMultiBody that Bullet simulates (so
// the controller's model is the simulated one), and the hand beyond the arm's tip lumped into
// the last link at its current finger configuration.
//
// Frames: "base" is the arm's base link principal frame; the control frame is the rig's palm
// frame. A twist is (linear m/s of the control frame's origin, angular rad/s).
#pragma once

#include <LinearMath/btTransform.h>

#include <memory>
#include <vector>

#include "grasplab/rig.hpp"

namespace grasplab {

struct Twist {
  btVector3 linear{0, 0, 0};   // m/s
  btVector3 angular{0, 0, 0};  // rad/s
};

enum class TwistFrame { Palm, World };

struct OscParams {
  double velocity_gain_per_s = 60.0;     // K = gain * M(q): joint velocity loop bandwidth, 1/s
  double nullspace_gain = 0.0;           // lambda; 0 disables the null-space term
  double pseudoinverse_damping = 1e-3;   // damped least squares (m, rad) near singularities
  double pose_hold_gain_per_s = 10.0;    // drift correction toward the integrated command
  double pose_hold_max_error_m = 0.003;  // the correction saturates here (no wind-up)
  double pose_hold_max_error_rad = 0.03;
  // Held-load compensation (one-sided integral action along world up). An object in the hand
  // is a load the model does not know: 16 N (the 1.65 kg shovel) slows the hand by
  // load / (operational inertia x gain), about 9 cm/s, more than a lift commands, and the hand
  // stalls. u (m/s, in [0, load_integral_max_mps]) integrates how much slower upward the hand
  // moves than asked, at this gain (1/s; 0: off; gain/4 makes the loop critically damped), and is
  // added to the vertical velocity asked of the joints. One-sided on purpose: a support surface
  // can only push the hand up, so a hand blocked on the table never winds it up (an integral in
  // every direction stored the landing's push and pinned the fingers to the table).
  double load_integral_gain_per_s = 15.0;
  double load_integral_max_mps = 0.25;   // about 45 N of load at the WAM's 3 kg vertical inertia
  double max_qddot_radps2 = 50.0;        // clamp on the differentiated qdot_d
  // The commanded twist is reached at most this quickly (a step in the command would shake the
  // hand and show up as inertial force at the wrist sensor).
  double max_linear_acceleration_mps2 = 2.0;
  double max_angular_acceleration_radps2 = 8.0;
};

class OperationalSpaceController {
 public:
  // `gravity_world` in m/s^2; the arm's base must be fixed.
  OperationalSpaceController(const HandArmRig& rig, const btVector3& gravity_world, const OscParams& params = {});
  ~OperationalSpaceController();
  OperationalSpaceController(const OperationalSpaceController&) = delete;
  OperationalSpaceController& operator=(const OperationalSpaceController&) = delete;

  // Starts holding the current pose (from joint positions `q`, rad); clears the command.
  void reset(const std::vector<double>& q);
  // The commanded control-frame twist; Palm: components in the palm frame.
  void setHandTwist(const Twist& twist, TwistFrame frame);
  // Extra null-space joint velocity request (rad/s per arm joint) on top of grad H; optional.
  void setNullspaceVelocity(const std::vector<double>& qdot);
  // The drift correction's gains (1/s): how fast the hand is pulled back to the integrated command
  // in position and orientation (OscParams::pose_hold_gain_per_s for both until set; a negative
  // value restores that). Lower lets contact forces push the hand off its path more.
  void setHoldGains(double position_per_s, double orientation_per_s);
  // One control cycle of `dt_s` from measured q (rad) and qdot (rad/s): joint torques (N m),
  // clamped to the rig's limits.
  const std::vector<double>& update(const std::vector<double>& q, const std::vector<double>& qdot, double dt_s);
  // Adds the last computed torques to the multibody (as link torque pairs), for one step.
  void applyTorques() const;

  // Inverse kinematics by damped least squares from the seed `q` (rad, updated in place) to put
  // the control frame at `target_world`, within the rig's joint limits. Returns the remaining
  // position error (m) and writes the orientation error (rad) to *rotation_error.
  double solveIk(const btTransform& target_world, std::vector<double>& q, double* rotation_error = nullptr,
                 int max_iterations = 300) const;
  // Control frame pose in the world for joint positions q (KDL forward kinematics).
  btTransform controlFramePose(const std::vector<double>& q) const;
  // Dynamics of the current model (for tests and diagnostics): M (row-major n x n), C qdot, g.
  void dynamics(const std::vector<double>& q, const std::vector<double>& qdot, std::vector<double>& mass_row_major,
                std::vector<double>& coriolis, std::vector<double>& gravity) const;
  // Refreshes the lumped hand inertia from the current finger configuration.
  void refreshPayload();
  int dof() const;
  const std::vector<double>& lastDesiredVelocity() const { return qdot_d_; }
  // The held-load compensation u (m/s along world up, >= 0).
  double heldLoadVelocity() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<double> tau_, qdot_d_;
};

}  // namespace grasplab

// Position control of the BH8-280's fingers along waypoints (paper Section IV-B): per-finger
// inner-joint targets reached at a limited speed with a limited torque, the outer link coupled at
// a fixed ratio until the TorqueSwitch breaks away (the inner link then holds while the motor's
// remaining travel closes the outer link through its own gearing, 375:1 against the inner link's
// 125:1, so an inner target q_t puts the outer link at q_o,break + (q_t - q_i,break) x ratio; it
// re-engages on opening where the outer link meets the coupling line; nothing closes while a
// finger opens: an outer link a load pushed open past the line stays while the inner link opens
// down to it), spread control, and per-finger "reached" and "stuck" flags. Joint motors are
// Bullet velocity motors with a torque ceiling, as the hand's own servo loops are velocity loops
// with current limits. By default a load above the ceiling backdrives a finger; with
// `worm_hold_torque_nm` > 0 the drive is non-backdrivable, as the real BH8-280's worm gears are:
// a load may stall the driven joint but not move it against its motor.
#pragma once

#include <vector>

#include "grasplab/finger_drive.hpp"
#include "grasplab/rig.hpp"

class btMultiBodyJointMotor;

namespace grasplab {

class WormLock;  // finger_control.cpp

class FingerController {
 public:
  FingerController(const HandArmRig& rig, const FingerControlParams& params = {});
  ~FingerController();
  FingerController(const FingerController&) = delete;
  FingerController& operator=(const FingerController&) = delete;

  int fingerCount() const { return static_cast<int>(fingers_.size()); }
  // Inner-joint target (rad) of one finger; the outer link follows the coupling.
  void setTarget(int finger, double inner_rad);
  void setTargets(const std::vector<double>& inner_rad);
  void setSpreadTarget(double rad);
  // A trajectory of inner-joint waypoints (rad) for one finger; the finger heads for the first.
  // advanceWaypoint() sends the next one (the caller decides when: Algorithm 2 waits until every
  // finger has reached its current waypoint). Returns false when the finger is at its last.
  void setWaypoints(int finger, const std::vector<double>& inner_rad);
  bool advanceWaypoint(int finger);
  int waypointIndex(int finger) const { return fingers_.at(static_cast<std::size_t>(finger)).waypoint; }
  int waypointCount(int finger) const { return static_cast<int>(fingers_.at(static_cast<std::size_t>(finger)).waypoints.size()); }
  bool atLastWaypoint(int finger) const { return waypointIndex(finger) + 1 >= waypointCount(finger); }
  // Torque ceiling of a finger's inner joint (N m); default the rig's limit.
  void setTorqueLimit(int finger, double torque_nm);
  // One control cycle: motor commands for the next physics steps.
  void update(double dt_s);

  double innerPosition(int finger) const;   // rad, the inner joint's true angle
  double outerPosition(int finger) const;   // rad
  // The motor's position in inner-joint units (the hand's motor encoder; what a target is
  // compared with): the inner joint while coupled, and after a breakaway the inner angle there
  // plus the outer link's further travel divided by the coupling ratio.
  double motorPosition(int finger) const;
  double spreadPosition() const;
  double innerTorque(int finger) const;     // N m applied by the inner motor in the last step
  double target(int finger) const { return fingers_.at(static_cast<std::size_t>(finger)).target; }
  bool reached(int finger) const { return fingers_.at(static_cast<std::size_t>(finger)).reached; }
  bool stuck(int finger) const { return fingers_.at(static_cast<std::size_t>(finger)).stuck; }
  bool brokenAway(int finger) const { return fingers_.at(static_cast<std::size_t>(finger)).broken_away; }
  bool allReached() const;
  bool spreadReached() const;

 private:
  struct Finger {
    FingerRig rig;
    btMultiBodyJointMotor* inner_motor = nullptr;
    btMultiBodyJointMotor* outer_motor = nullptr;
    WormLock* inner_lock = nullptr;  // non-null when the drive is non-backdrivable
    WormLock* outer_lock = nullptr;
    double coupling_max_impulse = 0.0;
    double target = 0.0;
    double torque_limit_nm = 0.0;
    bool reached = true, stuck = false, broken_away = false, reengaging = false;
    double break_inner = 0.0, break_outer = 0.0;  // joint angles (rad) when the TorqueSwitch broke away
    double progress_q = 0.0, progress_timer = 0.0;
    double inner_velocity = 0.0, outer_velocity = 0.0;  // last commanded, rad/s
    std::vector<double> waypoints;
    int waypoint = 0;
  };
  double ramp(double& current, double desired, double dt_s) const;
  // Outer-joint angle (rad) at which the motor reaches the inner-joint target after a breakaway.
  static double outerTargetAfterBreakaway(const Finger& f);
  void setCoupled(Finger& f, bool coupled);
  HandArmRig rig_;
  FingerControlParams params_;
  double physics_dt_ = 0.001;
  std::vector<Finger> fingers_;
  btMultiBodyJointMotor* spread_motor_ = nullptr;
  double spread_target_ = 0.0;
  double spread_velocity_ = 0.0;
  std::vector<btMultiBodyJointMotor*> owned_;  // motors and locks
};

}  // namespace grasplab

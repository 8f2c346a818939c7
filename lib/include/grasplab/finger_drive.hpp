// The BH8-280 finger drive's parameters (data: experiment descriptors set them in [hand]).
// Angles are joint angles (rad; inner joints 0 open .. 2.44 closed), torques at the joint (N m).
#pragma once

namespace grasplab {

struct FingerControlParams {
  double closing_speed_radps = 2.44;   // rad/s, inner joint: fully open to closed (140 deg) in 1.0 s
  double spread_speed_radps = 6.28;    // rad/s, spread: 180 deg in 0.5 s
  double position_gain_per_s = 25.0;   // 1/s: velocity command = gain x position error, then limited
  double max_acceleration_radps2 = 60.0;  // rad/s^2: velocity commands ramp (no step changes: a step
                                          // would jerk the distal link and spike the strain gauge)
  double reached_tolerance_rad = 0.02;  // rad: a finger within this of its target has reached it
  double stuck_time_s = 0.15;          // s: no progress for this long while not reached: stuck
  double stuck_progress_rad = 0.004;   // rad: progress below this counts as none
  double breakaway_torque_nm = 0.6;    // N m: TorqueSwitch: inner-joint torque that decouples (EST)
  double hold_torque_nm = 5.0;         // N m: the TorqueSwitch's hold on the inner link after breakaway
  // N m at the driven joint (the inner joint while coupled, the outer after a breakaway). 0: the
  // drive yields where a load exceeds its torque ceiling (a velocity loop with a current limit).
  // > 0: a worm gear, which a load cannot turn: the driven joint never moves against the
  // direction its motor drives it (closing, opening, or holding at a target) while the load's
  // torque is below this; the motor's ceiling still bounds what the finger pushes with.
  double worm_hold_torque_nm = 0.0;
  // rad: a worm-held joint pushed this far from the angle it holds has slipped (its load beat the
  // hold torque) and holds where it went; below this it is pulled back (what an unconverged solve
  // lets through in a step), so a hold does not creep.
  double worm_slip_rad = 0.01;
  double reengage_tolerance_rad = 0.01;  // rad: the outer link re-couples this near the coupling line
};

}  // namespace grasplab

// Sensor emulators faithful to the WAM/BH8-280 hardware (../shared/reference/physical-parameters.md):
// the wrist force/torque sensor, the finger strain gauges and the joint encoders, each drawing its
// noise from its own RandomStream. Ground-truth readings (the exact wrench, the exact distal
// torque) exist for evaluation and are named as such.
#pragma once

#include <LinearMath/btAlignedObjectArray.h>
#include <LinearMath/btQuaternion.h>
#include <LinearMath/btVector3.h>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "grasplab/random.hpp"
#include "grasplab/rig.hpp"

struct btMultiBodyJointFeedback;
class btMultiBodyDynamicsWorld;

namespace grasplab {

struct Wrench {
  btVector3 force{0, 0, 0};   // N
  btVector3 torque{0, 0, 0};  // N m, about the frame's origin
};

struct ForceTorqueSensorParams {
  btVector3 force_range_n{80, 80, 135};          // saturation, +- per axis, sensor frame
  btVector3 torque_range_nm{2.75, 2.75, 2.75};
  btVector3 force_resolution_n{0.05, 0.05, 0.08};  // quantization step
  btVector3 torque_resolution_nm{0.0015, 0.0015, 0.0015};
  btVector3 force_noise_n{0.06, 0.06, 0.10};       // standard deviation (about 2 bits of 12)
  btVector3 torque_noise_nm{0.002, 0.002, 0.002};
  btVector3 force_bias_n{0, 0, 0};                 // constant offset
  btVector3 torque_bias_nm{0, 0, 0};
  double lowpass_cutoff_hz = 0.0;                  // first-order filter; 0 = off
  bool noise = true;                               // false: only bias, filter, range and resolution
};

// The wrench the arm side exerts on the hand side across the F/T joint, in the sensor frame
// (the joint's frame on the hand-side link), about the sensor origin.
//
// It is measured by Newton-Euler on the hand (every link beyond the sensor): the arm's wrench is
// what, with gravity and the contact forces on those links, produces their accelerations over the
// last step. Bullet's own joint feedback is not used: in 3.24 it counts addJointTorque twice and
// leaves out the joint-space constraints (motors, couplings) that hold the fingers. Call
// afterStep() after every physics step (RobotSession does); forces a program adds directly to hand
// links with addLinkForce are not seen, as a real sensor would not see a force that does not exist.
class WristForceTorqueSensor {
 public:
  WristForceTorqueSensor(const HandArmRig& rig, const ForceTorqueSensorParams& params, std::uint64_t seed);
  WristForceTorqueSensor(const WristForceTorqueSensor&) = delete;
  WristForceTorqueSensor& operator=(const WristForceTorqueSensor&) = delete;

  // Updates the ground-truth wrench from the step just taken (`dt_s`, s). Forces added to the
  // hand with addLinkForce for that step can be passed in `applied` (world frame, at link COMs).
  void afterStep(double dt_s);
  // Declares an external force applied to a hand link during the coming step (test rigs, pushes
  // by a program): world frame, N, at `point_world`.
  void addAppliedForce(int link, const btVector3& force_world, const btVector3& point_world);
  // Ground truth from the last step, no sensor effects.
  Wrench trueWrench() const { return true_wrench_; }
  // One reading as the hardware gives it; `dt_s` is the time since the last reading (filter).
  Wrench read(double dt_s);
  const ForceTorqueSensorParams& params() const { return params_; }

 private:
  struct Applied {
    int link;
    btVector3 force, point;
  };
  btMultiBody* multibody_;
  btMultiBodyDynamicsWorld* world_;
  int link_;
  btTransform sensor_in_link_;
  std::vector<int> hand_links_;       // the sensor link and its descendants
  std::vector<bool> in_hand_;         // per Bullet link
  std::vector<btVector3> prev_v_, prev_w_;  // link COM velocities after the previous step, world
  std::vector<btVector3> v_, w_;            // this step's (kept to avoid allocating per step)
  btAlignedObjectArray<btQuaternion> scratch_q_;
  btAlignedObjectArray<btVector3> scratch_m_;
  std::vector<Applied> applied_;
  ForceTorqueSensorParams params_;
  RandomStream noise_;
  Wrench true_wrench_;
  Wrench filtered_;
  bool has_filtered_ = false;
};

struct StrainGaugeParams {
  double counts_at_no_load = 2000.0;    // raw counts at zero distal torque
  double counts_per_nm = 2048.0;        // raw counts per N m of distal torque
  double noise_counts = 6.0;            // standard deviation per reading
  double drift_counts_per_sqrt_s = 1.0;  // random-walk drift rate
  std::vector<double> calibration_offset_counts;  // per finger (empty: none)
  double contact_threshold_counts = 50.0;  // the paper's binary contact threshold
  double overload_torque_nm = 1.14;     // above this the real hand stops the finger
  bool noise = true;                    // false: no noise and no drift
};

// One strain gauge per finger between the inner and outer link: raw counts (0..4095) of the torque
// across the distal joint, positive when the fingertip is pushed against its closing direction.
class StrainGauges {
 public:
  StrainGauges(const HandArmRig& rig, const StrainGaugeParams& params, std::uint64_t seed);
  ~StrainGauges();
  StrainGauges(const StrainGauges&) = delete;
  StrainGauges& operator=(const StrainGauges&) = delete;

  int fingerCount() const { return static_cast<int>(fingers_.size()); }
  // Ground truth: torque across finger f's distal joint after the last step, N m.
  double trueDistalTorque(int finger) const;
  // Takes a reading of every gauge (advancing drift by dt_s); returns raw counts.
  const std::vector<int>& read(double dt_s);
  const std::vector<int>& counts() const { return counts_; }
  // Records the current counts as references S_ref (done when a primitive starts).
  void recordReference();
  // |S - S_ref| above the threshold, from the latest reading.
  bool contact(int finger) const;
  // Overload events: readings whose true torque exceeded the overload limit, per finger.
  const std::vector<int>& overloadEvents() const { return overloads_; }
  const StrainGaugeParams& params() const { return params_; }

 private:
  struct Finger {
    int outer_link;
  };
  btMultiBody* multibody_;
  btMultiBodyDynamicsWorld* world_;
  StrainGaugeParams params_;
  RandomStream noise_;
  std::vector<Finger> fingers_;
  std::vector<double> drift_;
  std::vector<int> counts_, reference_, overloads_;
};

// Joint position encoders with an optional calibration bias per joint (a kinematic error source).
class JointEncoders {
 public:
  JointEncoders(btMultiBody& multibody, std::vector<int> links, std::vector<double> bias_rad = {});
  std::vector<double> positions() const;   // rad (true + bias)
  std::vector<double> velocities() const;  // rad/s
  const std::vector<int>& links() const { return links_; }

 private:
  btMultiBody* multibody_;
  std::vector<int> links_;
  std::vector<double> bias_;
};

}  // namespace grasplab

// The robot side of a trial: the WAM + BH8-280 with its sensors and low-level controllers,
// turning measurements into a plugin's sensor frame and a plugin's command into joint torques and
// finger targets at the control rate. Everything a primitive sees passes through sense().
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "grasplab/arm_control.hpp"
#include "grasplab/finger_control.hpp"
#include "grasplab/grasp_planner.hpp"
#include "grasplab/plugin_abi.h"
#include "grasplab/plugin_host.hpp"
#include "grasplab/rig.hpp"
#include "grasplab/sensors.hpp"
#include "grasplab/world.hpp"

namespace grasplab {

// What the robot believes about the scene (perception, with its errors), in the world frame.
struct Perception {
  btTransform object_pose = btTransform::getIdentity();
  btVector3 surface_point{0, 0, 0};
  btVector3 surface_normal{0, 0, 1};
};

// Whether a control period (s) is a whole number (>= 1) of physics steps of `time_step_s` (s),
// to a relative 1e-9: a session advances the world by exactly its control period per cycle.
bool controlPeriodInWholeSteps(double control_period_s, double time_step_s);

struct SessionParams {
  double control_period_s = 0.002;          // 500 Hz, the WAM's control loop
  ForceTorqueSensorParams wrist_ft;
  StrainGaugeParams strain;
  OscParams arm;
  FingerControlParams fingers;
  std::vector<double> arm_encoder_bias_rad;  // per arm joint (empty: none)
  bool grant_ground_truth = false;           // primitives see ground truth only when granted
  std::uint64_t seed = 0;                    // trial seed; each sensor derives its own stream
};

struct HandPreshape {
  double spread_rad = 0.0;
  std::array<double, 3> inner_rad{0, 0, 0};
};

class RobotSession {
 public:
  RobotSession(World& world, Body& robot, const SessionParams& params, const RigNames& names = {});
  ~RobotSession();

  // --- Set-up before a trial starts (these place the robot; never call them during a trial).
  // Puts the palm frame at `palm_world` by inverse kinematics from the current joints; returns
  // false (with the reason in *why) when out of reach or when the robot, in its current finger
  // pre-shape, would start deeper inside another body (the object or the table) than the collision margin
  // (PhysicsSettings::collision_margin_m, 1 mm).
  bool placePalm(const btTransform& palm_world, std::string* why = nullptr);
  void setPreshape(const HandPreshape& preshape);

  void setPerception(const Perception& p) { perception_ = p; }
  const Perception& perception() const { return perception_; }
  void setObject(const Body* object) { object_ = object; }  // for ground truth only
  // The grasp planner offered to primitives that declare GRASPLAB_SENSE_GRASP_PLANNER; it must
  // plan on the perceived scene. Planning takes wall time, no simulated time. Empty: none.
  using GraspPlanningService = std::function<GraspPlanResult(const GraspPlannerParams&)>;
  void setGraspPlanner(GraspPlanningService planner);

  // --- The control loop.
  // Sensor readings for the primitive; `primitive_time_s` since it started.
  grasplab_sensor_frame sense(double primitive_time_s);
  // Applies a primitive's command (channels it sets) to the controllers.
  void actuate(const grasplab_command& command);
  // One control period: controllers update, physics steps with the torques applied.
  void advance();
  double time() const;  // s, world time

  // Ground truth (evaluation): palm pose and fingertip contact forces.
  btTransform truePalmPose() const;
  // True when the state holds NaN or absurd velocities (a physics blow-up).
  bool simulationFailed() const;

  World& world() { return world_; }
  Body& robot() { return robot_; }
  const HandArmRig& rig() const { return rig_; }
  OperationalSpaceController& arm() { return *arm_; }
  FingerController& fingers() { return *fingers_; }
  StrainGauges& strainGauges() { return *strain_; }
  WristForceTorqueSensor& wristSensor() { return *ft_; }
  const SessionParams& params() const { return params_; }
  const Wrench& lastWrench() const { return last_wrench_; }
  const std::vector<int>& lastStrain() const { return strain_->counts(); }

 private:
  World& world_;
  Body& robot_;
  SessionParams params_;
  HandArmRig rig_;
  std::unique_ptr<JointEncoders> encoders_;
  std::unique_ptr<WristForceTorqueSensor> ft_;
  std::unique_ptr<StrainGauges> strain_;
  std::unique_ptr<OperationalSpaceController> arm_;
  std::unique_ptr<FingerController> fingers_;
  btTransform sensor_in_palm_;  // the wrist sensor frame in the palm frame
  Perception perception_;
  const Body* object_ = nullptr;
  Wrench last_wrench_;
  GraspPlanningService planner_;
  grasplab_host_services services_{};
};

// How a primitive ended.
struct PrimitiveOutcome {
  std::string primitive;
  int code = GRASPLAB_RUNNING;   // SUCCEEDED, FAILED, PLUGIN_ERROR (or RUNNING on timeout)
  std::string outcome;           // "succeeded", a failure class, "plugin_error", "timeout", "sim_error",
                                 // "stopped" (the host's stop_when ended it)
  std::string reason;            // the plugin's text
  double duration_s = 0.0;
  std::vector<std::pair<std::string, double>> metrics;
};

// Runs a primitive at the control rate until it finishes, fails, or its time budget runs out.
// The command returned with `succeeded` is applied (not stepped): it is the robot's state when
// the next primitive starts.
// `each_cycle` (optional) sees every frame and command, for traces.
// `stop_when` (optional) is asked after every control cycle, before the blow-up check; true ends
// the primitive as "stopped" (a judge watching ground truth: the object fell off the table).
PrimitiveOutcome runPrimitive(RobotSession& session, PrimitiveInstance& primitive, double time_budget_s,
                              const std::function<void(const grasplab_sensor_frame&, const PrimitiveStep&)>& each_cycle = {},
                              const std::function<bool()>& stop_when = {});

}  // namespace grasplab

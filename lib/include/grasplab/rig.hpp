// The robot as the sensors and low-level controllers see it: which Bullet links of one
// btMultiBody are the arm, the wrist force/torque sensor, the hand and its fingers. It refers to
// Bullet objects only, so a program that built its own btMultiBody (without GraspLab's loader)
// can fill it in by hand and use GraspLab's sensors and controllers.
//
// Frames: a link's "principal frame" is Bullet's link frame (centre of mass, principal axes).
// Units SI.
#pragma once

#include <LinearMath/btTransform.h>

#include <string>
#include <vector>

#include "grasplab/rig_names.hpp"

class btMultiBody;
class btMultiBodyConstraint;
class btMultiBodyDynamicsWorld;

namespace grasplab {

class Body;
class World;

struct FingerRig {
  int inner_link = -1;                       // Bullet link of the proximal link (flexion joint)
  int outer_link = -1;                       // Bullet link of the distal link (coupled joint)
  btVector3 tip_in_outer{0, 0, 0};           // fingertip centre, outer link's principal frame, m
  btMultiBodyConstraint* coupling = nullptr;  // outer = ratio * inner (nullptr: not coupled)
  double coupling_ratio = 1.0 / 3.0;          // outer / inner
};

struct HandArmRig {
  btMultiBody* multibody = nullptr;
  btMultiBodyDynamicsWorld* world = nullptr;  // needed to add joint motors
  std::vector<int> arm_links;                // Bullet links of the arm's movable joints, base to tip
  std::vector<double> arm_torque_limits_nm;  // per arm joint
  std::vector<double> arm_lower_rad, arm_upper_rad;  // joint limits per arm joint
  int tip_link = -1;                          // link carrying the control (palm) frame
  btTransform control_in_tip = btTransform::getIdentity();  // palm frame, tip principal frame
  int wrist_sensor_link = -1;                 // link on the hand side of the force/torque sensor (-1: none)
  btTransform sensor_in_link = btTransform::getIdentity();  // sensor frame, that link's principal frame
  int spread_link = -1;                       // leader spread joint's link (-1: no spread)
  btMultiBodyConstraint* spread_coupling = nullptr;  // follower spread coupling, if any
  std::vector<FingerRig> fingers;
  double finger_torque_limit_nm = 1.5;        // inner-joint motor torque limit
  double spread_torque_limit_nm = 1.0;
};

// Builds the rig of a body loaded by GraspLab. Throws std::invalid_argument naming a missing part.
HandArmRig makeRig(World& world, Body& body, const RigNames& names = {});

// Applies a revolute joint torque as an equal and opposite pair of link torques about the joint
// axis. Dynamically the same as btMultiBody::addJointTorque, but Bullet 3.24 counts
// addJointTorque twice in joint feedback, which would corrupt the force/torque sensor.
// Prismatic joints fall back to addJointForce (their feedback is then not exact).
void addJointTorqueAsLinkPair(btMultiBody& multibody, int link, double torque);

}  // namespace grasplab

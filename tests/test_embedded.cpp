// GraspLab's sensors and controllers in a Bullet program that built its own world and
// btMultiBody, without GraspLab's loader or World: a six-joint arm with a 1 kg "hand" block
// behind a fixed sensor joint. This is also the example of embedding GraspLab.
#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <gtest/gtest.h>

#include "grasplab/arm_control.hpp"
#include "grasplab/rig.hpp"
#include "grasplab/sensors.hpp"

namespace {

TEST(Embedding, SensorsAndOperationalSpaceControlOnAHandBuiltMultibody) {
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher(&configuration);
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world(&dispatcher, &broadphase, &solver, &configuration);
  world.setGravity(btVector3(0, 0, -9.81));
  world.getSolverInfo().m_timeStep = 0.001;

  // Six revolute links of 1 kg, 0.2 m long, then the 1 kg hand on a fixed joint.
  const int links = 7;
  btMultiBody arm(links, 0.0, btVector3(0, 0, 0), true, false);
  const btVector3 axes[6] = {{0, 0, 1}, {0, 1, 0}, {0, 1, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}};
  const btVector3 rod_inertia(1.0 * 0.04 / 12.0 + 1e-4, 1.0 * 0.04 / 12.0 + 1e-4, 2e-4);
  for (int i = 0; i < 6; ++i) {
    const btVector3 from_parent_com = i == 0 ? btVector3(0, 0, 0.1) : btVector3(0, 0, 0.1);
    arm.setupRevolute(i, 1.0, rod_inertia, i - 1, btQuaternion::getIdentity(), axes[i], from_parent_com, btVector3(0, 0, 0.1), true);
  }
  const btVector3 hand_inertia(1.0 * 0.02 / 12.0, 1.0 * 0.02 / 12.0, 1.0 * 0.02 / 12.0);
  arm.setupFixed(6, 1.0, hand_inertia, 5, btQuaternion::getIdentity(), btVector3(0, 0, 0.1), btVector3(0, 0, 0.05));
  arm.finalizeMultiDof();
  arm.setLinearDamping(0);
  arm.setAngularDamping(0);
  const double q0[6] = {0.3, 0.6, -1.1, 0.2, 0.9, -0.3};
  for (int i = 0; i < 6; ++i) arm.setJointPos(i, q0[i]);
  world.addMultiBody(&arm);

  // The rig names the parts; the sensor frame is the fixed joint's pivot, 5 cm below the hand COM.
  grasplab::HandArmRig rig;
  rig.multibody = &arm;
  rig.world = &world;
  rig.arm_links = {0, 1, 2, 3, 4, 5};
  rig.arm_torque_limits_nm.assign(6, 200.0);
  rig.arm_lower_rad.assign(6, -3.0);
  rig.arm_upper_rad.assign(6, 3.0);
  rig.tip_link = 6;
  rig.control_in_tip = btTransform::getIdentity();
  rig.wrist_sensor_link = 6;
  rig.sensor_in_link = btTransform(btQuaternion::getIdentity(), btVector3(0, 0, -0.05));

  grasplab::ForceTorqueSensorParams p;
  p.noise = false;
  grasplab::WristForceTorqueSensor ft(rig, p, 1);
  grasplab::JointEncoders encoders(arm, rig.arm_links);
  grasplab::OscParams params;
  params.pose_hold_gain_per_s = 0.0;  // gravity compensation and damping only
  grasplab::OperationalSpaceController osc(rig, world.getGravity(), params);
  const btVector3 start = osc.controlFramePose(encoders.positions()).getOrigin();
  double worst = 0.0;
  for (int cycle = 0; cycle < 1000; ++cycle) {  // 2 s at 500 Hz over 1 kHz physics
    osc.update(encoders.positions(), encoders.velocities(), 0.002);
    for (int k = 0; k < 2; ++k) {
      osc.applyTorques();
      world.stepSimulation(0.001, 0, 0.001);
      ft.afterStep(0.001);
    }
    worst = std::max(worst, (osc.controlFramePose(encoders.positions()).getOrigin() - start).length());
  }
  EXPECT_LT(worst, 1e-3) << "the hand drifted " << worst * 1e3 << " mm";
  btAlignedObjectArray<btQuaternion> sq;
  btAlignedObjectArray<btVector3> sm;
  arm.forwardKinematics(sq, sm);
  const btTransform sensor = arm.getLink(6).m_cachedWorldTransform * rig.sensor_in_link;
  const btVector3 expected = sensor.getBasis().transpose() * btVector3(0, 0, 9.81);
  const btVector3 got = ft.read(0.002).force;
  EXPECT_LT((got - expected).length(), 0.01 * 9.81) << "read (" << got.x() << ", " << got.y() << ", " << got.z() << ") N";
  world.removeMultiBody(&arm);
}

}  // namespace

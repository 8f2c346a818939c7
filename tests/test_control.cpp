// Sensors and low-level control on the WAM + BH8-280: wrist force/torque, strain gauges,
// operational-space control, finger position control, landing control geometry, and agreement of
// the KDL and Bullet dynamics.
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "grasplab/arm_control.hpp"
#include "grasplab/finger_control.hpp"
#include "grasplab/hand_kinematics.hpp"
#include "grasplab/primitive.hpp"
#include "grasplab/random.hpp"
#include "grasplab/robot_session.hpp"
#include "grasplab/scene.hpp"
#include "grasplab/sensors.hpp"
#include "grasplab/world.hpp"
#include "test_support.hpp"

namespace grasplab {
namespace {

// Palm at about (0.56, 0, 0.24) m, pointing straight down (found by a search over j2, j4, j6).
const std::vector<double> kPalmDown{0, 0.85, 0, 2.05, 0, 0.241593, 0};
const double kControlDt = 0.002;  // 500 Hz
const double kCupInner = 1.0;     // rad

double handMass(const RobotModel& m) {
  double mass = 0.0;
  const int hand = m.findLink("bh_base");
  for (std::size_t l = static_cast<std::size_t>(hand); l < m.links.size(); ++l) mass += m.links[l].inertial.mass_kg;
  return mass;
}

struct ArmScene {
  std::unique_ptr<World> world;
  Body* arm = nullptr;
  Body* table = nullptr;
  HandArmRig rig;
  std::unique_ptr<OperationalSpaceController> osc;
  std::unique_ptr<FingerController> fingers;
  std::unique_ptr<JointEncoders> encoders;
  WristForceTorqueSensor* ft = nullptr;  // updated after every physics step when set
  btVector3 tip_load{0, 0, 0};            // N, world: pulls at the arm's tip link in every physics step

  // Runs `seconds` of control at 500 Hz over 1 kHz physics; `each` is called every control cycle.
  template <typename F>
  void run(double seconds, F each) {
    const int cycles = static_cast<int>(std::lround(seconds / kControlDt));
    const int steps_per_cycle = static_cast<int>(std::lround(kControlDt / world->settings().time_step_s));
    for (int c = 0; c < cycles; ++c) {
      osc->update(encoders->positions(), encoders->velocities(), kControlDt);
      if (fingers) fingers->update(kControlDt);
      each(c);
      for (int s = 0; s < steps_per_cycle; ++s) {
        if (!tip_load.isZero()) rig.multibody->addLinkForce(rig.tip_link, tip_load);
        osc->applyTorques();
        world->step();
        if (ft) ft->afterStep(world->settings().time_step_s);
      }
    }
  }
  void run(double seconds) {
    run(seconds, [](int) {});
  }
};

ArmScene armScene(bool with_table, const OscParams& params = {}, bool finger_control = true,
                  const PhysicsSettings& physics = {}) {
  ArmScene s;
  s.world = std::make_unique<World>(physics, test::options().materials);
  if (with_table) {
    const btTransform top(btQuaternion::getIdentity(), btVector3(0.6, 0.0, 0.10));
    s.table = &s.world->addBody(test::load("scenes/table.urdf"), top, BodyOptions{"table", true, false});
  }
  s.arm = &s.world->addBody(test::load("robots/wam7_bh280.urdf"), btTransform::getIdentity(), BodyOptions{"arm", true, true});
  for (std::size_t k = 0; k < kPalmDown.size(); ++k) s.arm->resetJointPosition("wam_j" + std::to_string(k + 1), kPalmDown[k]);
  // Fingers in a cup (inner joints at 1 rad): pointing mostly along the palm normal, tips in.
  for (int f = 1; f <= 3; ++f) s.arm->resetJointPosition("bh_finger" + std::to_string(f) + "_inner_joint", kCupInner);
  s.rig = makeRig(*s.world, *s.arm);
  s.encoders = std::make_unique<JointEncoders>(*s.rig.multibody, s.rig.arm_links);
  s.osc = std::make_unique<OperationalSpaceController>(s.rig, btVector3(0, 0, -9.81), params);
  if (finger_control) {
    s.fingers = std::make_unique<FingerController>(s.rig);
    s.fingers->setTargets({kCupInner, kCupInner, kCupInner});
  }
  return s;
}

btVector3 sensorFrameVector(const ArmScene& s, const btVector3& world_vector) {
  const btTransform sensor = s.rig.multibody->getLink(s.rig.wrist_sensor_link).m_cachedWorldTransform * s.rig.sensor_in_link;
  return sensor.getBasis().transpose() * world_vector;
}

ForceTorqueSensorParams noiseless() {
  ForceTorqueSensorParams p;
  p.noise = false;
  p.force_resolution_n = btVector3(0, 0, 0);
  p.torque_resolution_nm = btVector3(0, 0, 0);
  return p;
}

TEST(WristForceTorque, StaticPayloadReadsTheHandWeightUnderComputedTorqueControl) {
  ArmScene s = armScene(false);
  WristForceTorqueSensor ft(s.rig, noiseless(), 1);
  s.ft = &ft;
  s.run(1.0);
  btVector3 mean(0, 0, 0);
  int n = 0;
  s.run(0.5, [&](int) {
    mean += ft.read(kControlDt).force;
    ++n;
  });
  mean /= n;
  const double weight = handMass(s.arm->model()) * 9.81;
  const btVector3 expected = sensorFrameVector(s, btVector3(0, 0, weight));  // the arm holds the hand up
  EXPECT_LT((mean - expected).length(), 0.01 * weight) << "read (" << mean.x() << ", " << mean.y() << ", " << mean.z()
                                                      << ") N, expected (" << expected.x() << ", " << expected.y() << ", "
                                                      << expected.z() << ") N";
}

TEST(WristForceTorque, StaticPayloadIsRightWithJointMotorsToo) {
  // The arm held by Bullet velocity motors instead of torques: the reading must not depend on the
  // arm's control mode.
  ArmScene s = armScene(false, {}, true);
  std::vector<std::unique_ptr<btMultiBodyJointMotor>> motors;
  for (int link : s.rig.arm_links) {
    motors.push_back(std::make_unique<btMultiBodyJointMotor>(s.rig.multibody, link, 0.0, 200.0 * 0.001));
    s.world->bullet().addMultiBodyConstraint(motors.back().get());
  }
  WristForceTorqueSensor ft(s.rig, noiseless(), 1);
  for (int i = 0; i < 1000; ++i) {
    s.fingers->update(0.001);
    s.world->step();
    ft.afterStep(0.001);
  }
  const btVector3 f = ft.read(0.001).force;
  const double weight = handMass(s.arm->model()) * 9.81;
  const btVector3 expected = sensorFrameVector(s, btVector3(0, 0, weight));
  EXPECT_LT((f - expected).length(), 0.01 * weight);
  for (auto& m : motors) s.world->bullet().removeMultiBodyConstraint(m.get());
}

TEST(WristForceTorque, ExternalFingertipForceShowsUpWithTheRightSignAndSize) {
  OscParams stiff;  // hold the pose against the push (no saturation), so the hand is static
  stiff.pose_hold_max_error_m = 0.1;
  stiff.pose_hold_max_error_rad = 1.0;
  ArmScene s = armScene(false, stiff);
  WristForceTorqueSensor ft(s.rig, noiseless(), 1);
  s.ft = &ft;
  // In equilibrium the arm's wrench on the hand balances the hand's weight and a push F at F3's
  // fingertip:  f = -(m g_vec + F),  tau_o = -(c - o) x m g_vec - (tip - o) x F  (about the
  // sensor origin o). Compare the change of the reading when the push comes on with the change
  // of this expectation (computed from the ground-truth state each cycle).
  const btVector3 g(0, 0, -9.81);
  btMultiBody& mb = *s.rig.multibody;
  const FingerRig& f3 = s.rig.fingers[2];
  auto phase = [&](const btVector3& push, Wrench& got, Wrench& expected) {
    int n = 0;
    for (int c = 0; c < 1500; ++c) {
      s.osc->update(s.encoders->positions(), s.encoders->velocities(), kControlDt);
      s.fingers->update(kControlDt);
      btVector3 tip(0, 0, 0);
      for (int k = 0; k < 2; ++k) {
        btAlignedObjectArray<btQuaternion> q;
        btAlignedObjectArray<btVector3> m;
        mb.forwardKinematics(q, m);
        const btTransform outer = mb.getLink(f3.outer_link).m_cachedWorldTransform;
        tip = outer * f3.tip_in_outer;
        mb.addLinkForce(f3.outer_link, push);
        mb.addLinkTorque(f3.outer_link, (tip - outer.getOrigin()).cross(push));
        ft.addAppliedForce(f3.outer_link, push, tip);  // a program's push: declared to the sensor
        s.osc->applyTorques();
        s.world->step();
        ft.afterStep(s.world->settings().time_step_s);
      }
      if (c < 1000) continue;  // settle for 2 s, then average over 1 s
      const Wrench w = ft.read(kControlDt);
      got.force += w.force;
      got.torque += w.torque;
      double mass = 0.0;
      btVector3 com(0, 0, 0);
      for (int l = s.rig.tip_link; l < mb.getNumLinks(); ++l) {
        mass += mb.getLink(l).m_mass;
        com += mb.getLink(l).m_mass * mb.getLink(l).m_cachedWorldTransform.getOrigin();
      }
      com /= mass;
      const btTransform sensor = mb.getLink(s.rig.wrist_sensor_link).m_cachedWorldTransform * s.rig.sensor_in_link;
      const btMatrix3x3 to_sensor = sensor.getBasis().transpose();
      const btVector3 o = sensor.getOrigin();
      expected.force += to_sensor * (-(mass * g + push));
      expected.torque += to_sensor * (-(com - o).cross(mass * g) - (tip - o).cross(push));
      ++n;
    }
    for (Wrench* w : {&got, &expected}) {
      w->force /= n;
      w->torque /= n;
    }
  };
  Wrench got0, exp0, got1, exp1;
  phase(btVector3(0, 0, 0), got0, exp0);
  const btVector3 push(1.5, -1.0, 2.4);  // about 3 N, loading the finger joints too
  phase(push, got1, exp1);
  const btVector3 df = got1.force - got0.force, edf = exp1.force - exp0.force;
  const btVector3 dt = got1.torque - got0.torque, edt = exp1.torque - exp0.torque;
  EXPECT_LT((df - edf).length(), 0.02 * push.length())
      << "change (" << df.x() << ", " << df.y() << ", " << df.z() << ") N, expected (" << edf.x() << ", " << edf.y() << ", "
      << edf.z() << ") N";
  EXPECT_LT((dt - edt).length(), 0.02 * edt.length())
      << "change (" << dt.x() << ", " << dt.y() << ", " << dt.z() << ") N m, expected (" << edt.x() << ", " << edt.y() << ", "
      << edt.z() << ") N m";
}

// A primitive's frame carries the whole sensor-in-palm transform, so that it can take the wrist
// torque about any point of the hand: about a fingertip, a push on that tip alone shows none.
TEST(WristForceTorque, APrimitiveTakesTheTorqueAboutAFingertipFromItsFrame) {
  World world(PhysicsSettings{}, test::options().materials);
  Body& robot = world.addBody(test::load("robots/wam7_bh280.urdf"), btTransform::getIdentity(), BodyOptions{"robot", true, true});
  RobotSession session(world, robot, SessionParams{});
  const grasplab_sensor_frame raw = session.sense(0.0);
  // The sensor frame is the hand's root link frame (bh_base), the palm frame bh_palm_surface.
  const btTransform expected = robot.framePose("bh_palm_surface").inverse() * robot.framePose("bh_base");
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(raw.sensor_in_palm_m[k], expected.getOrigin()[k], 1e-9) << k;
  EXPECT_NEAR(raw.sensor_in_palm_m[2], -0.08, 1e-9);  // 80 mm behind the palm surface (URDF)
  const btQuaternion q = expected.getRotation();
  const double dot = q.x() * raw.sensor_in_palm_xyzw[0] + q.y() * raw.sensor_in_palm_xyzw[1] + q.z() * raw.sensor_in_palm_xyzw[2] +
                     q.w() * raw.sensor_in_palm_xyzw[3];
  EXPECT_NEAR(std::fabs(dot), 1.0, 1e-9);
  // The wrench a push P on finger 3's tip gives (the arm's on the hand: -P, about the sensor
  // origin -(tip - o) x P), written into the frame in sensor axes.
  grasplab_sensor_frame pushed = raw;
  const plugin::SensorFrame view(raw);
  const plugin::Vec3 tip = view.fingertip(2), origin = view.sensorOriginPalm();
  const plugin::Vec3 push(1.5, -1.0, 2.4);  // N, palm axes
  const Eigen::Quaterniond palm_from_sensor(raw.sensor_in_palm_xyzw[3], raw.sensor_in_palm_xyzw[0], raw.sensor_in_palm_xyzw[1],
                                            raw.sensor_in_palm_xyzw[2]);
  const plugin::Vec3 f_sensor = palm_from_sensor.inverse() * plugin::Vec3(-push);
  const plugin::Vec3 t_sensor = palm_from_sensor.inverse() * plugin::Vec3(-(tip - origin).cross(push));
  for (int k = 0; k < 3; ++k) pushed.wrist_force_n[k] = f_sensor[k], pushed.wrist_torque_nm[k] = t_sensor[k];
  const plugin::SensorFrame frame(pushed);
  EXPECT_LT(frame.wristTorquePalmAbout(tip).norm(), 1e-12);
  EXPECT_GT(frame.wristTorquePalmAbout(origin).norm(), 0.1);  // 3 N some 0.1-0.2 m from the sensor
  EXPECT_LT((frame.wristTorquePalmAbout(origin) - palm_from_sensor * frame.wristTorque()).norm(), 1e-12);
  EXPECT_LT((frame.wristForcePalm() + push).norm(), 1e-12);
}

TEST(SensorNoise, StatisticsMatchTheSpecificationAndAreReproducible) {
  ArmScene s = armScene(false, {}, false);
  ForceTorqueSensorParams p;
  p.force_range_n = btVector3(1e3, 1e3, 1e3);  // keep the static reading away from saturation
  WristForceTorqueSensor a(s.rig, p, 42);
  const int n = 10000;
  std::vector<Wrench> samples;
  for (int i = 0; i < n; ++i) samples.push_back(a.read(kControlDt));
  for (int k = 0; k < 3; ++k) {
    double mean = 0, sq = 0;
    for (const Wrench& w : samples) mean += w.force[k];
    mean /= n;
    for (const Wrench& w : samples) sq += (w.force[k] - mean) * (w.force[k] - mean);
    const double sd = std::sqrt(sq / (n - 1));
    EXPECT_NEAR(sd, p.force_noise_n[k], 0.1 * p.force_noise_n[k]) << "force axis " << k;
    double tmean = 0, tsq = 0;
    for (const Wrench& w : samples) tmean += w.torque[k];
    tmean /= n;
    for (const Wrench& w : samples) tsq += (w.torque[k] - tmean) * (w.torque[k] - tmean);
    EXPECT_NEAR(std::sqrt(tsq / (n - 1)), p.torque_noise_nm[k], 0.1 * p.torque_noise_nm[k]) << "torque axis " << k;
  }
  // Same seed: the same sequence; another seed: another.
  ArmScene s2 = armScene(false, {}, false);
  WristForceTorqueSensor b(s2.rig, p, 42);
  ArmScene s3 = armScene(false, {}, false);
  WristForceTorqueSensor c(s3.rig, p, 43);
  int same = 0, differ = 0;
  for (int i = 0; i < 100; ++i) {
    const Wrench wb = b.read(kControlDt), wc = c.read(kControlDt);
    same += (wb.force == samples[static_cast<std::size_t>(i)].force) ? 1 : 0;
    differ += (wc.force != samples[static_cast<std::size_t>(i)].force) ? 1 : 0;
  }
  EXPECT_EQ(same, 100);
  EXPECT_GT(differ, 90);

  StrainGaugeParams sp;
  sp.drift_counts_per_sqrt_s = 0.0;
  StrainGauges g(s.rig, sp, 42);
  std::vector<std::vector<int>> counts;
  for (int i = 0; i < n; ++i) counts.push_back(g.read(kControlDt));
  for (int f = 0; f < 3; ++f) {
    double mean = 0, sq = 0;
    for (const auto& c : counts) mean += c[static_cast<std::size_t>(f)];
    mean /= n;
    for (const auto& c : counts) sq += (c[static_cast<std::size_t>(f)] - mean) * (c[static_cast<std::size_t>(f)] - mean);
    EXPECT_NEAR(std::sqrt(sq / (n - 1)), sp.noise_counts, 0.1 * sp.noise_counts) << "finger " << f + 1;
  }
}

TEST(RandomStream, NormalSamplerMomentsAndIndependentStreams) {
  RandomStream r(7);
  const int n = 200000;
  double sum = 0, sq = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    sum += x;
    sq += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sq / n, 1.0, 0.01);
  EXPECT_NE(deriveSeed(1, "wrist_ft"), deriveSeed(1, "strain_gauges"));
  EXPECT_NE(deriveSeed(1, std::uint64_t{0}), deriveSeed(1, std::uint64_t{1}));
  EXPECT_EQ(deriveSeed(99, "x"), deriveSeed(99, "x"));
}

TEST(OperationalSpace, TracksAPalmNormalVelocityAndStrainDetectsTheTable) {
  ArmScene s = armScene(true);
  StrainGauges gauges(s.rig, StrainGaugeParams{}, 5);
  s.run(0.3);
  gauges.read(kControlDt);
  gauges.recordReference();
  const double speed = 0.05;
  s.osc->setHandTwist(Twist{btVector3(0, 0, speed), btVector3(0, 0, 0)}, TwistFrame::Palm);
  std::vector<double> z;
  std::array<double, 3> touch_time{-1, -1, -1};
  std::array<double, 3> table_force{0, 0, 0};  // ground truth at the end, N
  s.run(2.0, [&](int c) {
    z.push_back(s.osc->controlFramePose(s.encoders->positions()).getOrigin().z());
    gauges.read(kControlDt);
    for (int f = 0; f < 3; ++f)
      if (touch_time[static_cast<std::size_t>(f)] < 0 && gauges.contact(f)) touch_time[static_cast<std::size_t>(f)] = c * kControlDt;
  });
  for (const ContactPoint& c : s.world->contacts())
    for (int f = 0; f < 3; ++f)
      if (c.body_b == s.arm->index() && Body::bulletLink(c.link_b) == s.rig.fingers[static_cast<std::size_t>(f)].outer_link)
        table_force[static_cast<std::size_t>(f)] += c.normal_force_n;
      else if (c.body_a == s.arm->index() && Body::bulletLink(c.link_a) == s.rig.fingers[static_cast<std::size_t>(f)].outer_link)
        table_force[static_cast<std::size_t>(f)] += c.normal_force_n;
  // Steady state between 0.3 s and 0.6 s (before the fingertips, 3.8 cm above the table, touch).
  const double measured = (z[150] - z[300]) / (150 * kControlDt);
  EXPECT_NEAR(measured, speed, 0.05 * speed) << "palm speed along its normal; z at 0, 0.3, 0.6 s and end: " << z[0] << ", " << z[150]
                                              << ", " << z[300] << ", " << z.back();
  // Every fingertip pressed on the table with more than 2 N crosses the strain threshold; none
  // before the fingers reach the table (0.5 s at 5 cm/s for 4 cm minus the tip radius).
  int pressed = 0;
  for (int f = 0; f < 3; ++f) {
    const std::size_t i = static_cast<std::size_t>(f);
    if (touch_time[i] >= 0) {
      EXPECT_GT(touch_time[i], 0.5) << "finger " << f + 1 << " reported contact in the air";
    }
    if (table_force[i] > 2.0) {
      ++pressed;
      EXPECT_GE(touch_time[i], 0.0) << "finger " << f + 1 << " pressed with " << table_force[i] << " N but no contact";
    }
  }
  EXPECT_GE(pressed, 1) << "table forces " << table_force[0] << ", " << table_force[1] << ", " << table_force[2] << " N";
}

TEST(OperationalSpace, GravityCompensationWithZeroCommandHoldsTheHand) {
  OscParams p;
  p.pose_hold_gain_per_s = 0.0;  // pure gravity compensation and velocity damping
  ArmScene s = armScene(false, p);
  const btVector3 start = s.osc->controlFramePose(s.encoders->positions()).getOrigin();
  double worst = 0.0;
  s.run(10.0, [&](int) {
    worst = std::max(worst, (s.osc->controlFramePose(s.encoders->positions()).getOrigin() - start).length());
  });
  EXPECT_LT(worst, 1e-3) << "the hand drifted " << worst * 1e3 << " mm";
}

// Palm rise speed (m/s) over the last half of `seconds` with the hand asked to rise at `speed`
// while a constant `load` (N, world) pulls at the arm's tip link, which the controller's model
// does not know (an object held in the hand).
double riseSpeedUnderLoad(const OscParams& params, const btVector3& load, double speed, double seconds, double* u = nullptr) {
  ArmScene s = armScene(false, params);
  s.osc->setHandTwist(Twist{btVector3(0, 0, speed), btVector3(0, 0, 0)}, TwistFrame::World);
  s.tip_load = load;
  const int cycles = static_cast<int>(std::lround(seconds / kControlDt));
  double z_half = 0.0;
  s.run(seconds, [&](int c) {
    if (c == cycles / 2) z_half = s.osc->controlFramePose(s.encoders->positions()).getOrigin().z();
  });
  if (u) *u = s.osc->heldLoadVelocity();
  const double z_end = s.osc->controlFramePose(s.encoders->positions()).getOrigin().z();
  return (z_end - z_half) / (seconds - (cycles / 2) * kControlDt);
}

// How far a steady sideways push (N, world, at the tip link) moves the held hand after 3 s, with
// the drift correction's position gain set to `position_gain` (negative: the configured one).
double sidewaysGiveUnderPush(double position_gain) {
  ArmScene s = armScene(false, OscParams{});
  s.osc->setHoldGains(position_gain, -1.0);
  s.tip_load = btVector3(0, 4.0, 0);
  const btVector3 start = s.osc->controlFramePose(s.encoders->positions()).getOrigin();
  s.run(3.0);
  return (s.osc->controlFramePose(s.encoders->positions()).getOrigin() - start).y();
}

// compliant_grasp's yielding arm (ABI 8's armHoldGains): a lower position gain lets the same push
// move the hand further; a negative one is the configured gain.
TEST(OperationalSpace, ALowerHoldGainLetsAPushMoveTheHandFurther) {
  const double configured = sidewaysGiveUnderPush(-1.0), stiff = sidewaysGiveUnderPush(OscParams{}.pose_hold_gain_per_s);
  const double soft = sidewaysGiveUnderPush(4.0);
  EXPECT_EQ(configured, stiff);
  EXPECT_GT(configured, 0.0);
  EXPECT_GT(soft, 1.5 * stiff) << "soft " << soft * 1e3 << " mm, stiff " << stiff * 1e3 << " mm";
}

TEST(OperationalSpace, AHeldLoadTheModelDoesNotKnowIsStillLiftedAtTheCommandedSpeed) {
  // 16 N: the 1.65 kg shovel. Without the held-load compensation the velocity loop alone falls
  // short by load / (operational inertia x gain); with it the hand rises as asked.
  const btVector3 shovel(0, 0, -16.0);
  const double speed = 0.06;
  OscParams without;
  without.load_integral_gain_per_s = 0.0;
  const double slow = riseSpeedUnderLoad(without, shovel, speed, 1.5);
  double u = 0.0;
  const double compensated = riseSpeedUnderLoad(OscParams{}, shovel, speed, 1.5, &u);
  EXPECT_LT(slow, 0.5 * speed) << "the uncompensated arm rose at " << slow << " m/s";
  EXPECT_NEAR(compensated, speed, 0.05 * speed) << "the compensated arm rose at " << compensated << " m/s";
  EXPECT_GT(u, 0.02) << "held-load velocity " << u << " m/s";
  // No load: the compensation stays out of the way.
  const double free = riseSpeedUnderLoad(OscParams{}, btVector3(0, 0, 0), speed, 1.5, &u);
  EXPECT_NEAR(free, speed, 0.02 * speed);
  EXPECT_LT(u, 2e-3) << "held-load velocity with no load " << u << " m/s";
}

TEST(OperationalSpace, AHandPressedOnTheTableDoesNotWindTheLoadCompensationUp) {
  // One-sided: a support surface pushes the hand up, never down, so pressing on it leaves u at 0
  // (an integral in every direction stored the landing's push and pinned the fingers down).
  ArmScene s = armScene(true);
  s.osc->setHandTwist(Twist{btVector3(0, 0, -0.05), btVector3(0, 0, 0)}, TwistFrame::World);
  double worst = 0.0;
  s.run(2.0, [&](int) { worst = std::max(worst, s.osc->heldLoadVelocity()); });
  EXPECT_LT(worst, 1e-3) << "held-load velocity reached " << worst << " m/s while pressing on the table";
}

TEST(OperationalSpace, NullspaceMotionMovesTheJointsNotTheHand) {
  OscParams p;
  p.nullspace_gain = 0.0;
  ArmScene s = armScene(false, p);
  const std::vector<double> q0 = s.encoders->positions();
  const btVector3 start = s.osc->controlFramePose(q0).getOrigin();
  // Ask joint 3 (upper-arm roll) to turn; the projector keeps it in the null space.
  std::vector<double> request(7, 0.0);
  request[2] = 0.3;
  s.osc->setNullspaceVelocity(request);
  double worst = 0.0;
  s.run(3.0, [&](int) {
    worst = std::max(worst, (s.osc->controlFramePose(s.encoders->positions()).getOrigin() - start).length());
  });
  const std::vector<double> q1 = s.encoders->positions();
  double moved = 0.0;
  for (std::size_t i = 0; i < q0.size(); ++i) moved = std::max(moved, std::fabs(q1[i] - q0[i]));
  EXPECT_GT(moved, 0.1) << "the joints should move in the null space";
  EXPECT_LT(worst, 1e-3) << "the hand moved " << worst * 1e3 << " mm";
}

TEST(ArmDynamics, KdlTorquesReproduceTheCommandedAccelerationInBullet) {
  const auto arm = test::load("robots/wam7.urdf");
  World world(PhysicsSettings{}, test::options().materials);
  Body& b = world.addBody(arm, btTransform::getIdentity(), BodyOptions{"arm", true, false});
  RigNames names;
  names.hand_link = "wam_link7";
  names.control_frame = "wam_flange";
  names.wrist_ft_joint.clear();
  names.spread_joint.clear();
  names.spread_follower_joint.clear();
  names.inner_joints.clear();
  names.outer_joints.clear();
  names.tip_frames.clear();
  HandArmRig rig = makeRig(world, b, names);
  OperationalSpaceController osc(rig, btVector3(0, 0, -9.81));
  RandomStream rng(3);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> q(7), qd(7), qdd(7);
    for (int i = 0; i < 7; ++i) {
      q[static_cast<std::size_t>(i)] = rng.uniform(rig.arm_lower_rad[static_cast<std::size_t>(i)] + 0.3, rig.arm_upper_rad[static_cast<std::size_t>(i)] - 0.3);
      qd[static_cast<std::size_t>(i)] = rng.uniform(-0.5, 0.5);
      qdd[static_cast<std::size_t>(i)] = rng.uniform(-2.0, 2.0);
      b.resetJointPosition("wam_j" + std::to_string(i + 1), q[static_cast<std::size_t>(i)]);
    }
    for (int i = 0; i < 7; ++i) b.multibody().setJointVel(rig.arm_links[static_cast<std::size_t>(i)], qd[static_cast<std::size_t>(i)]);
    std::vector<double> m, c, g;
    osc.dynamics(q, qd, m, c, g);
    for (int i = 0; i < 7; ++i) {
      double tau = c[static_cast<std::size_t>(i)] + g[static_cast<std::size_t>(i)];
      for (int k = 0; k < 7; ++k) tau += m[static_cast<std::size_t>(i * 7 + k)] * qdd[static_cast<std::size_t>(k)];
      addJointTorqueAsLinkPair(b.multibody(), rig.arm_links[static_cast<std::size_t>(i)], tau);
    }
    world.step();
    for (int i = 0; i < 7; ++i) {
      const double got = (b.multibody().getJointVel(rig.arm_links[static_cast<std::size_t>(i)]) - qd[static_cast<std::size_t>(i)]) /
                         world.settings().time_step_s;
      worst = std::max(worst, std::fabs(got - qdd[static_cast<std::size_t>(i)]));
    }
  }
  EXPECT_LT(worst, 1e-6) << "worst joint acceleration mismatch " << worst << " rad/s^2";
}

// ------------------------------------------------------------------------------------- fingers

struct HandScene {
  std::unique_ptr<World> world;
  Body* hand = nullptr;
  HandArmRig rig;
  std::unique_ptr<FingerController> fingers;
};

HandScene handScene(const FingerControlParams& params = {}) {
  HandScene s;
  s.world = std::make_unique<World>(PhysicsSettings{}, test::options().materials);
  s.hand = &s.world->addBody(test::load("robots/bh280.urdf"), btTransform::getIdentity(), BodyOptions{"hand", true, true});
  RigNames names;
  names.arm_joints.clear();
  names.wrist_ft_joint.clear();  // a hand alone has no F/T sensor
  s.rig = makeRig(*s.world, *s.hand, names);
  s.fingers = std::make_unique<FingerController>(s.rig, params);
  return s;
}

TEST(Fingers, ReachTheirWaypointsWithinTheSpeedLimit) {
  HandScene s = handScene();
  s.fingers->setTargets({1.0, 1.0, 1.0});  // at spread 0 the fingers interleave over the palm
  double max_speed = 0.0;
  double reached_at = -1.0;
  for (int c = 0; c < 1000; ++c) {
    s.fingers->update(0.002);
    s.world->step(2);
    for (int f = 0; f < 3; ++f) max_speed = std::max(max_speed, std::fabs(s.rig.multibody->getJointVel(s.rig.fingers[static_cast<std::size_t>(f)].inner_link)));
    if (reached_at < 0 && s.fingers->allReached()) reached_at = (c + 1) * 0.002;
  }
  EXPECT_GT(reached_at, 0.0) << "fingers never reached 1 rad";
  EXPECT_LT(reached_at, 1.0);
  EXPECT_GE(reached_at, 1.0 / 2.44 * 0.95) << "faster than the speed limit";
  EXPECT_LT(max_speed, 2.44 * 1.05);
  for (int f = 0; f < 3; ++f) {
    EXPECT_NEAR(s.fingers->innerPosition(f), 1.0, 0.02);
    EXPECT_NEAR(s.fingers->outerPosition(f), 1.0 / 3.0, 0.01) << "outer coupled at 1/3";
    EXPECT_FALSE(s.fingers->stuck(f));
    EXPECT_FALSE(s.fingers->brokenAway(f));
  }
  // Open, then spread (flexed fingers at a wide spread would meet each other).
  s.fingers->setTargets({0.0, 0.0, 0.0});
  s.fingers->setSpreadTarget(1.2);
  double max_spread_speed = 0.0;
  for (int c = 0; c < 500; ++c) {
    s.fingers->update(0.002);
    s.world->step(2);
    max_spread_speed = std::max(max_spread_speed, std::fabs(s.rig.multibody->getJointVel(s.rig.spread_link)));
  }
  EXPECT_TRUE(s.fingers->spreadReached()) << "spread at " << s.fingers->spreadPosition();
  EXPECT_NEAR(s.hand->jointPosition(s.hand->model().findJoint("bh_finger2_spread_joint")), 1.2, 0.02) << "F2 mirrors F1";
  EXPECT_LT(max_spread_speed, 6.28 * 1.05);
}

TEST(Fingers, FollowWaypointsAdvancedTogether) {
  HandScene s = handScene();
  for (int f = 0; f < 3; ++f) s.fingers->setWaypoints(f, {0.3, 0.6, 0.9});
  std::vector<int> reached_order;
  for (int c = 0; c < 1500 && reached_order.size() < 3; ++c) {
    s.fingers->update(0.002);
    s.world->step(2);
    if (s.fingers->allReached()) {
      reached_order.push_back(s.fingers->waypointIndex(0));
      for (int f = 0; f < 3; ++f) s.fingers->advanceWaypoint(f);
    }
  }
  EXPECT_EQ(reached_order, (std::vector<int>{0, 1, 2}));
  for (int f = 0; f < 3; ++f) {
    EXPECT_TRUE(s.fingers->atLastWaypoint(f));
    EXPECT_NEAR(s.fingers->innerPosition(f), 0.9, 0.02);
  }
}

// A fixed post in F3's path: F3's inner link (from its knuckle at (0, 0.05, 0.0754), pointing
// along (0, cos q, sin q)) meets it at about q = 1.5 rad.
void addPost(HandScene& s) {
  const std::string post = R"(<robot name="post"><link name="post"><collision>
    <geometry><box size="0.04 0.01 0.01"/></geometry></collision></link></robot>)";
  const double theta = 1.85, along = 0.045;
  const btVector3 p(0.0, 0.05 + along * std::cos(theta), 0.0754 + along * std::sin(theta));
  s.world->addBody(loadUrdfString(post, "post", ".", test::options()), btTransform(btQuaternion::getIdentity(), p),
                   BodyOptions{"post", true, false});
}

// F3 told to close fully (2.2 rad) onto the post for `cycles` 2 ms control cycles. A nonzero
// `outer_load_nm` (N m, about F3's outer joint, positive closing) loads the outer link in every
// 1 ms physics step until the TorqueSwitch breaks away.
void closeF3OnThePost(HandScene& s, int cycles, double outer_load_nm = 0.0) {
  addPost(s);
  s.fingers->setTarget(2, 2.2);
  const int outer = s.rig.fingers[2].outer_link;
  for (int c = 0; c < cycles; ++c) {
    s.fingers->update(0.002);
    for (int k = 0; k < 2; ++k) {
      if (outer_load_nm != 0.0 && !s.fingers->brokenAway(2)) s.rig.multibody->addJointTorque(outer, outer_load_nm);
      s.world->step();
    }
  }
}

TEST(Fingers, ABlockedFingerReportsStuck) {
  FingerControlParams p;
  p.breakaway_torque_nm = 1e9;  // no TorqueSwitch: the whole finger stops at the post
  HandScene s = handScene(p);
  closeF3OnThePost(s, 750);
  EXPECT_TRUE(s.fingers->stuck(2));
  EXPECT_FALSE(s.fingers->reached(2));
  EXPECT_LT(s.fingers->innerPosition(2), 1.7);
}

TEST(Fingers, TorqueSwitchBreaksAwayAtTheThresholdAndTheMotorsRemainingTravelClosesTheOuterLink) {
  HandScene s = handScene();
  addPost(s);
  s.fingers->setTarget(2, 2.2);
  double torque_before = 0.0, q_inner_at_break = -1.0, qo_at_break = 0.0;
  for (int c = 0; c < 1000; ++c) {
    // The torque the controller sees in this cycle (from the last physics step).
    if (q_inner_at_break < 0) torque_before = std::max(torque_before, std::fabs(s.fingers->innerTorque(2)));
    s.fingers->update(0.002);
    if (q_inner_at_break < 0 && s.fingers->brokenAway(2)) {
      q_inner_at_break = s.fingers->innerPosition(2);
      qo_at_break = s.fingers->outerPosition(2);
    }
    s.world->step(2);
  }
  ASSERT_GT(q_inner_at_break, 0.0) << "the TorqueSwitch never broke away";
  EXPECT_GE(torque_before, 0.6 * 0.99) << "broke away below the threshold";
  EXPECT_NEAR(s.fingers->innerPosition(2), q_inner_at_break, 0.03) << "the inner link should hold";
  // The motor's travel left at the breakaway (2.2 rad in inner-joint units, less the inner angle
  // there) closes the outer link at its own 375:1 gearing, a third of the inner link's rate.
  const double outer_expected = qo_at_break + (2.2 - q_inner_at_break) / 3.0;
  EXPECT_GT(outer_expected, qo_at_break + 0.15) << "the post should stop the inner link well before its target";
  EXPECT_NEAR(s.fingers->outerPosition(2), outer_expected, 0.01) << "the outer link should take the motor's remaining travel";
  EXPECT_TRUE(s.fingers->reached(2)) << "the motor reached its target through the outer link";
  // Opening re-engages the coupling.
  s.fingers->setTarget(2, 0.6);
  for (int c = 0; c < 1000; ++c) {
    s.fingers->update(0.002);
    s.world->step(2);
  }
  EXPECT_FALSE(s.fingers->brokenAway(2));
  EXPECT_NEAR(s.fingers->innerPosition(2), 0.6, 0.03);
  EXPECT_NEAR(s.fingers->outerPosition(2), 0.6 / 3.0, 0.02);
}

// `cycles` 2 ms control cycles with a torque (N m, positive closing) on one joint in every 1 ms
// physics step.
void runWithJointLoad(HandScene& s, int link, double load_nm, int cycles) {
  for (int c = 0; c < cycles; ++c) {
    s.fingers->update(0.002);
    for (int k = 0; k < 2; ++k) {
      s.rig.multibody->addJointTorque(link, load_nm);
      s.world->step();
    }
  }
}

// A load that pushed a broken-away outer link open past the coupling line (the drive yields at
// its torque ceiling) must not be undone by closing that link when the finger is told to open:
// closing it back onto the line swept released objects across the table. The inner link opens
// down to the outer link instead, and the coupling re-engages there.
// F3 broken away at the post, then its outer link pushed open past the coupling line by a load
// (3 N m, twice its drive's ceiling); returns the outer angle (rad) the load left.
double breakAwayAndPushTheOuterLinkOpen(HandScene& s) {
  closeF3OnThePost(s, 1000);
  EXPECT_TRUE(s.fingers->brokenAway(2));
  runWithJointLoad(s, s.rig.fingers[2].outer_link, -3.0, 250);
  const double pushed_open = s.fingers->outerPosition(2);
  EXPECT_LT(pushed_open, s.fingers->innerPosition(2) / 3.0 - 0.1) << "the load should push the outer link past the coupling line";
  return pushed_open;
}

// The most closed outer angle (rad) while F3 goes to `target_rad` for 2 s.
double mostClosedOuterWhileMovingTo(HandScene& s, double target_rad) {
  s.fingers->setTarget(2, target_rad);
  double most_closed = s.fingers->outerPosition(2);
  for (int c = 0; c < 1000; ++c) {
    s.fingers->update(0.002);
    s.world->step(2);
    most_closed = std::max(most_closed, s.fingers->outerPosition(2));
  }
  return most_closed;
}

TEST(Fingers, OpeningNeverClosesAnOuterLinkALoadPushedOpen) {
  HandScene s = handScene();
  const double pushed_open = breakAwayAndPushTheOuterLinkOpen(s);
  EXPECT_LT(mostClosedOuterWhileMovingTo(s, 0.0), pushed_open + 0.01) << "the outer link closed while the finger opened";
  EXPECT_FALSE(s.fingers->brokenAway(2)) << "the coupling should re-engage";
  EXPECT_NEAR(s.fingers->innerPosition(2), 0.0, 0.03);
  EXPECT_NEAR(s.fingers->outerPosition(2), 0.0, 0.02);
}

// Opened only part-way (the target above where the coupling line meets the pushed-open outer
// link), the inner link stops at its target and the finger stays broken away there.
TEST(Fingers, OpeningPartWayStopsTheInnerLinkAtItsTarget) {
  HandScene s = handScene();
  const double pushed_open = breakAwayAndPushTheOuterLinkOpen(s);
  const double target = std::max(1.0, 3.0 * pushed_open + 0.2);
  ASSERT_LT(target, s.fingers->innerPosition(2) - 0.1) << "the target should open the inner link";
  EXPECT_LT(mostClosedOuterWhileMovingTo(s, target), pushed_open + 0.01) << "the outer link closed while the finger opened";
  EXPECT_NEAR(s.fingers->innerPosition(2), target, 0.03);
  EXPECT_TRUE(s.fingers->reached(2));
  EXPECT_TRUE(s.fingers->brokenAway(2)) << "the outer link never met the coupling line";
}

// The real BH8-280's fingers are driven through worm gears, which a load cannot turn
// (FingerControlParams::worm_hold_torque_nm). F3 held at 1.0 rad with a 0.3 N m ceiling under an
// opening load (N m) on its inner joint for 1 s: the angle it is left at.
double heldUnderAnOpeningLoad(HandScene& s, double load_nm) {
  s.fingers->setTarget(2, 1.0);
  runWithJointLoad(s, s.rig.fingers[2].inner_link, 0.0, 500);
  EXPECT_TRUE(s.fingers->reached(2));
  s.fingers->setTorqueLimit(2, 0.3);
  runWithJointLoad(s, s.rig.fingers[2].inner_link, -load_nm, 500);
  return s.fingers->innerPosition(2);
}

TEST(Fingers, ABackdrivableDriveYieldsToALoadAboveItsCeiling) {
  HandScene s = handScene();  // worm_hold_torque_nm 0: the default
  EXPECT_LT(heldUnderAnOpeningLoad(s, 0.45), 0.8) << "0.45 N m against a 0.3 N m ceiling should open the finger";
}

TEST(Fingers, AWormDriveHoldsALoadAboveItsCeilingAndStillMovesWhereItIsDriven) {
  FingerControlParams p;
  p.worm_hold_torque_nm = 5.0;
  HandScene s = handScene(p);
  EXPECT_NEAR(heldUnderAnOpeningLoad(s, 0.45), 1.0, 0.01) << "the worm gear should hold the finger";
  // Driven open, it opens (the load helps; the worm stops only motion against the motor).
  const int inner = s.rig.fingers[2].inner_link;
  s.fingers->setTarget(2, 0.5);
  runWithJointLoad(s, inner, -0.45, 500);
  EXPECT_NEAR(s.fingers->innerPosition(2), 0.5, 0.03);
  // Driven closed again against the load with a ceiling above it (and below the TorqueSwitch's
  // 0.6 N m breakaway), it closes.
  s.fingers->setTorqueLimit(2, 0.58);
  s.fingers->setTarget(2, 1.2);
  runWithJointLoad(s, inner, -0.45, 500);
  EXPECT_NEAR(s.fingers->innerPosition(2), 1.2, 0.03);
  EXPECT_FALSE(s.fingers->brokenAway(2));
}

TEST(Fingers, AWormDriveYieldsAboveItsHoldTorque) {
  FingerControlParams p;
  p.worm_hold_torque_nm = 0.5;
  HandScene s = handScene(p);
  EXPECT_LT(heldUnderAnOpeningLoad(s, 1.2), 0.8) << "1.2 N m against 0.3 N m of motor and 0.5 N m of worm";
}

// After a TorqueSwitch breakaway the motor drives the outer link, so the worm holds that one: an
// opening load on it above the drive's 1.5 N m ceiling does not push it open, and the strain
// gauge on it reads the load the worm holds. Returns {outer angle moved (rad), gauge torque (N m)}.
std::pair<double, double> wormHeldOuterLink(double load_nm) {
  FingerControlParams p;
  p.worm_hold_torque_nm = 5.0;
  HandScene s = handScene(p);
  StrainGauges gauges(s.rig, StrainGaugeParams{}, 11);
  closeF3OnThePost(s, 1000);
  EXPECT_TRUE(s.fingers->brokenAway(2));
  const double before = s.fingers->outerPosition(2);
  runWithJointLoad(s, s.rig.fingers[2].outer_link, -load_nm, 250);
  return {s.fingers->outerPosition(2) - before, gauges.trueDistalTorque(2)};
}

TEST(Fingers, AWormDriveHoldsABrokenAwayOuterLinkAndItsGaugeReadsTheLoad) {
  const auto [moved_at_2, gauge_at_2] = wormHeldOuterLink(2.0);
  EXPECT_NEAR(moved_at_2, 0.0, 0.01) << "the worm gear should hold the outer link";
  EXPECT_NEAR(gauge_at_2, 2.0, 0.05) << "the gauge reads the motor's 1.5 N m and what the worm holds";
  const auto [moved_at_3, gauge_at_3] = wormHeldOuterLink(3.0);
  EXPECT_NEAR(moved_at_3, 0.0, 0.01) << "twice the ceiling";
  EXPECT_GT(gauge_at_3, 2.0);
}

TEST(StrainGauges, AFreeFingerMovingInAirNeverCrossesTheThreshold) {
  HandScene s = handScene();  // hand upright, fingers swinging between 0.2 and 1.0 rad
  StrainGauges gauges(s.rig, StrainGaugeParams{}, 11);
  gauges.read(0.002);
  gauges.recordReference();
  int crossings = 0;
  for (int c = 0; c < 5000; ++c) {  // 10 s
    const double phase = std::fmod(c * 0.002, 4.0);
    const double target = phase < 2.0 ? 1.0 : 0.2;
    s.fingers->setTargets({target, target, target});
    s.fingers->update(0.002);
    s.world->step(2);
    gauges.read(0.002);
    for (int f = 0; f < 3; ++f) crossings += gauges.contact(f) ? 1 : 0;
  }
  EXPECT_EQ(crossings, 0);
}

// After a TorqueSwitch breakaway the coupling carries nothing (its impulse ceiling is 0 and Bullet
// builds no row for it), so a broken-away finger whose outer link touches nothing reads no load.
// Until 2026-12-17 the gauge summed the coupling's last impulse from before the breakaway and read
// about +0.38 N m (780 counts) in the air for the rest of a lift (traced on a hammer trial).
TEST(StrainGauges, ABrokenAwayFingerWhoseOuterLinkTouchesNothingReadsNoLoad) {
  HandScene s = handScene();
  StrainGauges gauges(s.rig, StrainGaugeParams{}, 11);
  gauges.read(0.002);
  gauges.recordReference();
  const int no_load = gauges.counts()[2];
  // F3 closes onto the post (it stops the inner link 45 mm out) with a load on its outer link
  // until the breakaway (0.3 N m against the closing, as a tip dragged along a table), so that
  // the coupling carries that load in its last step; then the outer link curls on, free.
  closeF3OnThePost(s, 1000, -0.3);
  ASSERT_TRUE(s.fingers->brokenAway(2));
  ASSERT_TRUE(s.fingers->reached(2)) << "the outer link should have taken the motor's travel";
  gauges.read(0.002);
  EXPECT_NEAR(gauges.counts()[2], no_load, 40) << "a free outer link after the breakaway";
  EXPECT_FALSE(gauges.contact(2));
}

// ------------------------------------------------------------------------- landing geometry

TEST(LandingControl, PointAndAxisMatchAnIndependentComputation) {
  RandomStream rng(21);
  const btVector3 n(0, 0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    std::array<btVector3, 3> tips;
    for (auto& t : tips) t = btVector3(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), 0.15 + rng.uniform(-0.03, 0.03));
    for (int mask = 0; mask < 8; ++mask) {
      const std::array<bool, 3> c{(mask & 1) != 0, (mask & 2) != 0, (mask & 4) != 0};
      const LandingControl lc = landingControl(tips, c, n);
      const int touching = c[0] + c[1] + c[2];
      if (touching == 0 || touching == 3) {
        EXPECT_FALSE(lc.rotate);
        EXPECT_EQ(lc.landed, touching == 3);
        continue;
      }
      ASSERT_TRUE(lc.rotate);
      EXPECT_NEAR(lc.axis.length(), 1.0, 1e-12);
      std::vector<int> on, off;
      for (int f = 0; f < 3; ++f) (c[static_cast<std::size_t>(f)] ? on : off).push_back(f);
      if (touching == 1) {
        // Through the touching tip, parallel to the line through the other two.
        EXPECT_LT((lc.point - tips[static_cast<std::size_t>(on[0])]).length(), 1e-12);
        const btVector3 line = (tips[static_cast<std::size_t>(off[1])] - tips[static_cast<std::size_t>(off[0])]).normalized();
        EXPECT_LT(lc.axis.cross(line).length(), 1e-9);
      } else {
        const btVector3 mid = 0.5 * (tips[static_cast<std::size_t>(on[0])] + tips[static_cast<std::size_t>(on[1])]);
        EXPECT_LT((lc.point - mid).length(), 1e-12);
        const btVector3 line = (tips[static_cast<std::size_t>(on[1])] - tips[static_cast<std::size_t>(on[0])]).normalized();
        EXPECT_LT(lc.axis.cross(line).length(), 1e-9);
        // Both touching tips lie on the axis: rotating about it leaves them in place.
        for (int f : on) EXPECT_LT(lc.axis.cross(tips[static_cast<std::size_t>(f)] - lc.point).length(), 1e-9);
      }
      // A positive rotation brings every free fingertip toward the surface (along n).
      for (int f : off) EXPECT_GT(lc.axis.cross(tips[static_cast<std::size_t>(f)] - lc.point).dot(n), 0.0);
    }
  }
}

TEST(LandingControl, TwistAboutAControlPointIsTheSameRigidMotion) {
  RandomStream rng(8);
  for (int trial = 0; trial < 100; ++trial) {
    const Twist at_cp{btVector3(rng.normal(), rng.normal(), rng.normal()), btVector3(rng.normal(), rng.normal(), rng.normal())};
    const btVector3 cp(rng.normal(), rng.normal(), rng.normal()), origin(rng.normal(), rng.normal(), rng.normal());
    const Twist hand = twistAboutPoint(at_cp, cp, origin);
    const btVector3 x(rng.normal(), rng.normal(), rng.normal());
    const btVector3 v_from_cp = at_cp.linear + at_cp.angular.cross(x - cp);
    const btVector3 v_from_hand = hand.linear + hand.angular.cross(x - origin);
    EXPECT_LT((v_from_cp - v_from_hand).length(), 1e-12);
  }
}

}  // namespace
}  // namespace grasplab

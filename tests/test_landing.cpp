// compliant_landing in Bullet: tilted launches, two pre-shapes, a finger launched over the object.
#include <gtest/gtest.h>

#include <cmath>

#include "grasplab/ground_truth.hpp"
#include "grasplab/hand_kinematics.hpp"
#include "grasplab/landing_geometry.hpp"
#include "grasplab/scene.hpp"
#include "grasplab/random.hpp"
#include "scene_support.hpp"

namespace grasplab {
namespace {

struct LandingResult {
  PrimitiveOutcome outcome;
  int lowest_at_launch = -1;  // 1..3
  double peak_force_n = 0.0;
};

LandingResult land(const HandPreshape& preshape, const btQuaternion& tilt) {
  test::TableScene scene;
  scene.session->setPreshape(preshape);
  LandingResult r;
  std::string why;
  EXPECT_TRUE(scene.launch(btVector3(0.56, 0.0, 0.0), 0.0, tilt, 0.03, &why)) << why;
  // Let the arm settle at the launch pose.
  for (int i = 0; i < 100; ++i) scene.session->advance();
  // The lowest fingertip at launch (ground truth).
  double lowest = 1e9;
  const btTransform palm = scene.session->truePalmPose();
  const auto tips = fingertipsInPalm(scene.session->rig());
  for (int f = 0; f < 3; ++f) {
    const double z = (palm * tips[static_cast<std::size_t>(f)]).z();
    if (z < lowest) lowest = z, r.lowest_at_launch = f + 1;
  }
  auto landing = test::makePrimitive("compliant_landing");
  r.outcome = runPrimitive(*scene.session, *landing, 15.0, [&](const grasplab_sensor_frame&, const PrimitiveStep&) {
    r.peak_force_n = std::max(r.peak_force_n, scene.peakFingerForce());
  });
  return r;
}

double metric(const PrimitiveOutcome& o, const std::string& name) { return test::findMetric(o.metrics, name).value_or(-1.0); }

const HandPreshape kCup{0.0, {1.0, 1.0, 1.0}};  // fingertips 12 cm apart, tips leaning in

TEST(CompliantLanding, FromFiftyTiltedLaunchesAllFingersTouchLowestFirst) {
  RandomStream rng(2012);
  int cases = 0;
  for (int k = 0; k < 50; ++k) {
    const double heading = rng.uniform(0.0, 2.0 * M_PI);
    const double angle = rng.uniform(2.0, 10.0) * M_PI / 180.0;  // clear tilts: the lowest finger is well defined
    const btQuaternion tilt(btVector3(std::cos(heading), std::sin(heading), 0.0), angle);
    const LandingResult r = land(kCup, tilt);
    ++cases;
    EXPECT_EQ(r.outcome.outcome, "succeeded") << "case " << k << " (" << angle * 180 / M_PI << " deg): " << r.outcome.reason;
    EXPECT_EQ(static_cast<int>(metric(r.outcome, "touch_order_1")), r.lowest_at_launch) << "case " << k;
    EXPECT_LT(r.peak_force_n, 15.0) << "case " << k;
  }
  EXPECT_EQ(cases, 50);
}

TEST(CompliantLanding, FromTwoPreshapes) {
  const btQuaternion tilt(btVector3(1, 1, 0).normalized(), 6.0 * M_PI / 180.0);
  for (const HandPreshape& p : {kCup, HandPreshape{M_PI / 2, {1.0, 1.0, 1.0}}}) {  // cup and T
    const LandingResult r = land(p, tilt);
    EXPECT_EQ(r.outcome.outcome, "succeeded") << "spread " << p.spread_rad << ": " << r.outcome.reason;
    EXPECT_LT(r.peak_force_n, 15.0);
    EXPECT_GT(metric(r.outcome, "landing_duration_s"), 0.0);
  }
}

// The direction rule alone, on the cup's fingertips (palm frame: the pair at x = -+25 mm on the
// palm's -y side, the thumb at +y; the grasp axis is x; the surface normal the palm's -z).
TEST(CompliantLanding, TheRelaunchMovesAwayFromAnEndAndTowardTheObjectsBody) {
  const std::array<Eigen::Vector3d, 3> tips{Eigen::Vector3d(-0.025, -0.063, 0.17), Eigen::Vector3d(0.025, -0.063, 0.17),
                                            Eigen::Vector3d(0.0, 0.063, 0.17)};
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), normal = -Eigen::Vector3d::UnitZ();
  auto shift = [&](bool f1, bool f2, bool f3) { return landing::relaunchShift(tips, {f1, f2, f3}, x, normal); };
  EXPECT_TRUE(shift(false, true, false).isApprox(-x)) << "finger 2 on an end: away from it along the axis";
  EXPECT_TRUE(shift(true, false, false).isApprox(x)) << "finger 1 on an end";
  EXPECT_TRUE(shift(false, false, true).isApprox(Eigen::Vector3d::UnitY())) << "the thumb on the body: toward the thumb";
  EXPECT_TRUE(shift(true, true, false).isApprox(-Eigen::Vector3d::UnitY())) << "the pair on the body: toward the pair";
  EXPECT_TRUE(shift(false, true, true).isApprox(-x)) << "finger 2 and the thumb: finger 1 beside finger 2 says an end";
  EXPECT_TRUE(shift(false, false, false).isZero()) << "nothing high";
  EXPECT_TRUE(shift(true, true, true).isZero()) << "everything high: no way to tell";
  // Tilted 30 deg about the axis, the moves stay in the surface plane.
  const Eigen::Vector3d tilted = Eigen::AngleAxisd(0.5, x) * normal;
  const Eigen::Vector3d s = landing::relaunchShift(tips, {false, false, true}, x, tilted);
  EXPECT_NEAR(s.dot(tilted), 0.0, 1e-12);
  EXPECT_NEAR(s.norm(), 1.0, 1e-12);
}

// A launch off the grasp site by (along, across) m in the grasp frame, landed with high_touch_m;
// the ground-truth contacts at the end.
struct OffsetLanding {
  PrimitiveOutcome outcome;
  GroundTruthContacts contacts;
  double object_moved_m = 0.0;  // how far the object's origin moved along the table
};

OffsetLanding landOffset(const std::string& object, double along_m, double across_m, double high_touch_m) {
  test::TableScene scene({}, object);
  scene.session->setPreshape(kCup);
  const btTransform site = graspFrame(*scene.object);
  const btVector3 axis = site.getBasis().getColumn(0), across = site.getBasis().getColumn(1);
  std::string why;
  EXPECT_TRUE(scene.launch(site.getOrigin() + along_m * axis + across_m * across, std::atan2(axis.y(), axis.x()), btQuaternion::getIdentity(),
                           0.05, &why))
      << why;
  for (int i = 0; i < 100; ++i) scene.session->advance();
  auto landing = test::makePrimitive("compliant_landing", {{"high_touch_m", ParameterValue::of(high_touch_m)}});
  OffsetLanding r;
  const btVector3 before = scene.object->rootPose().getOrigin();
  r.outcome = runPrimitive(*scene.session, *landing, 15.0);
  r.contacts = measureContactForces(scene.world->bullet(), scene.session->rig(), &scene.object->multibody());
  r.object_moved_m = (scene.object->rootPose().getOrigin() - before).norm();
  return r;
}

// Finger 2 (of the pair beside each other along the grasp axis) comes down first, on the hammer's
// head (a launch 2 cm toward it and 1.5 cm across, as in Table I's hammer trial 25): the hand
// lands again further from the head, along the axis. The thumb comes down first,
// on the Maglite's barrel: the hand lands again further toward the thumb, across the axis. Without
// the option the hammer's head stays under finger 2 and the thumb pushes the Maglite aside.
TEST(CompliantLanding, AFingerThatLandsOnTheObjectIsLandedAgainBesideIt) {
  struct Case {
    const char* object;
    double along_m, across_m;
    int first_finger;      // 1..3: comes down on the object first
    bool stays_on_object;  // without the option it is still pressing on the object at the end
  };
  // At this launch yaw the pair is on the grasp frame's +y side, the thumb on its -y side.
  for (const Case& k : {Case{"hammer", 0.02, -0.015, 2, true}, Case{"maglite", 0.0, 0.045, 3, false}}) {
    for (const double high_touch_m : {0.02, 0.0}) {
      SCOPED_TRACE(std::string(k.object) + (high_touch_m > 0.0 ? ", high_touch_m 0.02" : ", off"));
      const OffsetLanding r = landOffset(k.object, k.along_m, k.across_m, high_touch_m);
      ASSERT_EQ(r.outcome.outcome, "succeeded") << r.outcome.reason;
      const auto& c = r.contacts;
      if (high_touch_m > 0.0) {
        EXPECT_GE(metric(r.outcome, "relaunches"), 1.0);
        EXPECT_LT(r.object_moved_m, 0.003) << "the landings pushed the object";
        for (int f = 0; f < 3; ++f) {
          EXPECT_LT(c.finger_object_force_n[static_cast<std::size_t>(f)], kTouchingForceN) << "finger " << f + 1 << " on the object";
          EXPECT_GT(c.finger_normal_force_n[static_cast<std::size_t>(f)], kTouchingForceN) << "finger " << f + 1 << " not on the table";
        }
      } else {
        EXPECT_EQ(metric(r.outcome, "relaunches"), 0.0);
        EXPECT_GT(metric(r.outcome, "highest_touch_m"), 0.03) << "a first touch on the object, its tip centre over 3 cm up";
        EXPECT_EQ(metric(r.outcome, "touch_order_1"), k.first_finger);
        if (k.stays_on_object) {
          EXPECT_GT(c.finger_object_force_n[static_cast<std::size_t>(k.first_finger - 1)], kTouchingForceN)
              << "finger " << k.first_finger << " should press on the object";
        } else {
          EXPECT_GT(r.object_moved_m, 0.005) << "the thumb should push the Maglite aside";
        }
      }
    }
  }
}

}  // namespace
}  // namespace grasplab

// compliant_landing in Bullet: tilted launches, two pre-shapes, a finger launched over the object.
#include <gtest/gtest.h>

#include <cmath>

#include "grasplab/ground_truth.hpp"
#include "grasplab/hand_kinematics.hpp"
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

double metric(const PrimitiveOutcome& o, const std::string& name) {
  for (const auto& [n, v] : o.metrics)
    if (n == name) return v;
  return -1.0;
}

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

// A launch 2 cm off along the hammer's handle toward its head and 1.5 cm across (a perception
// error, as in Table I's hammer trial 25), 5 cm up: finger 2's tip comes down on the head, its
// centre 4 cm above the table. The landing sees that touch high above the
// perceived table, backs off, moves along the surface toward finger 1 and lands again, and ends
// with all three fingertips on the table and none on the hammer (ground truth). With the check
// off (high_touch_m = 0) it ends, as Algorithm 1 alone does, with finger 2 pressing on the head.
TEST(CompliantLanding, AFingerThatLandsOnTheObjectIsLandedAgainBesideIt) {
  for (const double high_touch_m : {0.02, 0.0}) {
    test::TableScene scene({}, "hammer");
    scene.session->setPreshape(kCup);
    const btTransform site = graspFrame(*scene.object);
    const btVector3 axis = site.getBasis().getColumn(0), across = site.getBasis().getColumn(1);
    std::string why;
    ASSERT_TRUE(scene.launch(site.getOrigin() + 0.02 * axis - 0.015 * across, std::atan2(axis.y(), axis.x()), btQuaternion::getIdentity(), 0.05, &why)) << why;
    for (int i = 0; i < 100; ++i) scene.session->advance();
    auto landing = test::makePrimitive("compliant_landing", {{"high_touch_m", ParameterValue::of(high_touch_m)}});
    const PrimitiveOutcome out = runPrimitive(*scene.session, *landing, 15.0);
    ASSERT_EQ(out.outcome, "succeeded") << out.reason;
    const GroundTruthContacts c = measureContactForces(scene.world->bullet(), scene.session->rig(), &scene.object->multibody());
    if (high_touch_m > 0.0) {
      EXPECT_GE(metric(out, "relaunches"), 1.0);
      for (int f = 0; f < 3; ++f) {
        EXPECT_LT(c.finger_object_force_n[static_cast<std::size_t>(f)], kTouchingForceN) << "finger " << f + 1 << " on the hammer";
        EXPECT_GT(c.finger_normal_force_n[static_cast<std::size_t>(f)], kTouchingForceN) << "finger " << f + 1 << " not on the table";
      }
    } else {
      EXPECT_EQ(metric(out, "relaunches"), 0.0);
      EXPECT_GT(metric(out, "highest_touch_m"), 0.03) << "finger 2's first touch is on the head, its tip centre over 3 cm up";
      EXPECT_GT(c.finger_object_force_n[1], kTouchingForceN) << "finger 2 should press on the head";
    }
  }
}

}  // namespace
}  // namespace grasplab

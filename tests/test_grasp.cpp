// Landing -> grasp -> lift with exact pose knowledge, in Bullet. GraspLab does not yet lift every
// object in assets/objects (see README, "Where GraspLab falls short"): the shovel, lying along
// the arm, reaches into the robot's base (refused), and lying across the table it is landed on
// and grasped but its lift stalls. This suite asserts what works, so that a regression shows.
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <gtest/gtest.h>

#include "scene_support.hpp"

namespace grasplab {
namespace {

struct PipelineResult {
  std::string landing, grasp, lift;
  double rise_m = 0.0;        // object COM rise, ground truth
  double peak_force_n = 0.0;  // fingertip normal force during the grasp, ground truth
  double palm_force_n = 0.0;  // the object's normal force on the palm after the lift, ground truth
  btVector3 com_in_palm{0, 0, 0};  // object centre of mass in the palm frame after the lift, m
  std::vector<std::pair<std::string, double>> grasp_metrics;  // the grasp primitive's
  // Largest object-table normal force in the lift's last 0.5 s, ground truth: a long object whose
  // centre of mass rose while its far end still rests on the table pivoted, it was not lifted (the
  // trial judge's check, trial.cpp).
  double table_force_n = 0.0;
};

// `launch_offset_m`, `launch_turn_rad`: the launch centred this far along the grasp site's x from
// it and turned this much more about the vertical (a perception error).
PipelineResult pickUp(const std::string& object, const std::map<std::string, ParameterValue>& grasp_parameters,
                      double object_yaw = 0.0, double launch_offset_m = 0.0, double launch_turn_rad = 0.0) {
  test::TableScene scene({}, object, object_yaw);
  scene.session->setPreshape(HandPreshape{0.0, {1.0, 1.0, 1.0}});  // the cup, for every object
  // Centre over the object's grasp site (or its COM), palm x along the site's x.
  const btTransform site = graspFrame(*scene.object);
  const btVector3 ax = site.getBasis().getColumn(0);
  std::string why;
  EXPECT_TRUE(scene.launch(site.getOrigin() + ax * launch_offset_m, std::atan2(ax.y(), ax.x()) + launch_turn_rad, btQuaternion::getIdentity(), 0.03, &why)) << why;
  for (int i = 0; i < 100; ++i) scene.session->advance();
  const double z0 = scene.object->multibody().getBasePos().z();
  PipelineResult r;
  auto landing = test::makePrimitive("compliant_landing");
  r.landing = runPrimitive(*scene.session, *landing, 15.0).outcome;
  if (r.landing != "succeeded") return r;
  auto grasp = test::makePrimitive("compliant_grasp", grasp_parameters);
  const PrimitiveOutcome grasped = runPrimitive(*scene.session, *grasp, 15.0, [&](const grasplab_sensor_frame&, const PrimitiveStep&) {
    r.peak_force_n = std::max(r.peak_force_n, scene.peakFingerForce());
  });
  r.grasp = grasped.outcome;
  r.grasp_metrics = grasped.metrics;
  if (r.grasp != "succeeded") return r;
  auto lift = test::makePrimitive("lift_transport");
  std::vector<double> table_force_n;
  r.lift = runPrimitive(*scene.session, *lift, 20.0, [&](const grasplab_sensor_frame&, const PrimitiveStep&) {
             table_force_n.push_back(contactForceBetween(scene.world->bullet(), scene.object->multibody(), scene.table->multibody()));
           }).outcome;
  const std::size_t last_half_second = 250;  // control cycles at 500 Hz
  for (std::size_t i = table_force_n.size() > last_half_second ? table_force_n.size() - last_half_second : 0; i < table_force_n.size(); ++i)
    r.table_force_n = std::max(r.table_force_n, table_force_n[i]);
  r.rise_m = scene.object->multibody().getBasePos().z() - z0;
  r.palm_force_n = measureContactForces(scene.world->bullet(), scene.session->rig()).palm_normal_force_n;
  r.com_in_palm = scene.session->truePalmPose().inverse() * scene.object->multibody().getBasePos();
  return r;
}

double metric(const PipelineResult& r, const std::string& name) {
  const std::optional<double> value = test::findMetric(r.grasp_metrics, name);
  if (!value) ADD_FAILURE() << "no grasp metric " << name;
  return value.value_or(-1.0);
}

class PinchAndLift : public ::testing::TestWithParam<const char*> {};

TEST_P(PinchAndLift, TheObjectRisesWithTheHand) {
  const PipelineResult r = pickUp(GetParam(), {{"mode", ParameterValue::of(std::string("pinch"))}});
  EXPECT_EQ(r.landing, "succeeded");
  EXPECT_EQ(r.grasp, "succeeded");
  EXPECT_EQ(r.lift, "succeeded");
  EXPECT_GE(r.rise_m, 0.10) << GetParam() << " rose " << r.rise_m << " m";
  EXPECT_LT(r.table_force_n, kTouchingForceN) << GetParam() << " still rested on the table (" << r.table_force_n << " N): it pivoted, not lifted";
}

INSTANTIATE_TEST_SUITE_P(ObjectsGraspedToday, PinchAndLift, ::testing::Values("pen", "marker", "maglite", "cellphone", "screwdriver", "hammer", "pipe"),
                         [](const ::testing::TestParamInfo<const char*>& info) { return std::string(info.param); });

TEST(Shovel, LyingAlongTheArmItWouldBeInsideTheRobotsBase) {
  // The 1 m shovel placed along x under the palm-down pose reaches into the WAM's base: a trial
  // refuses that placement (plan_failed) instead of letting the solver throw the two apart.
  test::TableScene along({}, "shovel", 0.0);
  bool hits_base = false;
  for (const ContactPoint& c : along.world->penetrations(along.object->index(), 1e-3))
    hits_base |= c.body_b == along.robot->index() && along.robot->model().links[static_cast<std::size_t>(c.link_b)].name == "wam_base";
  EXPECT_TRUE(hits_base);
  test::TableScene across({}, "shovel", M_PI / 2);
  EXPECT_TRUE(across.world->penetrations(across.object->index(), 1e-3).empty());
}

TEST(Shovel, LyingAcrossTheTableItsHandleIsEnvelopedAndTheShovelLifted) {
  // The 1.65 kg shovel, held by an envelop on its handle (the mode for the larger objects, as for
  // the pipe); the arm lifts its load since the held-load compensation (arm_control.hpp). A
  // pinch lands and closes on the handle but the shovel slips out at about 5 cm (measured
  // 2026-12-16; README).
  const PipelineResult r = pickUp("shovel", {{"mode", ParameterValue::of(std::string("envelop"))}}, M_PI / 2);
  EXPECT_EQ(r.landing, "succeeded");
  EXPECT_EQ(r.grasp, "succeeded");
  EXPECT_EQ(r.lift, "succeeded");
  EXPECT_GE(r.rise_m, 0.10) << "the shovel rose " << r.rise_m << " m";
  EXPECT_LT(r.table_force_n, kTouchingForceN) << "the shovel still rested on the table (" << r.table_force_n << " N): it pivoted, not lifted";
}

// compliant_grasp's regrasp (regrasp_attempts, one by default since 1.10.0). The screwdriver launched 15 mm
// toward its 6 mm shaft from its centre of mass and turned by 0.15 rad, as a perception error
// puts it: finger 1 of the cup's pair (at palm x -25 mm) closes on nothing and the pinch ends on
// finger 2 and the thumb (Table I: none of 14 trials that ended so succeeded). With a regrasp the
// hand opens, moves 12.5 mm along palm +x (the mean x of the fingertips that found the object, 0
// and +25 mm, less that of all three, 0), lands again and pinches with all three.
TEST(Regrasp, AFingerThatFindsNothingGraspsAgainTowardTheFingersThatFoundTheObject) {
  const double toward_shaft_m = 0.015, turn_rad = 0.15;
  const PipelineResult once = pickUp("screwdriver", {{"regrasp_attempts", ParameterValue::of(0.0)}}, 0.0, toward_shaft_m, turn_rad);
  ASSERT_EQ(once.grasp, "succeeded");
  ASSERT_EQ(metric(once, "fingers_on_object"), 2.0) << "the placement should leave a finger beside the object";
  EXPECT_LT(metric(once, "contact_time_f1_s"), 0.0) << "finger 1 found nothing";
  const PipelineResult again = pickUp("screwdriver", {{"regrasp_attempts", ParameterValue::of(1.0)}}, 0.0, toward_shaft_m, turn_rad);
  ASSERT_EQ(again.grasp, "succeeded");
  EXPECT_EQ(metric(again, "regrasps"), 1.0);
  EXPECT_NEAR(metric(again, "regrasp_shift_m"), 0.0125, 0.001) << "along palm +x, away from finger 1";
  EXPECT_EQ(metric(again, "fingers_on_object"), 3.0);
  EXPECT_EQ(again.lift, "succeeded");
  EXPECT_GE(again.rise_m, 0.10) << "rose " << again.rise_m << " m";
  EXPECT_LT(again.table_force_n, kTouchingForceN) << "still rested on the table (" << again.table_force_n << " N)";
  // With every finger on the object there is nothing to regrasp: the option changes nothing.
  const PipelineResult centred = pickUp("screwdriver", {{"regrasp_attempts", ParameterValue::of(0.0)}}, 0.0, 0.0);
  const PipelineResult centred_option = pickUp("screwdriver", {{"regrasp_attempts", ParameterValue::of(1.0)}}, 0.0, 0.0);
  EXPECT_EQ(metric(centred_option, "regrasps"), 0.0);
  EXPECT_EQ(centred_option.rise_m, centred.rise_m) << "bit for bit the grasp without the option";
}

TEST(Launch, APalmPoseThatPutsTheFingersIntoTheTableIsRefused) {
  test::TableScene scene({}, "maglite");
  scene.session->setPreshape(HandPreshape{0.0, {1.0, 1.0, 1.0}});
  const btVector3 com = scene.object->multibody().getBasePos();
  std::string why;
  EXPECT_FALSE(scene.launch(btVector3(com.x() + 0.15, com.y(), 0.0), 0.0, btQuaternion::getIdentity(), -0.02, &why));
  EXPECT_NE(why.find("inside 'table'"), std::string::npos) << why;
  EXPECT_TRUE(scene.launch(btVector3(com.x(), com.y(), 0.0), 0.0, btQuaternion::getIdentity(), 0.03, &why)) << why;
}

TEST(EnvelopAndLift, ThePipeIsEnclosedByTheFingersAndLifted) {
  // Paper Fig. 12: the pipe is enveloped. GraspLab's fingers close around it and lift it; they do
  // not yet draw it against the palm (README). The envelop method closes with 0.5 N m before the
  // envelop phase, below the TorqueSwitch's 0.6 N m, so that no finger breaks away on the table.
  const PipelineResult r = pickUp("pipe", {{"mode", ParameterValue::of(std::string("envelop"))},
                                           {"grasp_torque_nm", ParameterValue::of(0.5)}});
  EXPECT_EQ(r.grasp, "succeeded");
  EXPECT_EQ(r.lift, "succeeded");
  EXPECT_GE(r.rise_m, 0.10) << "the pipe rose " << r.rise_m << " m";
  EXPECT_LT(r.table_force_n, kTouchingForceN) << "the pipe still rested on the table (" << r.table_force_n << " N): it pivoted, not lifted";
  // Not yet against the palm (README): printed so that the gap is on record.
  std::printf("pipe after the lift: %.2f N on the palm, axis %.1f mm out along the palm normal\n", r.palm_force_n,
              r.com_in_palm.z() * 1e3);
}

// The release after landing, pinch and a 10 cm lift and 8 cm carry, for objects lifted at exact
// pose, at several yaws (rad) on the table: within the 1 cm the issue asks for in every placement
// since compliant_release 1.3.0 (the grip eases over 0.5 s instead of 1 s). Measured 2026-12-24
// (session 33, the fingers' inner links as exact capsules): Maglite 4.7 / 5.6 / 6.2 mm at yaw 0 /
// +0.4 / -0.4, screwdriver 9.7 / 4.4 / 3.6 mm, cellphone 0.8 mm, pen 0.1 mm, the releases taking
// 7.4-16.4 s. Session 32 (compliant_release 1.6.0, the pads' friction anchors, the landing's 10 N,
// the three-part links): Maglite 4.4 / 8.4 / 7.1, screwdriver 0.6 / 0.9 / 6.8, cellphone 0.9, pen
// 1.2 mm; with 1.5.0's hold (2/s) the screwdriver at +0.4 was 28.6 mm
// (plugins/compliant_release/README.md, 1.6.0). Earlier figures in docs/measurement-history.md.
struct ReleaseCase {
  const char* object;
  double yaw_rad;
};
constexpr double kReleaseToleranceM = 0.01;  // the 1 cm
class CompliantRelease : public ::testing::TestWithParam<ReleaseCase> {};

TEST_P(CompliantRelease, PutsTheObjectBackWithin1cmLyingAsItLayWithoutOverload) {
  const ReleaseCase c = GetParam();
  test::TableScene scene({}, c.object, c.yaw_rad);
  scene.session->setPreshape(HandPreshape{0.0, {1.0, 1.0, 1.0}});
  const btVector3 com = scene.object->multibody().getBasePos();
  ASSERT_TRUE(scene.launch(btVector3(com.x(), com.y(), 0.0), 0.0, btQuaternion::getIdentity(), 0.03));
  for (int i = 0; i < 100; ++i) scene.session->advance();
  // "Upright where it was upright": the elevation of the object's long axis (x) is kept.
  const btVector3 axis0 = scene.object->rootPose().getBasis() * btVector3(1, 0, 0);
  ASSERT_EQ(runPrimitive(*scene.session, *test::makePrimitive("compliant_landing"), 15.0).outcome, "succeeded");
  ASSERT_EQ(runPrimitive(*scene.session, *test::makePrimitive("compliant_grasp"), 15.0).outcome, "succeeded");
  auto lift = test::makePrimitive("lift_transport", {{"lift_height_m", ParameterValue::of(0.10)},
                                                     {"transport_y_m", ParameterValue::of(0.08)}});
  ASSERT_EQ(runPrimitive(*scene.session, *lift, 20.0).outcome, "succeeded");
  const btVector3 carried = scene.object->multibody().getBasePos();
  ASSERT_GT(carried.z() - com.z(), 0.08) << "the object should be in the hand";
  const PrimitiveOutcome release = runPrimitive(*scene.session, *test::makePrimitive("compliant_release"), 30.0);
  EXPECT_EQ(release.outcome, "succeeded") << release.reason;
  // Let it settle, then compare with where it was carried (horizontal) and how it lay.
  for (int i = 0; i < 250; ++i) scene.session->advance();
  const btVector3 placed = scene.object->multibody().getBasePos();
  const double moved = btVector3(placed.x() - carried.x(), placed.y() - carried.y(), 0).length();
  RecordProperty("placement_error_mm", std::to_string(moved * 1e3));
  std::printf("%s yaw %.2f: placement error %.1f mm, release %.1f s\n", c.object, c.yaw_rad, moved * 1e3, release.duration_s);
  EXPECT_LT(moved, kReleaseToleranceM) << "put down " << moved * 1e3 << " mm from where it was carried";
  EXPECT_NEAR(placed.z(), com.z(), 0.005) << "resting on the table again";
  const btVector3 axis1 = scene.object->rootPose().getBasis() * btVector3(1, 0, 0);
  const double elevation0 = std::asin(std::clamp(std::fabs(axis0.z()), 0.0, 1.0));
  const double elevation1 = std::asin(std::clamp(std::fabs(axis1.z()), 0.0, 1.0));
  EXPECT_LT(std::fabs(elevation1 - elevation0), 5.0 * M_PI / 180.0) << "lying as it lay";
  for (int f = 0; f < 3; ++f) EXPECT_EQ(scene.session->strainGauges().overloadEvents()[static_cast<std::size_t>(f)], 0) << "finger " << f + 1;
}

INSTANTIATE_TEST_SUITE_P(Objects, CompliantRelease,
                         ::testing::Values(ReleaseCase{"maglite", 0.0}, ReleaseCase{"maglite", 0.4}, ReleaseCase{"maglite", -0.4},
                                           ReleaseCase{"screwdriver", 0.0}, ReleaseCase{"screwdriver", 0.4},
                                           ReleaseCase{"screwdriver", -0.4}, ReleaseCase{"cellphone", 0.0}, ReleaseCase{"pen", 0.0}),
                         [](const ::testing::TestParamInfo<ReleaseCase>& i) {
                           return std::string(i.param.object) + (i.param.yaw_rad == 0.0 ? "_yaw0" : i.param.yaw_rad > 0 ? "_yaw_plus" : "_yaw_minus");
                         });

}  // namespace
}  // namespace grasplab

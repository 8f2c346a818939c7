// The geometric grasp planner: it finds force-closure grasps of the shipped objects resting on a
// table, never returns one that comes within the margin of the table or intersects the object,
// and fails with a reason when the object is perceived inside the table.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "grasplab/grasp_planner.hpp"
#include "grasplab/scene.hpp"
#include "test_support.hpp"

namespace grasplab {
namespace {

const btVector3 kTablePoint(0.75, 0.0, 0.10);
const btVector3 kUp(0, 0, 1);

btTransform restingAt(const RobotModel& object, double x, double y, double yaw) {
  return restingPose(object, 0, btTransform(btQuaternion(kUp, yaw), kTablePoint + btVector3(x, y, 0)));
}

HandConfiguration configurationOf(const PlannedGrasp& g) {
  HandConfiguration q;
  q.spread_rad = g.spread_rad;
  q.inner_rad = g.inner_rad;
  q.outer_rad = g.outer_rad;
  return q;
}

class PlannerOnObject : public ::testing::TestWithParam<const char*> {};

TEST_P(PlannerOnObject, FindsAForceClosureGraspClearOfTheTable) {
  auto robot = test::load("robots/wam7_bh280.urdf");
  auto object = test::load(std::string("objects/") + GetParam() + ".urdf");
  GeometricGraspPlanner planner(*robot, *object);
  GraspPlannerParams params;
  const btTransform pose = restingAt(*object, -0.19, 0.0, 0.3);
  const auto t0 = std::chrono::steady_clock::now();
  const GraspPlanResult r = planner.plan(pose, kTablePoint, kUp, params);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: found %d quality %.4f contacts %zu clearance %.4f m; %d candidates, %d near table, %d hit object, %d low quality; %.2f s\n",
              GetParam(), r.found, r.best.quality, r.best.contacts.size(), r.best.table_clearance_m, r.candidates, r.near_table,
              r.hits_object, r.low_quality, seconds);
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_GT(r.best.quality, params.min_quality);
  EXPECT_GE(r.best.contacts.size(), 2u);
  // Never a candidate that intersects (or comes within the margin of) the table or the object.
  const HandConfiguration q = configurationOf(r.best);
  EXPECT_GE(planner.tableClearance(r.best.palm_world, q, kTablePoint, kUp), params.table_margin_m - 1e-9);
  EXPECT_GE(r.best.table_clearance_m, params.table_margin_m - 1e-9);
  EXPECT_GT(planner.objectDistance(r.best.palm_world, q, pose), -1e-4);
  // Contacts lie on the object surface, above the table by at least the margin's order.
  for (const GraspContact& c : r.best.contacts) {
    EXPECT_NEAR(c.normal.norm(), 1.0, 1e-9);
    EXPECT_GT(c.point.z(), kTablePoint.z());
  }
  // Deterministic: the same inputs give the same plan.
  const GraspPlanResult again = planner.plan(pose, kTablePoint, kUp, params);
  EXPECT_EQ(again.best.quality, r.best.quality);
  EXPECT_EQ(again.best.palm_world.getOrigin(), r.best.palm_world.getOrigin());
  // Ranking by lift capacity picks a grasp that lifts at least as much per newton of squeeze as
  // the largest-epsilon grasp; ranking by epsilon picks at least as large an epsilon.
  GraspPlannerParams by_epsilon = params;
  by_epsilon.rank_by_lift = false;
  const GraspPlanResult e = planner.plan(pose, kTablePoint, kUp, by_epsilon);
  ASSERT_TRUE(e.found);
  std::printf("%s: lift ranking: lift %.3f epsilon %.4f; epsilon ranking: lift %.3f epsilon %.4f\n", GetParam(), r.best.lift_capacity,
              r.best.quality, e.best.lift_capacity, e.best.quality);
  EXPECT_GT(r.best.lift_capacity, 0.0);
  EXPECT_GE(r.best.lift_capacity, e.best.lift_capacity - 0.005);  // capacities are ranked in steps of 0.01
  EXPECT_GE(e.best.quality, r.best.quality);
}

INSTANTIATE_TEST_SUITE_P(Objects, PlannerOnObject, ::testing::Values("maglite", "hammer", "screwdriver"));

// The pose-error robustness pass (GraspPlannerParams::robust_candidates): with one candidate it
// returns the nominal plan, scored; with zero perturbation every perturbed closing is the nominal
// one, so the score is the nominal lift capacity; with 40 candidates it trades nominal lift for a
// better score under perturbation and the plan still passes every check.
TEST(Planner, RobustRankingScoresThePlanUnderPoseError) {
  auto robot = test::load("robots/wam7_bh280.urdf");
  auto object = test::load("objects/screwdriver.urdf");
  GeometricGraspPlanner planner(*robot, *object);
  const btTransform pose = restingAt(*object, -0.19, 0.0, 0.3);
  GraspPlannerParams nominal;  // 6000 samples: with 2000 or 4000 the nominal best is also the robust best here
  nominal.robust_candidates = 0;
  const GraspPlanResult r0 = planner.plan(pose, kTablePoint, kUp, nominal);
  ASSERT_TRUE(r0.found) << r0.reason;
  EXPECT_EQ(r0.best.robust_score, 0.0);

  GraspPlannerParams one = nominal;
  one.robust_candidates = 1;
  const GraspPlanResult r1 = planner.plan(pose, kTablePoint, kUp, one);
  ASSERT_TRUE(r1.found);
  EXPECT_EQ(r1.best.palm_world.getOrigin(), r0.best.palm_world.getOrigin());
  EXPECT_EQ(r1.best.lift_capacity, r0.best.lift_capacity);
  EXPECT_GT(r1.best.robust_score, 0.0);

  GraspPlannerParams unperturbed = nominal;
  unperturbed.robust_candidates = 40;
  unperturbed.robust_offset_m = 0.0;
  unperturbed.robust_yaw_rad = 0.0;
  const GraspPlanResult ru = planner.plan(pose, kTablePoint, kUp, unperturbed);
  ASSERT_TRUE(ru.found);
  EXPECT_EQ(ru.best.palm_world.getOrigin(), r0.best.palm_world.getOrigin());
  EXPECT_NEAR(ru.best.robust_score, r0.best.lift_capacity, 1e-9);

  GraspPlannerParams robust = nominal;
  robust.robust_candidates = 40;
  const GraspPlanResult rk = planner.plan(pose, kTablePoint, kUp, robust);
  ASSERT_TRUE(rk.found);
  std::printf("screwdriver: nominal plan lift %.3f, robust score %.3f; robust plan lift %.3f, robust score %.3f\n",
              r1.best.lift_capacity, r1.best.robust_score, rk.best.lift_capacity, rk.best.robust_score);
  // Here the pass changes the plan (2026-12-18: nominal best lift 0.278, robust 0.191; the plan
  // chosen lifts 0.267 nominally, 0.201 under the perturbations).
  EXPECT_GT(rk.best.robust_score, r1.best.robust_score + 0.005);
  EXPECT_LE(rk.best.lift_capacity, r0.best.lift_capacity);
  EXPECT_GT(rk.best.quality, robust.min_quality);
  EXPECT_GE(rk.best.table_clearance_m, robust.table_margin_m - 1e-9);
  EXPECT_GT(planner.objectDistance(rk.best.palm_world, configurationOf(rk.best), pose), -1e-4);
}

// Objects thinner than about 1 cm lying flat: every force-closure grasp needs a finger within the
// margin of the table, which a collision-avoiding planner refuses (the paper's Fig. 3 argument).
TEST(Planner, ThinObjectsOnTheTableHaveNoGraspClearOfIt) {
  auto robot = test::load("robots/wam7_bh280.urdf");
  for (const char* name : {"pen", "cellphone"}) {
    auto object = test::load(std::string("objects/") + name + ".urdf");
    GeometricGraspPlanner planner(*robot, *object);
    const GraspPlanResult r = planner.plan(restingAt(*object, -0.19, 0.0, 0.3), kTablePoint, kUp, GraspPlannerParams{});
    EXPECT_FALSE(r.found) << name;
    EXPECT_NE(r.reason.find("no valid grasp"), std::string::npos) << r.reason;
  }
}

TEST(Planner, NeverReturnsAGraspThatEntersTheTableMargin) {
  auto robot = test::load("robots/wam7_bh280.urdf");
  auto object = test::load("objects/maglite.urdf");
  GeometricGraspPlanner planner(*robot, *object);
  GraspPlannerParams params;
  params.samples = 150;
  for (double margin : {0.0, 0.005, 0.01}) {
    params.table_margin_m = margin;
    for (double yaw : {-0.5, 0.0, 0.9}) {
      const btTransform pose = restingAt(*object, -0.15, 0.05, yaw);
      const GraspPlanResult r = planner.plan(pose, kTablePoint, kUp, params);
      if (!r.found) continue;
      EXPECT_GE(planner.tableClearance(r.best.palm_world, configurationOf(r.best), kTablePoint, kUp), margin - 1e-9)
          << "margin " << margin << " yaw " << yaw;
    }
  }
}

TEST(Planner, ObjectPerceivedBelowTheTableTopFails) {
  auto robot = test::load("robots/wam7_bh280.urdf");
  auto object = test::load("objects/maglite.urdf");
  GeometricGraspPlanner planner(*robot, *object);
  GraspPlannerParams params;
  params.samples = 100;
  btTransform sunk = restingAt(*object, -0.19, 0.0, 0.0);
  sunk.setOrigin(sunk.getOrigin() - btVector3(0, 0, 0.01));  // 1 cm into the table
  const GraspPlanResult r = planner.plan(sunk, kTablePoint, kUp, params);
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.reason.find("inside the table"), std::string::npos) << r.reason;
  // Entirely below the table top: nothing can reach it without crossing the table either.
  params.max_object_penetration_m = 1.0;
  sunk.setOrigin(sunk.getOrigin() - btVector3(0, 0, 0.06));
  const GraspPlanResult deep = planner.plan(sunk, kTablePoint, kUp, params);
  EXPECT_FALSE(deep.found);
  EXPECT_EQ(deep.near_table + deep.hits_object + deep.low_quality, deep.candidates);
}

TEST(Planner, ObjectTopIsTheHighestPointAboveThePlane) {
  // The launch clearance (launch.clearance_m) rises over this height. The Maglite lies on its
  // barrel and 56 mm head, tilted 2.5 deg, so that the head's far rim is its top: 56 mm and
  // 1.7 mm more (the 40 mm head's tilt; its axis 28 mm up). Turned about the normal it stays;
  // lifted 2 cm it rises with it.
  auto robot = test::load("robots/wam7_bh280.urdf");
  auto object = test::load("objects/maglite.urdf");
  GeometricGraspPlanner planner(*robot, *object);
  const btTransform rest = restingAt(*object, -0.19, 0.0, 0.0);
  EXPECT_NEAR(planner.objectTop(rest, kTablePoint, kUp), 0.0577, 5e-4);
  EXPECT_NEAR(planner.objectTop(restingAt(*object, -0.19, 0.0, 1.1), kTablePoint, kUp), 0.0577, 5e-4);
  btTransform up2cm = rest;
  up2cm.setOrigin(up2cm.getOrigin() + btVector3(0, 0, 0.02));
  EXPECT_NEAR(planner.objectTop(up2cm, kTablePoint, kUp), 0.0777, 5e-4);
}

TEST(Planner, ClearanceAndDistanceQueriesAgreeWithGeometry) {
  auto robot = test::load("robots/wam7_bh280.urdf");
  auto object = test::load("objects/maglite.urdf");
  GeometricGraspPlanner planner(*robot, *object);
  HandConfiguration open;  // fingers straight out along the palm normal
  // Palm down 0.30 m above the table: the clearance is the palm-to-fingertip length's complement.
  const btTransform palm(btQuaternion(btVector3(1, 0, 0), M_PI), kTablePoint + btVector3(0, 0, 0.30));
  const double c = planner.tableClearance(palm, open, kTablePoint, kUp);
  EXPECT_GT(c, 0.10);
  EXPECT_LT(c, 0.30);
  // Lowering the hand by h lowers the clearance by h exactly (a plane).
  const btTransform lower(palm.getBasis(), palm.getOrigin() - btVector3(0, 0, 0.05));
  EXPECT_NEAR(planner.tableClearance(lower, open, kTablePoint, kUp), c - 0.05, 1e-9);
  // Far from the object the distance is large; moving it into the hand makes it non-positive.
  const btTransform far = restingAt(*object, 0.0, 1.0, 0.0);
  EXPECT_GT(planner.objectDistance(palm, open, far), 0.5);
  const btTransform inside(btQuaternion::getIdentity(), palm.getOrigin() + btVector3(0, 0, -0.01));
  EXPECT_LE(planner.objectDistance(palm, open, inside), 0.0);
}

}  // namespace
}  // namespace grasplab

#include "grasplab/experiment_toml.hpp"
#include "grasplab/trial.hpp"
#include "scene_support.hpp"

namespace grasplab {
namespace {

// The planner's kinematic hand agrees with the simulated one (fingertips in the palm frame).
TEST(Planner, HandKinematicsMatchTheSimulatedHand) {
  test::TableScene scene;
  auto robot = test::load("robots/wam7_bh280.urdf");
  auto object = test::load("objects/maglite.urdf");
  GeometricGraspPlanner planner(*robot, *object);
  for (double spread : {0.0, 0.5}) {
    for (double inner : {0.0, 0.8, 1.5}) {
      HandConfiguration q;
      q.spread_rad = spread;
      for (int f = 0; f < 3; ++f) {
        q.inner_rad[static_cast<std::size_t>(f)] = inner;
        q.outer_rad[static_cast<std::size_t>(f)] = inner / 3.0;
        scene.robot->resetJointPosition("bh_finger" + std::to_string(f + 1) + "_inner_joint", inner);
        scene.robot->resetJointPosition("bh_finger" + std::to_string(f + 1) + "_outer_joint", inner / 3.0);
      }
      scene.robot->resetJointPosition("bh_finger1_spread_joint", spread);
      scene.robot->resetJointPosition("bh_finger2_spread_joint", spread);
      scene.world->step();
      const auto sim = fingertipsInPalm(scene.session->rig());
      const auto planned = planner.fingertipsInPalm(q);
      for (std::size_t f = 0; f < 3; ++f)
        EXPECT_LT((sim[f] - planned[f]).length(), 1e-3)
            << "spread " << spread << " inner " << inner << " finger " << f + 1 << ": sim (" << sim[f].x() << ", " << sim[f].y() << ", "
            << sim[f].z() << ") planner (" << planned[f].x() << ", " << planned[f].y() << ", " << planned[f].z() << ")";
    }
  }
}

}  // namespace
}  // namespace grasplab

namespace grasplab {
namespace {

// The geometric_grasp plugin declares the planner's parameters with GraspPlannerParams' defaults.
TEST(GeometricGraspPlugin, DeclaresThePlannerDefaults) {
  const PluginDescription& d = test::builtPlugin("geometric_grasp")->description();
  const GraspPlannerParams p;
  const std::map<std::string, double> expected{
      {"samples", p.samples},
      {"table_margin_m", p.table_margin_m},
      {"friction", p.friction},
      {"min_quality", p.min_quality},
      {"max_tilt_rad", p.max_tilt_rad},
      {"max_roll_rad", p.max_roll_rad},
      {"max_spread_rad", p.max_spread_rad},
      {"axial_range_m", p.axial_range_m},
      {"standoff_max_m", p.standoff_max_m},
      {"open_inner_min_rad", p.open_inner_min_rad},
      {"open_inner_max_rad", p.open_inner_max_rad},
      {"approach_distance_m", p.approach_distance_m},
      {"approach_clearance_m", p.approach_clearance_m},
      {"robust_candidates", p.robust_candidates},
      {"robust_offset_m", p.robust_offset_m},
      {"robust_yaw_rad", p.robust_yaw_rad}};
  for (const auto& [name, value] : expected) {
    bool found = false;
    for (const PluginParameter& q : d.parameters)
      if (q.name == name) {
        found = true;
        EXPECT_DOUBLE_EQ(q.default_value, value) << name;
      }
    EXPECT_TRUE(found) << "geometric_grasp does not declare " << name;
  }
  bool ranking = false;
  for (const PluginParameter& q : d.parameters)
    if (q.name == "ranking") {
      ranking = true;
      EXPECT_EQ(q.default_value == 0.0, p.rank_by_lift) << "ranking: choice 0 is lift";
    }
  EXPECT_TRUE(ranking) << "geometric_grasp does not declare ranking";
  EXPECT_NE(d.sensor_channels & GRASPLAB_SENSE_GRASP_PLANNER, 0u);
}

ExperimentSpec baselineStudy(const std::string& object, const std::string& perception) {
  const std::string text = R"(
[study]
name = "baseline_smoke"
seed = 2012
trials_per_condition = 4
[objects.)" + object + R"(]
asset = "objects/)" + object + R"(.urdf"
center_m = [-0.19, 0.0]
half_size_m = [0.05, 0.10]
yaw_deg = [-60, 60]
[preshapes.cup]
spread_rad = 0.0
inner_rad = [1.0, 1.0, 1.0]
[perception.level]
)" + perception + R"(
[methods.geometric]
steps = [
  { plugin = "geometric_grasp", role = "grasp", time_budget_s = 40 },
  { plugin = "lift_transport", role = "lift", time_budget_s = 20, parameters = { lift_height_m = 0.15 } },
]
)";
  ExperimentSpec spec = parseExperiment(text, "baseline_smoke.toml");
  spec.asset_directory = GRASPLAB_TEST_ASSETS;
  return spec;
}

// At zero error the baseline plans every trial and closes its fingers on the object; returns in
// how many of four seeded trials the object was lifted clear of the table (lift only, no
// release); in the studies see README, "Compliant versus geometric".
int baselineLifts(const std::string& object) {
  const PluginRegistry registry({GRASPLAB_BUILT_PLUGIN_DIR});
  const CompiledStudy study = compileStudy(baselineStudy(object, ""), registry);
  EXPECT_EQ(study.planners.size(), 1u);
  const std::vector<Condition> conditions = expandConditions(study);
  EXPECT_EQ(conditions.size(), 1u);
  int successes = 0;
  for (int t = 0; t < conditions[0].trials; ++t) {
    const TrialRecord r = runTrial(study, conditions[0], t);
    double found = -1, quality = -1, on_object = -1;
    for (const auto& [k, v] : r.metrics) {
      if (k == "geometric_grasp.plan_found") found = v;
      if (k == "geometric_grasp.plan_quality") quality = v;
      if (k == "geometric_grasp.fingers_on_object") on_object = v;
    }
    std::printf("%s trial %d: %s (%s) plan quality %.4f, fingers on object %g, rise %.3f m\n", object.c_str(), t, r.outcome.c_str(),
                r.reason.c_str(), quality, on_object, r.object_rise_m);
    EXPECT_NE(r.outcome, "plan_failed") << r.reason;
    EXPECT_EQ(found, 1.0);
    EXPECT_GT(quality, 0.0);
    EXPECT_GE(on_object, 2.0) << "the fingers did not close on the object";
    successes += r.outcome == "success" ? 1 : 0;
  }
  return successes;
}

TEST(GeometricBaseline, PlansEveryTrialAndLiftsTheMagliteAtZeroError) {
  const int lifts = baselineLifts("maglite");
  RecordProperty("successes_of_4", lifts);
  EXPECT_GE(lifts, 2) << "the baseline lifted the Maglite in fewer than 2 of the 4 seeded zero-error trials";
}

// The hammer: since the planner searches every roll and spread (geometric_grasp 1.4.0) its plan
// holds the head's handle-side face with one finger, the handle with another and the head's face
// end with the thumb, and the hammer leaves the table whole. With the old ranges (roll within 0.5
// rad of the handle, spread up to 0.6 rad) it pivoted about the grip with the handle's end on the
// table in every trial (plugins/geometric_grasp/README.md).
TEST(GeometricBaseline, PlansEveryTrialAndLiftsTheHammerAtZeroError) {
  const int lifts = baselineLifts("hammer");
  RecordProperty("successes_of_4", lifts);
  EXPECT_GE(lifts, 2) << "the baseline lifted the hammer in fewer than 2 of the 4 seeded zero-error trials";
}

// Perceived 1 cm inside the table (a table-height error): the plan fails, the trial is plan_failed.
TEST(GeometricBaseline, ObjectPerceivedInsideTheTableIsPlanFailed) {
  const PluginRegistry registry({GRASPLAB_BUILT_PLUGIN_DIR});
  const CompiledStudy study =
      compileStudy(baselineStudy("maglite", "table_height = { kind = \"ring\", min_m = 0.01, max_m = 0.01 }"), registry);
  const Condition c = expandConditions(study).front();
  int failed = 0;
  for (int t = 0; t < c.trials; ++t) {
    const TrialRecord r = runTrial(study, c, t);
    double dh = 0;
    for (const auto& [k, v] : r.samples)
      if (k == "error_table_height_m") dh = v;
    // A table perceived 1 cm high puts the resting object 1 cm inside it.
    if (dh > 0) {
      EXPECT_EQ(r.outcome, "plan_failed") << r.reason;
      EXPECT_NE(r.reason.find("inside the table"), std::string::npos) << r.reason;
      ++failed;
    }
  }
  EXPECT_GE(failed, 1) << "no trial drew a table perceived above the true one";
}

}  // namespace
}  // namespace grasplab

namespace grasplab {
namespace {

// Why the envelop does not draw the pipe against the palm (issue 4; plugins/compliant_grasp/README.md,
// "The envelop and the pipe"): the hand's geometry. The pinch stops the fingers on the pipe with
// their inner joints at 1.34-1.37 rad (traced in EnvelopAndLift); the envelop's torque then breaks
// every TorqueSwitch away, and a broken-away inner link holds until the finger opens to its stop.
// With the inner links there, even the outer links curled to their limit hold the 30 mm pipe
// with its axis more than 5 cm out along the palm normal; against the palm the fingers first
// reach it with their inner joints past 2.2 rad, coupled.
TEST(HandGeometry, InnerLinksWhereThePipePinchStopsThemCannotHoldItAgainstThePalm) {
  auto robot = test::load("robots/wam7_bh280.urdf");
  auto object = test::load("objects/pipe.urdf");
  GeometricGraspPlanner planner(*robot, *object);
  const btTransform palm = btTransform::getIdentity();
  // The pipe centred under the palm, its axis along palm x (between fingers 1 and 2 and the thumb)
  // at `d` m out along the palm normal.
  const auto pipeAt = [](double d) { return btTransform(btQuaternion::getIdentity(), btVector3(0, 0, d)); };
  const double radius = 0.015;
  ASSERT_GT(planner.objectDistance(palm, HandConfiguration{}, pipeAt(radius + 0.001)), 0.0);
  ASSERT_LE(planner.objectDistance(palm, HandConfiguration{}, pipeAt(radius - 0.001)), 0.0);

  // Inner links at 1.35 rad, outer links at their 0.838 rad limit: the pipe moved out from the
  // palm first meets the fingertips (resting on them, it is held there) at the floor.
  HandConfiguration curled;
  curled.inner_rad = {1.35, 1.35, 1.35};
  curled.outer_rad = {0.8377, 0.8377, 0.8377};
  double floor_m = 0.0;
  for (double d = radius + 0.001; d < 0.15; d += 0.0005) {
    if (planner.objectDistance(palm, curled, pipeAt(d)) <= 0.0) {
      floor_m = d;
      break;
    }
  }
  EXPECT_GT(floor_m, 0.05) << "held by the curled outer links, the pipe's axis is " << floor_m * 1e3 << " mm from the palm";
  std::printf("inner links at 1.35 rad, outer links curled to their limit: pipe axis %.1f mm from the palm\n", floor_m * 1e3);

  // Coupled closing around the pipe against the palm: the first inner angle at which a finger comes
  // nearer to it than the palm's 1 mm.
  double touch_rad = 0.0;
  for (double inner = 1.35; inner <= 2.44; inner += 0.01) {
    const HandConfiguration q = planner.coupledConfiguration(0.0, {inner, inner, inner});
    if (planner.objectDistance(palm, q, pipeAt(radius + 0.001)) < 0.001 - 1e-6) {
      touch_rad = inner;
      break;
    }
  }
  EXPECT_GT(touch_rad, 2.2) << "the fingers reach the pipe against the palm at inner " << touch_rad << " rad";
  EXPECT_LT(touch_rad, 2.4434) << "within the inner joint's range";
  std::printf("coupled fingers first touch the pipe against the palm at inner %.2f rad\n", touch_rad);
}

}  // namespace
}  // namespace grasplab

// Experiment descriptors and the study runner: every field parsed, errors located by line and
// column, conditions crossed, seeds independent of the method and of the thread count.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <set>

#include "grasplab/experiment_toml.hpp"
#include "grasplab/scene.hpp"
#include "grasplab/study.hpp"
#include "test_support.hpp"

namespace grasplab {
namespace {

const char* kFull = R"toml(
[study]
name = "every_field"
seed = 77
trials_per_condition = 5
grant_ground_truth = true
assets = "."

[physics]
time_step_s = 0.0005
gravity_mps2 = [0, 0, -9.8]
solver_iterations = 80
solver_residual_threshold = 1e-8
solver_relaxation = 1.2
joint_erp = 0.3
contact_erp = 0.1
friction_erp = 0.25
soft_contact_friction_anchors = false
capsule_colliders = "fused"
linear_slop_m = 2e-5
warmstarting_factor = 0.2
collision_margin_m = 0.002
max_hull_vertices = 300
convex_multipoint_iterations = 4
convex_multipoint_min_points = 2
soft_contact_multipoint_iterations = 0
linear_damping = 0.01
angular_damping = 0.02
max_joint_velocity_radps = 50
allow_sleeping = true
joint_limit_max_torque_nm = 5e4
mimic_max_torque_nm = 50

[hand]
closing_speed_radps = 2.0
spread_speed_radps = 5.0
position_gain_per_s = 20
max_acceleration_radps2 = 50
reached_tolerance_rad = 0.03
stuck_time_s = 0.2
stuck_progress_rad = 0.005
breakaway_torque_nm = 0.65
hold_torque_nm = 4
worm_hold_torque_nm = 3
worm_slip_rad = 0.02
reengage_tolerance_rad = 0.02

[scene]
robot = "robots/wam7_bh280.urdf"
table = "scenes/table.urdf"
table_position_m = [0.7, 0.1, 0.12]
table_yaw_deg = 90
support_surface = 0
materials = "materials.toml"

[scene.rig]
arm_joints = ["wam_j1", "wam_j2", "wam_j3", "wam_j4", "wam_j5", "wam_j6", "wam_j7"]
hand_link = "bh_base"
control_frame = "bh_palm_surface"
wrist_ft_joint = "wrist_ft"
spread_joint = "bh_finger1_spread_joint"
spread_follower_joint = ""
inner_joints = ["bh_finger1_inner_joint", "bh_finger2_inner_joint", "bh_finger3_inner_joint"]
outer_joints = ["bh_finger1_outer_joint", "bh_finger2_outer_joint", "bh_finger3_outer_joint"]
tip_frames = ["bh_finger1_tip", "bh_finger2_tip", "tip_3"]

[launch]
hover_m = 0.05
tilt_deg = [2, 8]
settle_s = 0.3
clearance_m = 0.008
max_rise_m = 0.07
arm_start_rad = [0, 0.8, 0, 2.0, 0, 0.3, 0]

[objects.pen]
asset = "objects/pen.urdf"
natural_poses = [0]
center_m = [-0.2, 0.05]
half_size_m = [0.01, 0.02]
yaw_deg = [-30, 30]
trials = 7

[preshapes.cup]
spread_rad = 0.1
inner_rad = [1.0, 1.1, 1.2]

[perception.band]
object_position = { kind = "ring", min_m = 0.01, max_m = 0.02 }
object_yaw = { kind = "ring", min_deg = 5, max_deg = 10 }
object_tilt = { kind = "uniform", max_rad = 0.05 }
table_height = { kind = "gaussian", sigma_m = 0.003 }
encoder_bias = { kind = "gaussian", sigma_deg = 0.5 }

[methods.compliant]
steps = [
  { plugin = "compliant_landing", role = "landing", time_budget_s = 12, parameters = { strain_threshold_counts = 60, latch_contacts = false } },
  { plugin = "compliant_grasp", role = "grasp", parameters = { mode = "envelop" } },
]

[success]
lift_height_m = 0.12
hold_s = 1.5
transport_tolerance_m = 0.04
release_tolerance_m = 0.015
release_tilt_tolerance_deg = 8
finger_overload_fails = false

[factors]
object = ["pen"]
preshape = ["cup"]
perception = ["band"]
method = ["compliant"]
)toml";

constexpr double kDeg = M_PI / 180.0;

TEST(Descriptor, ParsesEveryField) {
  const ExperimentSpec s = parseExperiment(kFull, "full.toml");
  EXPECT_EQ(s.name, "every_field");
  EXPECT_EQ(s.seed, 77u);
  EXPECT_EQ(s.trials_per_condition, 5);
  EXPECT_TRUE(s.grant_ground_truth);
  EXPECT_EQ(s.asset_directory, ".");
  EXPECT_DOUBLE_EQ(s.physics.time_step_s, 0.0005);
  EXPECT_DOUBLE_EQ(s.physics.gravity_mps2[2], -9.8);
  EXPECT_EQ(s.physics.solver_iterations, 80);
  EXPECT_DOUBLE_EQ(s.physics.solver_residual_threshold, 1e-8);
  EXPECT_DOUBLE_EQ(s.physics.solver_relaxation, 1.2);
  EXPECT_DOUBLE_EQ(s.physics.joint_erp, 0.3);
  EXPECT_DOUBLE_EQ(s.physics.contact_erp, 0.1);
  EXPECT_DOUBLE_EQ(s.physics.friction_erp, 0.25);
  EXPECT_FALSE(s.physics.soft_contact_friction_anchors) << "the default is true: the descriptor's false must reach the settings";
  EXPECT_EQ(s.physics.capsule_colliders, PhysicsSettings::CapsuleColliders::Fused);
  EXPECT_DOUBLE_EQ(s.physics.linear_slop_m, 2e-5);
  EXPECT_DOUBLE_EQ(s.physics.warmstarting_factor, 0.2);
  EXPECT_DOUBLE_EQ(s.physics.collision_margin_m, 0.002);
  EXPECT_EQ(s.physics.max_hull_vertices, 300);
  EXPECT_EQ(s.physics.convex_multipoint_iterations, 4);
  EXPECT_EQ(s.physics.convex_multipoint_min_points, 2);
  EXPECT_EQ(s.physics.soft_contact_multipoint_iterations, 0);
  EXPECT_DOUBLE_EQ(s.physics.linear_damping, 0.01);
  EXPECT_DOUBLE_EQ(s.physics.angular_damping, 0.02);
  EXPECT_DOUBLE_EQ(s.physics.max_joint_velocity_radps, 50);
  EXPECT_TRUE(s.physics.allow_sleeping);
  EXPECT_DOUBLE_EQ(s.physics.joint_limit_max_torque_nm, 5e4);
  EXPECT_DOUBLE_EQ(s.physics.mimic_max_torque_nm, 50);
  EXPECT_DOUBLE_EQ(s.hand.closing_speed_radps, 2.0);
  EXPECT_DOUBLE_EQ(s.hand.spread_speed_radps, 5.0);
  EXPECT_DOUBLE_EQ(s.hand.position_gain_per_s, 20);
  EXPECT_DOUBLE_EQ(s.hand.max_acceleration_radps2, 50);
  EXPECT_DOUBLE_EQ(s.hand.reached_tolerance_rad, 0.03);
  EXPECT_DOUBLE_EQ(s.hand.stuck_time_s, 0.2);
  EXPECT_DOUBLE_EQ(s.hand.stuck_progress_rad, 0.005);
  EXPECT_DOUBLE_EQ(s.hand.breakaway_torque_nm, 0.65);
  EXPECT_DOUBLE_EQ(s.hand.hold_torque_nm, 4);
  EXPECT_DOUBLE_EQ(s.hand.worm_hold_torque_nm, 3);
  EXPECT_DOUBLE_EQ(s.hand.worm_slip_rad, 0.02);
  EXPECT_DOUBLE_EQ(s.hand.reengage_tolerance_rad, 0.02);
  EXPECT_EQ(s.scene.robot, "robots/wam7_bh280.urdf");
  EXPECT_EQ(s.scene.table, "scenes/table.urdf");
  EXPECT_DOUBLE_EQ(s.scene.table_position_m[1], 0.1);
  EXPECT_NEAR(s.scene.table_yaw_rad, M_PI / 2, 1e-12);
  EXPECT_EQ(s.scene.materials, "materials.toml");
  EXPECT_EQ(s.scene.rig.arm_joints.size(), 7u);
  EXPECT_EQ(s.scene.rig.spread_follower_joint, "");
  EXPECT_EQ(s.scene.rig.tip_frames[2], "tip_3");
  EXPECT_EQ(s.scene.rig.hand_link, "bh_base");
  EXPECT_DOUBLE_EQ(s.launch.hover_m, 0.05);
  EXPECT_NEAR(s.launch.tilt_rad[0], 2 * kDeg, 1e-12);
  EXPECT_NEAR(s.launch.tilt_rad[1], 8 * kDeg, 1e-12);
  EXPECT_DOUBLE_EQ(s.launch.settle_s, 0.3);
  EXPECT_DOUBLE_EQ(s.launch.clearance_m, 0.008);
  EXPECT_DOUBLE_EQ(s.launch.max_rise_m, 0.07);
  ASSERT_EQ(s.launch.arm_start_rad.size(), 7u);
  EXPECT_DOUBLE_EQ(s.launch.arm_start_rad[3], 2.0);
  ASSERT_EQ(s.objects.size(), 1u);
  const ObjectSpec& pen = s.objects[0];
  EXPECT_EQ(pen.name, "pen");
  EXPECT_EQ(pen.asset, "objects/pen.urdf");
  EXPECT_EQ(pen.natural_poses, std::vector<int>{0});
  EXPECT_DOUBLE_EQ(pen.placement.center_m[1], 0.05);
  EXPECT_DOUBLE_EQ(pen.placement.half_size_m[1], 0.02);
  EXPECT_NEAR(pen.placement.yaw_rad[0], -30 * kDeg, 1e-12);
  EXPECT_EQ(pen.trials, 7);
  EXPECT_EQ(pen.where.line, 75);
  ASSERT_EQ(s.preshapes.size(), 1u);
  EXPECT_DOUBLE_EQ(s.preshapes[0].spread_rad, 0.1);
  EXPECT_DOUBLE_EQ(s.preshapes[0].inner_rad[2], 1.2);
  ASSERT_EQ(s.perception.size(), 1u);
  const PerceptionErrorSpec& e = s.perception[0];
  EXPECT_EQ(e.object_position.kind, ErrorModel::Kind::ring);
  EXPECT_DOUBLE_EQ(e.object_position.min, 0.01);
  EXPECT_DOUBLE_EQ(e.object_position.max, 0.02);
  EXPECT_NEAR(e.object_yaw.max, 10 * kDeg, 1e-12);
  EXPECT_EQ(e.object_tilt.kind, ErrorModel::Kind::uniform);
  EXPECT_DOUBLE_EQ(e.object_tilt.max, 0.05);
  EXPECT_EQ(e.table_height.kind, ErrorModel::Kind::gaussian);
  EXPECT_DOUBLE_EQ(e.table_height.sigma, 0.003);
  EXPECT_NEAR(e.encoder_bias.sigma, 0.5 * kDeg, 1e-12);
  EXPECT_EQ(e.turn_about, PerceptionErrorSpec::TurnAbout::centre_of_mass);  // the default
  ASSERT_EQ(s.methods.size(), 1u);
  ASSERT_EQ(s.methods[0].steps.size(), 2u);
  const StepSpec& landing = s.methods[0].steps[0];
  EXPECT_EQ(landing.plugin, "compliant_landing");
  EXPECT_EQ(landing.role, "landing");
  EXPECT_DOUBLE_EQ(landing.time_budget_s, 12);
  EXPECT_DOUBLE_EQ(landing.parameters.at("strain_threshold_counts").number, 60);
  EXPECT_DOUBLE_EQ(landing.parameters.at("latch_contacts").number, 0.0);
  EXPECT_EQ(s.methods[0].steps[1].parameters.at("mode").text, "envelop");
  EXPECT_DOUBLE_EQ(s.success.lift_height_m, 0.12);
  EXPECT_DOUBLE_EQ(s.success.hold_s, 1.5);
  EXPECT_DOUBLE_EQ(s.success.transport_tolerance_m, 0.04);
  EXPECT_DOUBLE_EQ(s.success.release_tolerance_m, 0.015);
  EXPECT_NEAR(s.success.release_tilt_tolerance_rad, 8 * kDeg, 1e-12);
  EXPECT_FALSE(s.success.finger_overload_fails);
  EXPECT_EQ(s.factors.method, std::vector<std::string>{"compliant"});
  EXPECT_EQ(s.descriptor_text, kFull);
}

// The first diagnostic of parsing `text`.
Diagnostic firstProblem(const std::string& text) {
  try {
    parseExperiment(text, "case.toml");
  } catch (const InputError& e) {
    return e.diagnostics().front();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {};
}

TEST(Descriptor, EachKindOfErrorHasItsLineAndColumn) {
  struct Case {
    std::string text;
    int line, column;
    std::string contains;
  };
  const std::vector<Case> cases{
      {"[study]\nname = \"a\"\nseed = = 1\n", 3, 8, ""},                                        // syntax
      {"[study]\nname = \"a\"\n  sede = 1\n", 3, 3, "did you mean 'seed'"},                     // unknown key
      {"[study]\nname = \"a\"\ntrials_per_condition = 2.5\n", 3, 24, "must be an integer"},    // wrong type
      {"[study]\nname = \"a\"\n[launch]\nhover_m = 7\n", 4, 11, "must be in [0, 0.5]"},        // out of range
      {"[study]\nname = \"a\"\n[launch]\nhover_m = nan\n", 4, 11, "must be finite"},           // NaN
      {"[study]\nname = \"a\"\n[physics]\ngravity_mps2 = [0, 0]\n", 4, 16, "array of 3"},      // wrong shape
      {"[study]\nname = \"a\"\n[physics]\ncapsule_colliders = \"capsule\"\n", 4, 21, "\"parts\", \"fused_on_rigid_links\" or \"fused\""},  // not a choice
      {"[study]\nname = \"a\"\n[hand]\nclosing_speed_rads = 2\n", 4, 1, "did you mean 'closing_speed_radps'"},  // [hand]
      {"[study]\nname = \"a\"\n[perception.p]\nobject_yaw = { kind = \"ring\", min_deg = 9, max_deg = 5 }\n", 4, 14, "min must not exceed max"},
      {"[study]\nname = \"a\"\n[perception.p]\nturn_about = \"tail\"\n", 4, 14, "\"centre_of_mass\" or \"link_origin\""},  // not a choice
      {"[study]\nname = \"a\"\n[methods.m]\nsteps = [{ plugin = \"x\", role = \"lift\", budget = 3 }]\n", 4, 41, "steps[1].budget: unknown key"},
  };
  for (const Case& c : cases) {
    const Diagnostic d = firstProblem(c.text);
    EXPECT_EQ(d.where.file, "case.toml");
    EXPECT_EQ(d.where.line, c.line) << c.text << "\n-> " << d.format();
    EXPECT_EQ(d.where.column, c.column) << c.text << "\n-> " << d.format();
    EXPECT_NE(d.format().find(c.contains), std::string::npos) << d.format();
  }
}

TEST(Descriptor, EveryProblemIsReportedAtOnce) {
  try {
    parseExperiment("[study]\nnam = \"a\"\nseed = -1\n[launch]\nhover_m = \"high\"\n[sucess]\n", "many.toml");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.diagnostics().size(), 4u) << e.what();
  }
  // An unknown error kind is one problem, not one more for each key that kind would not take.
  try {
    parseExperiment("[study]\nname = \"a\"\n[perception.p]\nobject_yaw = { kind = \"rnig\", min_deg = 2, max_deg = 5 }\n", "kind.toml");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u) << e.what();
    EXPECT_NE(std::string(e.what()).find("did you mean 'ring'"), std::string::npos) << e.what();
  }
}

TEST(Descriptor, CompilingFindsAssetPluginAndFactorProblems) {
  ExperimentSpec spec = parseExperiment(R"toml(
[study]
name = "c"
[objects.pen]
asset = "objects/pen.urdf"
[objects.ghost]
asset = "objects/ghost.urdf"
[preshapes.cup]
[methods.m]
steps = [{ plugin = "compliant_landing", parameters = { strain_threshold_counts = 1e9, nonsense = 1 } }, { plugin = "no_such" }]
[factors]
method = ["m", "n"]
[scene]
robot = "robots/nope.urdf"
)toml",
                                        "compile.toml");
  spec.asset_directory = test::assetPath("");
  const PluginRegistry plugins({GRASPLAB_BUILT_PLUGIN_DIR});
  DiagnosticList problems;
  validateExperiment(spec, plugins, problems);
  std::string all;
  for (const Diagnostic& d : problems.items()) all += d.format() + "\n";
  EXPECT_NE(all.find("compile.toml:6:1: objects.ghost: asset 'objects/ghost.urdf' not found"), std::string::npos) << all;
  EXPECT_NE(all.find("strain_threshold_counts"), std::string::npos) << all;
  EXPECT_NE(all.find("nonsense"), std::string::npos) << all;
  EXPECT_NE(all.find("no plugin named 'no_such'"), std::string::npos) << all;
  EXPECT_NE(all.find("no method named 'n'"), std::string::npos) << all;
  // Found after parsing, still at the key's line and column.
  EXPECT_NE(all.find("compile.toml:14:9: scene.robot: asset 'robots/nope.urdf' not found"), std::string::npos) << all;
}

const char* kTwoMethods = R"toml(
[study]
name = "crossed"
seed = 5
trials_per_condition = 3
[objects.pen]
asset = "objects/pen.urdf"
[objects.maglite]
asset = "objects/maglite.urdf"
trials = 2
[preshapes.cup]
[perception.none]
[perception.some]
object_position = { kind = "gaussian", sigma_m = 0.01 }
[methods.a]
steps = [{ plugin = "compliant_landing" }]
[methods.b]
steps = [{ plugin = "compliant_landing", parameters = { angular_speed_radps = 0.5 } }]
)toml";

// The message of the InputError runStudy(study, options) throws; a test failure if it throws none.
std::string refusal(const CompiledStudy& study, const StudyOptions& options) {
  try {
    runStudy(study, options);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "runStudy accepted " << options.out_dir;
  return "";
}

CompiledStudy compiled(const std::string& text) {
  ExperimentSpec spec = parseExperiment(text, "inline.toml");
  spec.asset_directory = test::assetPath("");
  return compileStudy(spec, PluginRegistry({GRASPLAB_BUILT_PLUGIN_DIR}));
}

// The perceived pose is turned about the object's centre of mass, not about wherever its URDF puts
// its frame: a yaw error alone leaves a Maglite (modelled from its tail, the centre of mass 13 cm
// along) perceived at its centre of mass, where its grasp is centred; turned about the link origin
// (GraspLab before session 38) the same 10 deg moved the grasp 2.3 cm across.
TEST(Study, APerceptionErrorTurnsTheObjectAboutItsCentreOfMass) {
  const CompiledStudy study = compiled(R"toml(
[study]
name = "turn_about"
trials_per_condition = 1
[objects.maglite]
asset = "objects/maglite.urdf"
[preshapes.cup]
[perception.about_com]
object_yaw = { kind = "ring", min_deg = 10, max_deg = 10 }
[perception.about_origin]
object_yaw = { kind = "ring", min_deg = 10, max_deg = 10 }
turn_about = "link_origin"
[methods.m]
steps = [{ plugin = "compliant_landing", role = "landing" }]
)toml");
  const double com_from_origin_m = study.objects[0]->compositeInertial().principal_frame.getOrigin().length();
  ASSERT_GT(com_from_origin_m, 0.1);
  for (const Condition& c : expandConditions(study)) {
    const TrialRecord r = runTrial(study, c, 0);
    std::map<std::string, double> sample(r.samples.begin(), r.samples.end());
    ASSERT_EQ(sample.count("grasp_error_across_m"), 1u) << c.id;
    EXPECT_NEAR(std::fabs(sample["grasp_error_yaw_rad"]), 10.0 * M_PI / 180.0, 1e-9) << c.id;
    if (c.id.find("about_com") != std::string::npos) {
      EXPECT_NEAR(sample["grasp_error_along_m"], 0.0, 1e-9) << c.id;
      EXPECT_NEAR(sample["grasp_error_across_m"], 0.0, 1e-9) << c.id;
    } else {  // within 0.1 mm: the resting Maglite's axis is tilted a little out of the table
      EXPECT_NEAR(std::fabs(sample["grasp_error_across_m"]), com_from_origin_m * std::sin(10.0 * M_PI / 180.0), 1e-4) << c.id;
      EXPECT_NEAR(sample["grasp_error_along_m"], -com_from_origin_m * (1.0 - std::cos(10.0 * M_PI / 180.0)), 1e-4) << c.id;
    }
  }
}

TEST(Study, FactorsAreCrossedAndSeedsIgnoreTheMethod) {
  const CompiledStudy study = compiled(kTwoMethods);
  const std::vector<Condition> conditions = expandConditions(study);
  ASSERT_EQ(conditions.size(), 8u);  // 2 objects x 1 preshape x 2 perception x 2 methods
  EXPECT_EQ(conditions[0].id, "object=pen,preshape=cup,perception=none,method=a");
  EXPECT_EQ(conditions[1].id, "object=pen,preshape=cup,perception=none,method=b");
  EXPECT_EQ(conditions[0].trials, 3);
  EXPECT_EQ(conditions[4].trials, 2);  // the Maglite's own count
  // Common random numbers: the two methods share the seed of each trial.
  EXPECT_EQ(trialSeed(study, conditions[0], 1), trialSeed(study, conditions[1], 1));
  EXPECT_NE(trialSeed(study, conditions[0], 1), trialSeed(study, conditions[0], 2));
  EXPECT_NE(trialSeed(study, conditions[0], 1), trialSeed(study, conditions[2], 1));  // perception
  EXPECT_NE(trialSeed(study, conditions[0], 1), trialSeed(study, conditions[4], 1));  // object
}

// The summary's failure reasons: the trials' reasons grouped with their numbers written '#' (not
// the digits of a name), the most frequent first, each with its first trial in condition order,
// whatever order the rows come in; success and trials beyond a condition's count left out.
TEST(Study, FailuresAreGroupedByTheirReasonsWithoutTheNumbers) {
  EXPECT_EQ(reasonPattern("the object never left the table (rose -0.000002 mm)"), "the object never left the table (rose # mm)");
  EXPECT_EQ(reasonPattern("residual 2331.48 mm, 1.5e-3 rad; joint wam_j1 at 2 of 3"), "residual # mm, # rad; joint wam_j1 at # of #");
  EXPECT_EQ(reasonPattern("a-1 x-2.5 v1.2 e10 .5"), "a-1 x-2.5 v1.2 e10 #");
  const CompiledStudy study = compiled(kTwoMethods);
  const std::vector<Condition> c = expandConditions(study);
  auto record = [](const Condition& cond, int trial, const std::string& outcome, const std::string& step, const std::string& reason) {
    TrialRecord r;
    r.condition_id = cond.id;
    r.trial_index = trial;
    r.outcome = outcome;
    r.failed_step = step;
    r.reason = reason;
    return r;
  };
  const std::vector<TrialRecord> rows{
      record(c[4], 0, "missed", "lift_transport", "the object never left the table (rose 2.0 mm)"),
      record(c[0], 2, "missed", "lift_transport", "the object never left the table (rose 0.5 mm)"),
      record(c[0], 1, "dropped", "lift_transport", "the object rose 23 mm, then fell to 0 mm"),
      record(c[1], 0, "missed", "lift_transport", "the object never left the table (rose 7 mm)"),
      record(c[0], 0, "success", "", ""),
      record(c[0], 9, "missed", "lift_transport", "beyond the condition's 3 trials: not counted"),
  };
  const StudySummary s = summarize(study, rows);
  ASSERT_EQ(s.failure_reasons.size(), 2u);
  const FailureReason& top = s.failure_reasons[0];
  EXPECT_EQ(top.outcome, "missed");
  EXPECT_EQ(top.failed_step, "lift_transport");
  EXPECT_EQ(top.pattern, "the object never left the table (rose # mm)");
  EXPECT_EQ(top.trials, 3);
  EXPECT_EQ(top.example_condition, c[0].id);  // condition order, then trial order
  EXPECT_EQ(top.example_trial, 2);
  EXPECT_EQ(top.example_reason, "the object never left the table (rose 0.5 mm)");
  EXPECT_EQ(s.failure_reasons[1].outcome, "dropped");
  EXPECT_EQ(s.failure_reasons[1].trials, 1);
  std::vector<TrialRecord> reversed(rows.rbegin(), rows.rend());
  EXPECT_EQ(summaryJson(summarize(study, reversed)), summaryJson(s));
  const std::string text = failureReasonsText(s, 1);
  EXPECT_NE(text.find("3 x missed in lift_transport: the object never left the table (rose # mm)"), std::string::npos) << text;
  EXPECT_NE(text.find("... 1 more in summary.json"), std::string::npos) << text;
}

// The contact file: one line per contact point of a row, with the row's time and primitive; a
// row without contacts adds nothing.
TEST(Study, TheContactFileHasALinePerContactPoint) {
  TraceContact c;
  c.body_a = "robot", c.link_a = "bh_finger3_outer", c.body_b = "screwdriver", c.link_b = "screwdriver";
  c.position_world[0] = 0.5, c.normal_on_b[2] = 1.0, c.point_on_b_in_link[0] = 0.127, c.distance_m = -0.005, c.normal_force_n = 16.5;
  const std::vector<TraceContact> two{c, c};
  TraceRow row;
  row.t = 3.5;
  row.primitive = "compliant_grasp";
  row.contacts = [&two]() -> const std::vector<TraceContact>& { return two; };
  TraceContactsCsv csv;
  csv.add(row);
  TraceRow empty;  // no contacts
  csv.add(empty);
  std::istringstream text(csv.text());
  std::string header, line;
  std::getline(text, header);
  EXPECT_EQ(header.rfind("t,primitive,body_a,link_a,body_b,link_b,x,y,z,normal_x,normal_y,normal_z,", 0), 0u) << header;
  int lines = 0;
  while (std::getline(text, line)) {
    ++lines;
    EXPECT_EQ(line, "3.5,compliant_grasp,robot,bh_finger3_outer,screwdriver,screwdriver,0.5,0,0,0,0,1,0,0,0,0.127,0,0,-0.005,16.5");
  }
  EXPECT_EQ(lines, 2);
}

TEST(Study, WilsonIntervalMatchesHandComputedValues) {
  // 9 of 10: centre (0.9 + 1.92/20)/(1 + 3.84/10) = 0.7196, half width 0.2323 (z = 1.96).
  const auto ci = wilsonInterval(9, 10);
  EXPECT_NEAR(ci[0], 0.5958, 1e-3);
  EXPECT_NEAR(ci[1], 0.9821, 1e-3);
  const auto none = wilsonInterval(0, 20);
  EXPECT_DOUBLE_EQ(none[0], 0.0);
  EXPECT_NEAR(none[1], 0.1611, 1e-3);
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

const char* kGraspStudy = R"toml(
[study]
name = "threads"
seed = 9
trials_per_condition = 4
[launch]
hover_m = 0.04
tilt_deg = [0, 6]
[objects.maglite]
asset = "objects/maglite.urdf"
half_size_m = [0.02, 0.03]
yaw_deg = [-15, 15]
[preshapes.cup]
[perception.small]
object_position = { kind = "uniform", max_m = 0.01 }
[methods.landing_and_grasp]
steps = [{ plugin = "compliant_landing", role = "landing" }, { plugin = "compliant_grasp", role = "grasp" }]
)toml";

std::vector<TrialRecord> runInto(const CompiledStudy& study, const std::string& dir, int jobs) {
  std::filesystem::remove_all(dir);
  StudyOptions o;
  o.out_dir = dir;
  o.jobs = jobs;
  const StudyResult r = runStudy(study, o);
  EXPECT_TRUE(r.summary.complete);
  return readTrialRecords(dir);
}

TEST(Study, OneAndTwoThreadsGiveIdenticalTrials) {
  const CompiledStudy study = compiled(kGraspStudy);
  const std::string base = ::testing::TempDir() + "grasplab_threads";
  const auto one = runInto(study, base + "_j1", 1);
  const auto two = runInto(study, base + "_j2", 2);
  ASSERT_EQ(one.size(), 4u);
  ASSERT_EQ(two.size(), 4u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].condition_id, two[i].condition_id);
    EXPECT_EQ(one[i].trial_index, two[i].trial_index);
    EXPECT_EQ(one[i].seed, two[i].seed);
    EXPECT_EQ(one[i].outcome, two[i].outcome);
    EXPECT_EQ(one[i].touch_order, two[i].touch_order);
    EXPECT_EQ(one[i].peak_fingertip_force_n, two[i].peak_fingertip_force_n);
    EXPECT_EQ(one[i].final_state_hash, two[i].final_state_hash);
    EXPECT_EQ(one[i].state_hashes, two[i].state_hashes);
    EXPECT_EQ(one[i].metrics, two[i].metrics);
    EXPECT_EQ(one[i].samples, two[i].samples);
  }
  // The trials differ from each other (their seeds do).
  EXPECT_NE(one[0].final_state_hash, one[1].final_state_hash);
  // Running a trial alone gives its row too: nothing depends on which trials ran before.
  const auto conditions = expandConditions(study);
  const TrialRecord alone = runTrial(study, conditions[0], 3);
  EXPECT_EQ(alone.final_state_hash, one[3].final_state_hash);
  EXPECT_EQ(alone.outcome, one[3].outcome);
}

TEST(Study, RefusesToMixResultsAndResumesOnlyTheSameStudy) {
  const CompiledStudy study = compiled(R"toml(
[study]
name = "mix"
trials_per_condition = 1
[objects.pen]
asset = "objects/pen.urdf"
[preshapes.cup]
[methods.m]
steps = [{ plugin = "compliant_landing", role = "landing" }]
)toml");
  const std::string dir = ::testing::TempDir() + "grasplab_mix";
  std::filesystem::remove_all(dir);
  StudyOptions o;
  o.out_dir = dir;
  runStudy(study, o);
  EXPECT_THROW(runStudy(study, o), InputError);  // results exist, no --resume
  o.resume = true;
  const StudyResult again = runStudy(study, o);  // nothing left to run
  EXPECT_EQ(again.trials_run, 0);
  EXPECT_EQ(again.trials_resumed, 1);
  CompiledStudy other = study;
  other.spec.seed = 99;
  EXPECT_THROW(runStudy(other, o), InputError);  // a different study
  // The same descriptor over a changed asset file (here: the pen's model read from another file).
  CompiledStudy edited = study;
  auto pen = std::make_shared<RobotModel>(*study.objects.front());
  pen->source_file = test::assetPath("objects/marker.urdf");
  edited.objects.front() = pen;
  const std::string assets = refusal(edited, o);
  EXPECT_NE(assets.find("asset files changed"), std::string::npos) << assets;
  // The same descriptor and assets under other contact materials (an edited materials.toml).
  CompiledStudy rubbed = study;
  ContactCoefficients slippery = study.materials.material("default");
  slippery.lateral_friction *= 0.5;
  rubbed.materials.setMaterial("default", slippery);
  const std::string materials = refusal(rubbed, o);
  EXPECT_NE(materials.find("contact_materials changed"), std::string::npos) << materials;
  EXPECT_NE(materials.find("material default"), std::string::npos) << materials;  // names the line that differs
  EXPECT_EQ(runStudy(study, o).trials_resumed, 1);  // the unchanged study still resumes
}

// The object's turn in the grip over the lift (ground truth, TrialRecord::in_hand_rotation_rad) and
// the peak force on a finger's outer link (TrialRecord::peak_outer_link_force_n) are recorded per
// trial and summarised per condition; a results folder written before the columns existed gains
// them when a run resumes into it, its old rows reading NaN.
TEST(Study, InHandRotationAndOuterLinkForceAreRecordedAndOldFoldersGainTheirColumns) {
  const CompiledStudy study = compiled(R"toml(
[study]
name = "turn"
seed = 4
trials_per_condition = 2
[objects.maglite]
asset = "objects/maglite.urdf"
half_size_m = [0.01, 0.01]
[preshapes.cup]
[methods.pick]
steps = [{ plugin = "compliant_landing", role = "landing" }, { plugin = "compliant_grasp", role = "grasp" },
         { plugin = "lift_transport", role = "lift", parameters = { lift_height_m = 0.12 } }]
)toml");
  const std::string dir = ::testing::TempDir() + "grasplab_turn";
  const auto first = runInto(study, dir, 2);
  ASSERT_EQ(first.size(), 2u);
  for (const TrialRecord& r : first) {
    ASSERT_TRUE(std::isfinite(r.in_hand_rotation_rad)) << r.outcome << " " << r.reason;
    EXPECT_GE(r.in_hand_rotation_rad, 0.0);
    EXPECT_LE(r.in_hand_rotation_rad, M_PI);
    // A lift that held the object turned it less than a quarter turn in the grip.
    if (r.outcome == "success") {
      EXPECT_LT(r.in_hand_rotation_rad, M_PI / 4) << r.trial_index;
    }
    // The landing presses the fingertips (outer links) on the table; the outer link's force is a
    // part of its finger's whole.
    EXPECT_GT(r.peak_outer_link_force_n, 0.5) << r.trial_index;
    EXPECT_LE(r.peak_outer_link_force_n, r.peak_fingertip_force_n + 1e-9) << r.trial_index;
  }
  const StudySummary summary = summarize(study, first);
  ASSERT_EQ(summary.conditions.size(), 1u);
  EXPECT_EQ(summary.conditions[0].in_hand_rotation_trials, 2);
  EXPECT_NEAR(summary.conditions[0].in_hand_rotation_median_deg,
              0.5 * (first[0].in_hand_rotation_rad + first[1].in_hand_rotation_rad) * 180.0 / M_PI, 1e-9);
  EXPECT_NE(summaryJson(summary).find("\"in_hand_rotation_deg\""), std::string::npos);
  EXPECT_NE(trialsCsv(study, first).find(",in_hand_rotation_deg,"), std::string::npos);
  EXPECT_EQ(summary.conditions[0].peak_outer_link_force_max_n, std::max(first[0].peak_outer_link_force_n, first[1].peak_outer_link_force_n));
  EXPECT_NE(summaryJson(summary).find("\"peak_outer_link_force_n\""), std::string::npos);
  EXPECT_NE(trialsCsv(study, first).find(",peak_outer_link_force_n\n"), std::string::npos);

  // The folder as an earlier GraspLab wrote it: neither column, and trial 1 not run.
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((dir + "/results.sqlite").c_str(), &db), SQLITE_OK);
    EXPECT_EQ(sqlite3_exec(db, "DELETE FROM trials WHERE trial_index = 1; ALTER TABLE trials DROP COLUMN in_hand_rotation_rad; "
                           "ALTER TABLE trials DROP COLUMN peak_outer_link_force_n;",
                           nullptr, nullptr, nullptr),
              SQLITE_OK)
        << sqlite3_errmsg(db);
    sqlite3_close(db);
  }
  const auto old_rows = readTrialRecords(dir);
  ASSERT_EQ(old_rows.size(), 1u);
  EXPECT_TRUE(std::isnan(old_rows[0].in_hand_rotation_rad));
  EXPECT_TRUE(std::isnan(old_rows[0].peak_outer_link_force_n));
  EXPECT_TRUE(std::isnan(summarize(study, old_rows).conditions[0].peak_outer_link_force_median_n));
  EXPECT_EQ(old_rows[0].final_state_hash, first[0].final_state_hash);
  StudyOptions o;
  o.out_dir = dir;
  o.resume = true;
  const StudyResult resumed = runStudy(study, o);
  EXPECT_EQ(resumed.trials_resumed, 1);
  EXPECT_EQ(resumed.trials_run, 1);
  const auto rows = readTrialRecords(dir);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_TRUE(std::isnan(rows[0].in_hand_rotation_rad));
  EXPECT_EQ(rows[1].in_hand_rotation_rad, first[1].in_hand_rotation_rad);  // the same trial, the same value
  EXPECT_TRUE(std::isnan(rows[0].peak_outer_link_force_n));
  EXPECT_EQ(rows[1].peak_outer_link_force_n, first[1].peak_outer_link_force_n);
  EXPECT_EQ(rows[1].final_state_hash, first[1].final_state_hash);
  EXPECT_EQ(resumed.summary.conditions[0].in_hand_rotation_trials, 1);
}

// A batch-scheduler array: shards run their share of the trials (numbered across the study),
// and merged into one folder they are the unsharded run's trials bit for bit; a folder of another
// study or shard is refused, and what no merged folder holds is run.
TEST(Study, ShardsRunTheirShareAndMergeIntoTheWholeStudyBitForBit) {
  const CompiledStudy study = compiled(R"toml(
[study]
name = "sharded"
seed = 11
trials_per_condition = 4
[objects.pen]
asset = "objects/pen.urdf"
[preshapes.cup]
[perception.none]
[perception.some]
object_position = { kind = "gaussian", sigma_m = 0.01 }
[methods.m]
steps = [{ plugin = "compliant_landing", role = "landing" }]
)toml");
  namespace fs = std::filesystem;
  const std::string root = ::testing::TempDir() + "grasplab_shards/";
  fs::remove_all(root);
  auto options = [&root](const std::string& name, int k = 0, int n = 1) {
    StudyOptions o;
    o.out_dir = root + name;
    o.shard_index = k;
    o.shard_count = n;
    return o;
  };
  const StudyResult whole = runStudy(study, options("whole"));
  ASSERT_EQ(whole.trials_run, 8);
  const std::vector<TrialRecord> expected = readTrialRecords(root + "whole");
  const std::vector<Condition> conditions = expandConditions(study);
  int run = 0;
  for (int k = 0; k < 3; ++k) {
    const StudyResult r = runStudy(study, options("shard" + std::to_string(k), k, 3));
    EXPECT_FALSE(r.interrupted);
    EXPECT_EQ(r.summary.shard, std::to_string(k) + "/3");
    EXPECT_FALSE(r.summary.complete);
    run += r.trials_run;
    for (const TrialRecord& t : readTrialRecords(root + "shard" + std::to_string(k))) {
      const int condition = t.condition_id == conditions[0].id ? 0 : 1;
      EXPECT_EQ((condition * 4 + t.trial_index) % 3, k) << t.condition_id << " " << t.trial_index;  // numbered across the study
    }
  }
  EXPECT_EQ(run, 8);
  // A shard's folder continues only as that shard.
  StudyOptions wrong = options("shard0", 1, 3);
  wrong.resume = true;
  const std::string shard = refusal(study, wrong);
  EXPECT_NE(shard.find("holds shard 0/3 of the study, not shard 1/3"), std::string::npos) << shard;
  // Two of the three shards merged: the third's trials are run here.
  StudyOptions two = options("merged_two");
  two.merge_from = {root + "shard0", root + "shard1"};
  const StudyResult partial = runStudy(study, two);
  EXPECT_EQ(partial.trials_merged + partial.trials_run, 8);
  EXPECT_EQ(partial.trials_run, static_cast<int>(readTrialRecords(root + "shard2").size()));
  EXPECT_TRUE(partial.summary.complete);
  // All three: nothing runs, and every row is the unsharded run's.
  StudyOptions all = options("merged_all");
  all.merge_from = {root + "shard0", root + "shard1", root + "shard2", root + "shard1"};  // a folder twice: its rows agree
  const StudyResult merged = runStudy(study, all);
  EXPECT_EQ(merged.trials_run, 0);
  EXPECT_EQ(merged.trials_merged, 8);
  for (const char* folder : {"merged_two", "merged_all"}) {
    const std::vector<TrialRecord> got = readTrialRecords(root + folder);
    ASSERT_EQ(got.size(), expected.size()) << folder;
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].condition_id, expected[i].condition_id);
      EXPECT_EQ(got[i].trial_index, expected[i].trial_index);
      EXPECT_EQ(got[i].outcome, expected[i].outcome);
      EXPECT_EQ(got[i].final_state_hash, expected[i].final_state_hash) << folder << " row " << i;
      EXPECT_EQ(got[i].state_hashes, expected[i].state_hashes);
    }
  }
  EXPECT_EQ(merged.summary.conditions.size(), whole.summary.conditions.size());
  for (std::size_t c = 0; c < merged.summary.conditions.size(); ++c)
    EXPECT_EQ(merged.summary.conditions[c].successes, whole.summary.conditions[c].successes);
  // Another study's folder (another seed) is refused, naming it; nothing is taken from it.
  CompiledStudy reseeded = study;
  reseeded.spec.seed = 12;
  const StudyResult other = runStudy(reseeded, options("other_seed", 0, 3));
  EXPECT_GT(other.trials_run, 0);
  StudyOptions mixed = options("mixed");
  mixed.merge_from = {root + "shard0", root + "other_seed"};
  const std::string other_study = refusal(study, mixed);
  EXPECT_NE(other_study.find("other_seed"), std::string::npos) << other_study;
  EXPECT_NE(other_study.find("cannot be merged: the folder holds a different study"), std::string::npos) << other_study;
  EXPECT_TRUE(readTrialRecords(root + "mixed").empty());  // the transaction of the refused folder left nothing
  // A shard takes no other folders' trials; a shard that does not exist is refused.
  StudyOptions shard_merging = options("shard_merging", 0, 2);
  shard_merging.merge_from = {root + "shard0"};
  EXPECT_THROW(runStudy(study, shard_merging), InputError);
  EXPECT_THROW(runStudy(study, options("no_such_shard", 3, 3)), InputError);
}

}  // namespace
}  // namespace grasplab

namespace grasplab {
namespace {

// An object URDF with no <grasplab> block (a dataset's, a user's), kept beside the user's
// descriptor rather than in the asset directory: found there, rested in the poses its collision
// geometry gives (resting_poses.hpp), grasped about its long axis, and noted.
TEST(Study, AnObjectBesideTheDescriptorWithoutDeclaredPosesRestsAsItsGeometryDoes) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(::testing::TempDir()) / "grasplab_plain_object_study";
  fs::remove_all(folder);
  fs::create_directories(folder / "things");
  {
    std::ofstream urdf(folder / "things" / "eraser.urdf");
    urdf << R"(<robot name="eraser"><link name="eraser">
  <inertial><mass value="0.08"/><inertia ixx="6e-6" ixy="0" ixz="0" iyy="2.5e-5" iyz="0" izz="2.8e-5"/></inertial>
  <collision><geometry><box size="0.06 0.025 0.015"/></geometry></collision></link></robot>)";
    // A ROS-style package beside the descriptor: a 4 cm cube mesh by package:// URI.
    fs::create_directories(folder / "cube_pkg" / "meshes");
    std::ofstream(folder / "cube_pkg" / "package.xml") << "<package><name>cube_pkg</name></package>\n";
    std::ofstream mesh(folder / "cube_pkg" / "meshes" / "cube.obj");
    for (int k = 0; k < 8; ++k) mesh << "v " << ((k & 1) ? 0.02 : -0.02) << ' ' << ((k & 2) ? 0.02 : -0.02) << ' ' << ((k & 4) ? 0.02 : -0.02) << '\n';
    mesh << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
    mesh.close();
    std::ofstream(folder / "things" / "cube.urdf") << R"(<robot name="cube"><link name="cube">
  <inertial><mass value="0.1"/><inertia ixx="2.7e-5" ixy="0" ixz="0" iyy="2.7e-5" iyz="0" izz="2.7e-5"/></inertial>
  <collision><geometry><mesh filename="package://cube_pkg/meshes/cube.obj"/></geometry></collision></link></robot>)";
    std::ofstream descriptor(folder / "plain.toml");
    descriptor << R"toml(
[study]
name = "plain"
seed = 3
trials_per_condition = 1
[objects.eraser]
asset = "things/eraser.urdf"
natural_poses = [0, 2]
[objects.pen]
asset = "objects/pen.urdf"
[objects.tumbled_eraser]
asset = "things/eraser.urdf"
natural_poses = "by_chance"
[objects.cube]
asset = "things/cube.urdf"
[preshapes.cup]
inner_rad = [1.0, 1.0, 1.0]
[methods.compliant]
steps = [
  { plugin = "compliant_landing", role = "landing", time_budget_s = 15 },
  { plugin = "compliant_grasp", role = "grasp", time_budget_s = 15, parameters = { mode = "pinch" } },
  { plugin = "lift_transport", role = "lift", time_budget_s = 20 },
]
)toml";
  }
  ExperimentSpec spec = loadExperimentFile((folder / "plain.toml").string());
  spec.asset_directory = test::assetPath("");  // the pen and the robot come from here
  const CompiledStudy study = compileStudy(spec, PluginRegistry({GRASPLAB_BUILT_PLUGIN_DIR}));
  ASSERT_EQ(study.objects.size(), 4u);
  EXPECT_EQ(study.objects[3]->links.front().collisions.at(0).source,
            fs::weakly_canonical(folder / "cube_pkg" / "meshes" / "cube.obj").string());  // found through the package beside it
  EXPECT_EQ(study.objects[0]->source_file, fs::weakly_canonical(folder / "things" / "eraser.urdf").string());
  ASSERT_EQ(study.objects[0]->natural_poses.size(), 6u);  // the box's three pairs of faces
  EXPECT_EQ(study.objects[0]->natural_poses[2].name, "rest_2");
  EXPECT_EQ(study.objects[1]->natural_poses.front().name, "lying");  // declared poses stay
  // Drawn by chance: the box's faces as often as they are landed on (31.3 / 31.3 / 15.8 / ... %).
  EXPECT_TRUE(study.natural_pose_chances[0].empty());
  const std::vector<double>& chances = study.natural_pose_chances[2];
  ASSERT_EQ(chances.size(), 6u);
  double total = 0.0;
  for (double c : chances) total += c;
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_NEAR(chances[0], 0.313, 1e-3);
  EXPECT_NEAR(chances[4], 0.030, 1e-3);
  ASSERT_EQ(study.notes.size(), 3u);
  EXPECT_NE(study.notes.front().find("objects.eraser: 'things/eraser.urdf' declares no <grasplab><natural_pose>"), std::string::npos);
  EXPECT_NE(study.notes.front().find("rest_0 (31.3%)"), std::string::npos) << study.notes.front();
  const TrialRecord r = runTrial(study, expandConditions(study).front(), 0);
  EXPECT_EQ(r.touch_order.size(), 5u) << "all three fingers landed: " << r.touch_order;
  // At exact perception the 1.5 cm eraser lying on its largest face is pinched and lifted.
  EXPECT_EQ(r.outcome, "success") << r.reason;
  EXPECT_GT(r.object_rise_m, 0.10);
  fs::remove_all(folder);
}

// A robot whose URDF names its parts otherwise (every link and joint of the shipped WAM + BH8-280
// renamed, as a vendor's description of the same robot would) runs the same trials once
// [scene.rig] names them; without it the study is refused before any trial.
TEST(Study, ARobotWithOtherPartNamesRunsTheSameTrialsThroughItsRigNames) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(::testing::TempDir()) / "grasplab_renamed_robot";
  fs::remove_all(folder);
  fs::create_directories(folder / "acme");
  fs::copy(test::assetPath("robots/meshes"), folder / "acme" / "meshes", fs::copy_options::recursive);
  std::ifstream in(test::assetPath("robots/wam7_bh280.urdf"));
  std::string urdf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::set<std::string> names;
  const std::regex declared(R"re(<(link|joint) name="([^"]+)")re");
  for (auto it = std::sregex_iterator(urdf.begin(), urdf.end(), declared); it != std::sregex_iterator(); ++it) names.insert((*it)[2]);
  ASSERT_GT(names.size(), 30u);
  for (const std::string& n : names) urdf = std::regex_replace(urdf, std::regex("\"" + n + "\""), "\"acme_" + n + "\"");
  std::ofstream(folder / "acme" / "acme_wam.urdf") << urdf;
  const std::string steps = R"toml(
[objects.maglite]
asset = "objects/maglite.urdf"
[preshapes.cup]
inner_rad = [1.0, 1.0, 1.0]
[methods.compliant]
steps = [
  { plugin = "compliant_landing", role = "landing", time_budget_s = 15 },
  { plugin = "compliant_grasp", role = "grasp", time_budget_s = 15 },
]
)toml";
  const std::string head = "[study]\nname = \"renamed\"\nseed = 5\ntrials_per_condition = 1\n";
  const std::string acme = "[scene]\nrobot = \"acme/acme_wam.urdf\"\n";
  std::string rig = "[scene.rig]\narm_joints = [";
  for (int j = 1; j <= 7; ++j) rig += std::string(j > 1 ? ", " : "") + "\"acme_wam_j" + std::to_string(j) + "\"";
  rig += "]\nhand_link = \"acme_bh_base\"\ncontrol_frame = \"acme_bh_palm_surface\"\nwrist_ft_joint = \"acme_wrist_ft\"\n"
         "spread_joint = \"acme_bh_finger1_spread_joint\"\nspread_follower_joint = \"acme_bh_finger2_spread_joint\"\n";
  for (const char* part : {"inner_joints", "outer_joints", "tip_frames"}) {
    const std::string suffix = std::string(part) == "inner_joints" ? "_inner_joint" : std::string(part) == "outer_joints" ? "_outer_joint" : "_tip";
    rig += std::string(part) + " = [";
    for (int f = 1; f <= 3; ++f) rig += std::string(f > 1 ? ", " : "") + "\"acme_bh_finger" + std::to_string(f) + suffix + "\"";
    rig += "]\n";
  }
  auto compile = [&](const std::string& text, const std::string& name) {
    std::ofstream(folder / name) << text;
    ExperimentSpec spec = loadExperimentFile((folder / name).string());
    spec.asset_directory = test::assetPath("");
    return compileStudy(spec, PluginRegistry({GRASPLAB_BUILT_PLUGIN_DIR}));
  };
  const CompiledStudy shipped = compile(head + steps, "shipped.toml");
  const CompiledStudy renamed = compile(head + acme + rig + steps, "renamed.toml");
  EXPECT_EQ(renamed.robot->links.front().name, "acme_wam_base");
  const TrialRecord a = runTrial(shipped, expandConditions(shipped).front(), 0);
  const TrialRecord b = runTrial(renamed, expandConditions(renamed).front(), 0);
  EXPECT_EQ(a.outcome, b.outcome) << b.reason;
  EXPECT_EQ(a.touch_order, b.touch_order);
  EXPECT_EQ(a.sim_time_s, b.sim_time_s);
  EXPECT_EQ(a.final_state_hash, b.final_state_hash);
  EXPECT_EQ(a.touch_order.size(), 5u) << "all three fingers landed: " << a.touch_order;
  // Without the names: refused at compile time, naming the first part it cannot find.
  try {
    (void)compile(head + acme + steps, "unnamed.toml");
    ADD_FAILURE() << "a robot without the rig's part names compiled";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.robot: 'acme/acme_wam.urdf' cannot be driven as the hand-arm rig"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("has no joint 'wam_j1'"), std::string::npos) << e.what();
  }
  fs::remove_all(folder);
}

TEST(Study, AnObjectsDeclaredInertiaIsCheckedAgainstItsGeometryOrReplacedByIt) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(::testing::TempDir()) / "grasplab_inertia_study";
  fs::remove_all(folder);
  fs::create_directories(folder);
  // A dataset-style URDF: the centre of mass left at the link origin, 3 cm beyond the end of the
  // box it describes, and a placeholder inertia.
  std::ofstream(folder / "offset_bar.urdf") << R"(<robot name="offset_bar"><link name="bar">
  <inertial><mass value="0.12"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>
  <collision><origin xyz="0.1 0 0"/><geometry><box size="0.14 0.03 0.03"/></geometry></collision></link></robot>)";
  std::ofstream(folder / "inertia.toml") << R"toml(
[study]
name = "inertia"
seed = 3
trials_per_condition = 1
[objects.as_declared]
asset = "offset_bar.urdf"
[objects.from_geometry]
asset = "offset_bar.urdf"
inertia = "from_geometry"
[preshapes.cup]
inner_rad = [1.0, 1.0, 1.0]
[methods.landing]
steps = [{ plugin = "compliant_landing", role = "landing" }]
)toml";
  ExperimentSpec spec = loadExperimentFile((folder / "inertia.toml").string());
  spec.asset_directory = test::assetPath("");
  EXPECT_FALSE(spec.objects[0].inertia_from_geometry);
  EXPECT_TRUE(spec.objects[1].inertia_from_geometry);
  const CompiledStudy study = compileStudy(spec, PluginRegistry({GRASPLAB_BUILT_PLUGIN_DIR}));
  std::vector<std::string> declared_notes, geometry_notes;
  for (const std::string& n : study.notes) {
    if (n.rfind("objects.as_declared: 'offset_bar.urdf' link 'bar': ", 0) == 0) declared_notes.push_back(n);
    if (n.rfind("objects.from_geometry: inertia from the collision geometry", 0) == 0) geometry_notes.push_back(n);
  }
  ASSERT_EQ(declared_notes.size(), 2u);  // the centre of mass outside, the placeholder moments
  EXPECT_NE(declared_notes[0].find("lies 30 mm outside"), std::string::npos) << declared_notes[0];
  EXPECT_NE(declared_notes[1].find("inertia = \"from_geometry\""), std::string::npos) << declared_notes[1];
  ASSERT_EQ(geometry_notes.size(), 1u);
  const Inertial& as_declared = study.objects[0]->links[0].inertial;
  const Inertial& from_geometry = study.objects[1]->links[0].inertial;
  EXPECT_EQ(as_declared.principal_frame.getOrigin().x(), 0.0);
  EXPECT_NEAR(from_geometry.principal_frame.getOrigin().x(), 0.1, 1e-15);
  EXPECT_EQ(from_geometry.mass_kg, 0.12);
  // The centre of mass moved, so the resting poses and the grasp site follow it.
  EXPECT_NEAR(graspSiteInLink(*study.objects[1]).getOrigin().x(), 0.1, 1e-12);
  EXPECT_NEAR(study.objects[1]->natural_poses[0].on_surface.getOrigin().z(), 0.015, 1e-9);
  fs::remove_all(folder);
}

TEST(Study, NaturalPosesAreDrawnUniformlyOrByTheirChances) {
  // Listed indices: uniform over the list, whatever the indices.
  EXPECT_EQ(chooseNaturalPose({0}, {}, 0.99), 0);
  EXPECT_EQ(chooseNaturalPose({3, 1}, {}, 0.49), 3);
  EXPECT_EQ(chooseNaturalPose({3, 1}, {}, 0.5), 1);
  // By chance: pose k over [sum of the chances before it, that sum + its chance).
  const std::vector<double> chances{0.5, 0.3, 0.2};
  EXPECT_EQ(chooseNaturalPose({0}, chances, 0.0), 0);
  EXPECT_EQ(chooseNaturalPose({0}, chances, 0.4999), 0);
  EXPECT_EQ(chooseNaturalPose({0}, chances, 0.5), 1);
  EXPECT_EQ(chooseNaturalPose({0}, chances, 0.7999), 1);
  EXPECT_EQ(chooseNaturalPose({0}, chances, 0.8), 2);
  EXPECT_EQ(chooseNaturalPose({0}, chances, 0.9999999), 2);
}

TEST(Study, BrokenPrimitivesEndTheirTrialsAndTheStudyGoesOn) {
  ExperimentSpec spec = parseExperiment(R"toml(
[study]
name = "faults"
trials_per_condition = 2
[objects.pen]
asset = "objects/pen.urdf"
[preshapes.cup]
[methods.throws]
steps = [{ plugin = "broken_throws_in_update" }, { plugin = "compliant_landing" }]
[methods.nan]
steps = [{ plugin = "broken_nan_command" }]
[methods.forever]
steps = [{ plugin = "broken_never_finishes", time_budget_s = 0.5 }]
[methods.refuses]
steps = [{ plugin = "broken_refuses_configure" }]
[methods.fine]
steps = [{ plugin = "compliant_landing", role = "landing" }]
)toml",
                                        "faults.toml");
  spec.asset_directory = test::assetPath("");
  const CompiledStudy study = compileStudy(spec, PluginRegistry({GRASPLAB_BUILT_PLUGIN_DIR, GRASPLAB_TEST_PLUGIN_DIR}));
  const std::string dir = ::testing::TempDir() + "grasplab_faults";
  std::filesystem::remove_all(dir);
  StudyOptions o;
  o.out_dir = dir;
  o.jobs = 2;
  const StudyResult r = runStudy(study, o);
  ASSERT_TRUE(r.summary.complete);
  std::map<std::string, std::map<std::string, int>> by_method;
  for (const ConditionSummary& c : r.summary.conditions) {
    EXPECT_EQ(c.trials, 2);
    by_method[c.condition.factors.back().second] = c.failures;
    if (c.condition.factors.back().second == "fine") {
      EXPECT_EQ(c.successes, 2);
    }
  }
  EXPECT_EQ(by_method["throws"]["plugin_error"], 2);
  EXPECT_EQ(by_method["nan"]["plugin_error"], 2);
  EXPECT_EQ(by_method["forever"]["timeout"], 2);
  EXPECT_EQ(by_method["refuses"]["plugin_error"], 2);
  int refusals = 0;
  for (const TrialRecord& t : readTrialRecords(dir))
    if (t.outcome == "plugin_error") {
      EXPECT_FALSE(t.reason.empty());
      if (t.reason.find("broken_refuses_configure: configure failed: deliberately refuses every parameter set") != std::string::npos) ++refusals;
    }
  EXPECT_EQ(refusals, 2);
}

// A trial that throws outside any plugin (here its world cannot be built: the object's model, put
// into the compiled study by hand past the set-up's checks, has a massless root) ends as
// sim_error with the exception's message, not as a plugin's fault, and never throws.
TEST(Study, ATrialWhoseWorldCannotBeBuiltEndsAsSimError) {
  ExperimentSpec spec = parseExperiment(R"toml(
[study]
name = "unbuildable"
trials_per_condition = 1
[objects.pen]
asset = "objects/pen.urdf"
[preshapes.cup]
[methods.landing]
steps = [{ plugin = "compliant_landing", role = "landing" }]
)toml",
                                        "unbuildable.toml");
  spec.asset_directory = test::assetPath("");
  CompiledStudy study = compileStudy(spec, PluginRegistry({GRASPLAB_BUILT_PLUGIN_DIR}));
  const std::string urdf = ::testing::TempDir() + "grasplab_massless_root.urdf";
  std::ofstream(urdf) << R"(<robot name="massless_root">
  <link name="base_link"><collision><geometry><box size="0.1 0.02 0.02"/></geometry></collision></link>
</robot>)";
  study.objects[0] = loadUrdfFile(urdf, test::options());
  TrialRecord r;
  ASSERT_NO_THROW(r = runTrial(study, expandConditions(study).front(), 0));
  EXPECT_EQ(r.outcome, "sim_error");
  EXPECT_NE(r.reason.find("the trial could not be simulated: "), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("massless"), std::string::npos) << r.reason;
  EXPECT_EQ(r.seed, trialSeed(study, expandConditions(study).front(), 0));
}

}  // namespace
}  // namespace grasplab

namespace grasplab {
namespace {

TEST(Study, APhysicsBlowUpEndsItsTrialAsSimError) {
  // Physics settings no one should use (2 ms steps, one solver iteration, gravity of 10,000 g, set
  // in C++: a descriptor's is bounded at 100 m/s^2): the simulation explodes; the trial ends as
  // sim_error and the study still completes and writes its summary.
  ExperimentSpec spec = parseExperiment(R"toml(
[study]
name = "blowup"
trials_per_condition = 2
[physics]
time_step_s = 0.002
solver_iterations = 1
contact_erp = 1.0
joint_erp = 1.0
[objects.pen]
asset = "objects/pen.urdf"
[preshapes.cup]
[methods.landing]
steps = [{ plugin = "compliant_landing", role = "landing", time_budget_s = 5 }]
)toml",
                                        "blowup.toml");
  spec.physics.gravity_mps2 = {0.0, 0.0, -1e5};
  spec.asset_directory = test::assetPath("");
  const CompiledStudy study = compileStudy(spec, PluginRegistry({GRASPLAB_BUILT_PLUGIN_DIR}));
  const std::string dir = ::testing::TempDir() + "grasplab_blowup";
  std::filesystem::remove_all(dir);
  StudyOptions o;
  o.out_dir = dir;
  const StudyResult r = runStudy(study, o);
  ASSERT_TRUE(r.summary.complete);
  ASSERT_EQ(r.summary.conditions.size(), 1u);
  EXPECT_EQ(r.summary.conditions[0].failures.at("sim_error"), 2);
  EXPECT_TRUE(std::filesystem::exists(dir + "/summary.json"));
}

}  // namespace
}  // namespace grasplab

#include "grasplab/comparison.hpp"

namespace grasplab {
namespace {

TEST(Comparison, FisherExactTestMatchesPublishedValues) {
  // Wikipedia's dieting example [[1, 9], [11, 3]]: two-sided p = 0.002759.
  EXPECT_NEAR(fisherExactTwoSided(1, 9, 11, 3), 0.002759, 1e-6);
  // [[3, 1], [1, 3]]: p = 0.4857 (R: fisher.test(matrix(c(3,1,1,3),2))).
  EXPECT_NEAR(fisherExactTwoSided(3, 1, 1, 3), 0.485714, 1e-6);
  EXPECT_DOUBLE_EQ(fisherExactTwoSided(5, 5, 5, 5), 1.0);
  EXPECT_NEAR(fisherExactTwoSided(10, 0, 0, 10), 1.0825e-05, 1e-8);
}

TEST(Comparison, MethodsAreComparedWithinEachConditionAgainstTheFirst) {
  auto cond = [](const std::string& object, const std::string& method, int trials, int successes) {
    ConditionSummary c;
    c.condition.factors = {{"object", object}, {"preshape", "cup"}, {"perception", "p"}, {"method", method}};
    c.trials = trials;
    c.successes = successes;
    c.success_rate = static_cast<double>(successes) / trials;
    c.ci95 = wilsonInterval(successes, trials);
    return c;
  };
  const auto rows = compareMethods({cond("pen", "compliant", 14, 1), cond("pen", "geometric", 10, 9), cond("cup", "compliant", 8, 4),
                                    cond("cup", "geometric", 8, 4)});
  ASSERT_EQ(rows.size(), 2u);
  ASSERT_EQ(rows[0].methods.size(), 2u);
  EXPECT_EQ(rows[0].methods[1].method, "geometric");
  EXPECT_NEAR(rows[0].methods[1].difference, 0.9 - 1.0 / 14, 1e-12);
  EXPECT_NEAR(rows[0].methods[1].fisher_p, fisherExactTwoSided(1, 13, 9, 1), 1e-12);
  EXPECT_DOUBLE_EQ(rows[1].methods[1].fisher_p, 1.0);
  EXPECT_NE(comparisonTable(rows).find("Fisher p"), std::string::npos);
}

TEST(Comparison, AMethodRunInSeveralStudiesIsLabelledWithEachStudy) {
  auto study = [](const std::vector<std::string>& methods) {
    StudySummary s;
    for (const std::string& m : methods) {
      ConditionSummary c;
      c.condition.factors = {{"object", "pen"}, {"method", m}};
      c.trials = 4;
      s.conditions.push_back(c);
    }
    return s;
  };
  // "compliant" ran in both folders (say, two physics settings), "geometric" only in the first.
  const auto all = conditionsOfStudies({{"yielding", study({"compliant", "geometric"})}, {"worm", study({"compliant"})}});
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].condition.factors[1].second, "compliant (yielding)");
  EXPECT_EQ(all[1].condition.factors[1].second, "geometric");
  EXPECT_EQ(all[2].condition.factors[1].second, "compliant (worm)");
  EXPECT_EQ(all[0].condition.factors[0], (std::pair<std::string, std::string>{"object", "pen"}));
  const auto rows = compareMethods(all);
  ASSERT_EQ(rows.size(), 1u);
  ASSERT_EQ(rows[0].methods.size(), 3u);
  EXPECT_EQ(rows[0].methods[2].method, "compliant (worm)");
  // One study: names unchanged.
  EXPECT_EQ(conditionsOfStudies({{"only", study({"compliant"})}})[0].condition.factors[1].second, "compliant");
}

TEST(Comparison, McNemarExactTestMatchesTheBinomialTail) {
  // 19 pairs gained, 14 lost: 2 P(X <= 14), X ~ Bin(33, 1/2) = 0.48685 (R: binom.test(14, 33)).
  EXPECT_NEAR(mcnemarExactTwoSided(14, 19), 0.486850, 1e-6);
  EXPECT_NEAR(mcnemarExactTwoSided(19, 14), 0.486850, 1e-6);
  EXPECT_NEAR(mcnemarExactTwoSided(0, 6), 0.03125, 1e-12);  // 2 / 2^6
  EXPECT_NEAR(mcnemarExactTwoSided(1, 9), 22.0 / 1024.0, 1e-12);  // 2 (1 + 10) / 2^10
  EXPECT_DOUBLE_EQ(mcnemarExactTwoSided(5, 5), 1.0);
  EXPECT_DOUBLE_EQ(mcnemarExactTwoSided(0, 0), 1.0);
  EXPECT_TRUE(std::isnan(mcnemarExactTwoSided(-1, 2)));
}

// Methods are paired trial by trial where their trials share seeds (common random numbers); a
// trial whose seed the first method did not run is not paired, and summaries without per-trial
// outcomes (written before they were recorded) give no paired test. The outcomes survive
// summary.json.
TEST(Comparison, TrialsWithTheSameSeedArePairedForMcNemar) {
  auto cond = [](const std::string& method, const std::vector<TrialOutcome>& outcomes) {
    ConditionSummary c;
    c.condition.id = "pen-" + method;
    c.condition.factors = {{"object", "pen"}, {"preshape", "cup"}, {"perception", "p"}, {"method", method}};
    c.outcomes = outcomes;
    c.trials = static_cast<int>(outcomes.size());
    for (const TrialOutcome& o : outcomes) c.successes += o.success ? 1 : 0;
    for (const TrialOutcome& o : outcomes)
      if (!o.success) ++c.failures["missed"];
    c.success_rate = static_cast<double>(c.successes) / c.trials;
    c.ci95 = wilsonInterval(c.successes, c.trials);
    return c;
  };
  // Seeds 11..16 in both; b's seed 99 has no partner. b gains on 12, 13, 14, 15 and loses 16.
  const ConditionSummary a = cond("a", {{0, 11, true}, {1, 12, false}, {2, 13, false}, {3, 14, false}, {4, 15, false}, {5, 16, true}});
  const ConditionSummary b = cond("b", {{0, 11, true}, {1, 12, true}, {2, 13, true}, {3, 14, true}, {4, 15, true}, {5, 16, false}, {6, 99, true}});
  ConditionSummary old = b;
  old.condition.factors.back().second = "old";
  old.outcomes.clear();
  StudySummary summary;
  summary.study = "paired";
  summary.seed = 3;
  summary.descriptor_sha256 = "x";
  summary.conditions = {a, b, old};
  const std::string path = ::testing::TempDir() + "grasplab_paired_summary.json";
  {
    std::ofstream out(path);
    out << summaryJson(summary);
  }
  const StudySummary loaded = loadSummaryJson(path);
  ASSERT_EQ(loaded.conditions.size(), 3u);
  EXPECT_EQ(loaded.conditions[1].outcomes.size(), 7u);
  EXPECT_EQ(loaded.conditions[1].outcomes[6].seed, 99u);
  const auto rows = compareMethods(loaded.conditions);
  ASSERT_EQ(rows.size(), 1u);
  ASSERT_EQ(rows[0].methods.size(), 3u);
  const MethodResult& mb = rows[0].methods[1];
  EXPECT_EQ(mb.pairs, 6);
  EXPECT_EQ(mb.gained, 4);
  EXPECT_EQ(mb.lost, 1);
  EXPECT_NEAR(mb.mcnemar_p, mcnemarExactTwoSided(1, 4), 1e-12);
  EXPECT_EQ(rows[0].methods[2].pairs, 0);
  EXPECT_TRUE(std::isnan(rows[0].methods[2].mcnemar_p));
  const std::string table = comparisonTable(rows);
  EXPECT_NE(table.find("6 (+4/-1)"), std::string::npos) << table;
  EXPECT_NE(table.find("McNemar p"), std::string::npos) << table;
  // A seed that is not a decimal number is bad input naming the file.
  {
    std::string text = summaryJson(summary);
    const std::string seed = "\"seed\": \"99\"";
    ASSERT_NE(text.find(seed), std::string::npos);
    text.replace(text.find(seed), seed.size(), "\"seed\": \"ninety-nine\"");
    std::ofstream(path) << text;
  }
  try {
    loadSummaryJson(path);
    ADD_FAILURE() << "a malformed seed was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace grasplab

namespace grasplab {
namespace {

// The launch keeps the pre-shaped hand above the perceived object (launch.clearance_m): asked
// for fingertip centres at the table top (hover 0, the pads 9 mm into it), the launch rises until
// the hand's lowest point is 5 mm over the Maglite's 56 mm head, and the landing goes on from
// there. With the clearance off, the study is refused at set-up: every launch starts in the table.
double sampleNamed(const TrialRecord& r, const std::string& name) {
  for (const auto& [key, value] : r.samples)
    if (key == name) return value;
  return std::nan("");
}

// The set-up's reach check: a table so far that the launch over the middle of the placement is
// out of the arm's reach refuses the study, naming the object; one where only the far corners
// are out of reach runs, with a note saying so, and the trials placed there are plan_failed.
TEST(Launch, AStudyWhoseLaunchesAreOutOfReachIsRefusedAndOnePartlyOutOfReachNoted) {
  auto descriptor = [](double table_x) {
    return "[study]\nname = \"reach\"\ntrials_per_condition = 1\n[scene]\ntable_position_m = [" + std::to_string(table_x) +
           ", 0.0, 0.10]\n[objects.pen]\nasset = \"objects/pen.urdf\"\ncenter_m = [-0.19, 0.0]\nhalf_size_m = [0.08, 0.08]\n"
           "[preshapes.cup]\n[methods.landing]\nsteps = [{ plugin = \"compliant_landing\", role = \"landing\" }]\n";
  };
  const PluginRegistry plugins({GRASPLAB_BUILT_PLUGIN_DIR});
  auto compile = [&](double table_x) {
    ExperimentSpec spec = parseExperiment(descriptor(table_x), "reach.toml");
    spec.asset_directory = test::assetPath("");
    return compileStudy(spec, plugins);
  };
  auto reachNotes = [](const CompiledStudy& study) {
    int n = 0;
    for (const std::string& note : study.notes) n += note.find("of the placement rectangle's 4 corners") != std::string::npos;
    return n;
  };
  EXPECT_EQ(reachNotes(compile(0.75)), 0) << "the shipped layout is within reach everywhere";
  const CompiledStudy partly = compile(1.0);
  EXPECT_EQ(reachNotes(partly), 1);
  try {
    (void)compile(1.15);
    ADD_FAILURE() << "a study whose every launch is out of reach was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("reach.toml:6:1: objects.pen: with pre-shape 'cup' the launch above the middle of the placement"), std::string::npos) << what;
    EXPECT_NE(what.find("the palm pose is out of reach"), std::string::npos) << what;
  }
}

// A table from elsewhere (tests/data/tables/ros_table.urdf: no <grasplab><support_surface>, its
// top 0.72 m above its floor frame) is used through its computed top: the study notes it, and
// placed so that its top is where the shipped table's is, the fingers land on it.
TEST(Study, ATableWithoutASupportSurfaceIsUsedThroughItsComputedTop) {
  const std::string text = "[study]\nname = \"ros_table\"\ntrials_per_condition = 1\n[scene]\ntable = \"ros_table.urdf\""
                           "\ntable_position_m = [0.65, 0.0, -0.62]\n[objects.maglite]\nasset = \"objects/maglite.urdf\"\n"
                           "[preshapes.cup]\n[methods.landing]\nsteps = [{ plugin = \"compliant_landing\", role = \"landing\" }]\n";
  // The descriptor as if beside the table's URDF: assets are found there too.
  ExperimentSpec spec = parseExperiment(text, test::dataPath("data/tables/ros_table.toml"));
  spec.asset_directory = test::assetPath("");
  const CompiledStudy study = compileStudy(spec, PluginRegistry({GRASPLAB_BUILT_PLUGIN_DIR}));
  ASSERT_EQ(study.table->support_surfaces.size(), 1u);
  EXPECT_NEAR(study.table->support_surfaces[0].point.z(), 0.72, 1e-9);
  int noted = 0;
  for (const std::string& note : study.notes) noted += note.find("its top computed from its collision geometry: at z = 0.72 m, spanning 1.2 x 0.8 m along x and y, centred at (0.1, 0) m") != std::string::npos;
  EXPECT_EQ(noted, 1);
  const TrialRecord r = runTrial(study, expandConditions(study).front(), 0);
  EXPECT_EQ(r.outcome, "success") << r.reason;
  EXPECT_EQ(r.touch_order.size(), 5u) << "all three fingers touched the table: " << r.touch_order;
}

TEST(Launch, RisesUntilTheHandIsClearOfThePerceivedObject) {
  const char* text = R"toml(
[study]
name = "launch_clearance"
trials_per_condition = 1
[launch]
hover_m = 0.0
[objects.maglite]
asset = "objects/maglite.urdf"
[preshapes.cup]
[methods.landing]
steps = [{ plugin = "compliant_landing", role = "landing", time_budget_s = 6 }]
)toml";
  ExperimentSpec spec = parseExperiment(text, "launch_clearance.toml");
  spec.asset_directory = test::assetPath("");
  const PluginRegistry plugins({GRASPLAB_BUILT_PLUGIN_DIR});
  const CompiledStudy study = compileStudy(spec, plugins);
  const TrialRecord risen = runTrial(study, expandConditions(study).front(), 0);
  const double rise = sampleNamed(risen, "launch_rise_m");
  // The pads' lowest points 9 mm into the table: 9 + 57.7 (the head's top, tilted) + 5 mm short.
  EXPECT_NEAR(rise, 0.0717, 0.002) << "the launch should have risen over the head";
  EXPECT_LE(rise, spec.launch.max_rise_m + 1e-9);
  EXPECT_NE(risen.failed_step, "launch") << risen.reason;
  EXPECT_EQ(risen.outcome, "success") << risen.reason;

  // Without the clearance every launch would put the pads into the table: the study is refused
  // before any trial (the set-up's launch check, naming the object and the pre-shape).
  spec.launch.clearance_m = 0.0;
  try {
    (void)compileStudy(spec, plugins);
    ADD_FAILURE() << "a study whose every launch starts inside the table was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("objects.maglite: with pre-shape 'cup' the launch above the middle of the placement"), std::string::npos) << what;
    EXPECT_NE(what.find("the robot would start inside 'table'"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace grasplab

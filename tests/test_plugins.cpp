// The plugin host: discovery, ABI checks, parameter validation, and broken plugins.
#include <gtest/gtest.h>

#include <array>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "scene_support.hpp"

namespace grasplab {
namespace {

TEST(PluginRegistry, FindsTheBuiltPrimitivesWithTheirParameters) {
  PluginRegistry registry({GRASPLAB_BUILT_PLUGIN_DIR});
  auto landing = registry.find("compliant_landing");
  ASSERT_TRUE(landing) << "compliant_landing not found in " << GRASPLAB_BUILT_PLUGIN_DIR;
  const PluginDescription& d = landing->description();
  EXPECT_FALSE(d.version.empty());
  bool has_threshold = false;
  for (const PluginParameter& p : d.parameters) {
    EXPECT_FALSE(p.description.empty()) << p.name;
    EXPECT_LE(p.min_value, p.default_value) << p.name;
    EXPECT_GE(p.max_value, p.default_value) << p.name;
    if (p.name == "strain_threshold_counts") has_threshold = p.default_value == 50.0 && p.unit == "counts";
  }
  EXPECT_TRUE(has_threshold) << "the paper's strain threshold of 50 counts";
  EXPECT_TRUE(d.sensor_channels & GRASPLAB_SENSE_STRAIN);
  EXPECT_FALSE(d.sensor_channels & GRASPLAB_SENSE_GROUND_TRUTH);
}

TEST(PluginRegistry, RefusesWrongAbiVersionAndWrongSizeNamingLibraryAndVersions) {
  PluginRegistry registry({GRASPLAB_TEST_PLUGIN_DIR});
  EXPECT_FALSE(registry.find("broken_wrong_abi"));
  EXPECT_FALSE(registry.find("broken_wrong_size"));
  bool abi = false, size = false;
  for (const std::string& r : registry.refused()) {
    if (r.find("grasplab_broken_wrong_abi.so") != std::string::npos && r.find("version 99") != std::string::npos &&
        r.find("version " + std::to_string(GRASPLAB_PLUGIN_ABI_VERSION)) != std::string::npos)
      abi = true;
    if (r.find("grasplab_broken_wrong_size.so") != std::string::npos && r.find("sizes") != std::string::npos) size = true;
  }
  EXPECT_TRUE(abi) << "no refusal naming the library and both ABI versions";
  EXPECT_TRUE(size) << "no refusal naming the library and the sizes";
  // The well-formed broken plugins load (their faults show when they run).
  EXPECT_TRUE(registry.find("broken_throws_in_update"));
  EXPECT_TRUE(registry.find("broken_nan_command"));
  EXPECT_TRUE(registry.find("broken_never_finishes"));
  EXPECT_THROW(PluginLibrary::open(std::string(GRASPLAB_TEST_PLUGIN_DIR) + "/grasplab_broken_wrong_abi.so"), PluginError);
}

TEST(PluginParameters, UnknownNamesWrongTypesAndRangesAreAllReported) {
  PluginRegistry registry({GRASPLAB_TEST_PLUGIN_DIR});
  auto lib = registry.find("broken_never_finishes");
  ASSERT_TRUE(lib);
  std::vector<std::string> problems;
  const auto values = resolveParameters(lib->description(),
                                        {{"sped_mps", ParameterValue::of(0.1)},
                                         {"mode", ParameterValue::of(std::string("envelop"))}},
                                        problems);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("did you mean 'speed_mps'"), std::string::npos) << problems[0];
  EXPECT_DOUBLE_EQ(values[1], 1.0) << "envelop is choice 1";
  problems.clear();
  resolveParameters(lib->description(),
                    {{"speed_mps", ParameterValue::of(5.0)}, {"mode", ParameterValue::of(std::string("grab"))}}, problems);
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_NE(problems[1].find("outside [0, 1]"), std::string::npos) << problems[1];
  EXPECT_NE(problems[0].find("unknown choice 'grab'"), std::string::npos) << problems[0];
}

PrimitiveOutcome runBroken(const std::string& name, double budget_s, test::TableScene& scene,
                           const std::function<bool()>& stop_when = {}) {
  PluginRegistry registry({GRASPLAB_TEST_PLUGIN_DIR});
  auto lib = registry.find(name);
  EXPECT_TRUE(lib) << name;
  std::vector<std::string> problems;
  PrimitiveInstance instance(lib, resolveParameters(lib->description(), {}, problems));
  return runPrimitive(*scene.session, instance, budget_s, {}, stop_when);
}

PrimitiveOutcome runBroken(const std::string& name, double budget_s) {
  test::TableScene scene;
  return runBroken(name, budget_s, scene);
}

TEST(BrokenPlugins, AThrowingUpdateIsAPluginErrorNotACrash) {
  const PrimitiveOutcome o = runBroken("broken_throws_in_update", 1.0);
  EXPECT_EQ(o.outcome, "plugin_error");
  EXPECT_NE(o.reason.find("deliberate failure"), std::string::npos) << o.reason;
  // A reason of about 230 characters arrives whole (ABI 5; ABI 4 cut it at 63).
  EXPECT_NE(o.reason.find("end of reason"), std::string::npos) << o.reason;
}

TEST(BrokenPlugins, ANanCommandIsAPluginError) {
  const PrimitiveOutcome o = runBroken("broken_nan_command", 1.0);
  EXPECT_EQ(o.outcome, "plugin_error");
  EXPECT_NE(o.reason.find("NaN"), std::string::npos) << o.reason;
}

TEST(BrokenPlugins, APrimitiveThatNeverFinishesEndsAtItsTimeBudget) {
  const PrimitiveOutcome o = runBroken("broken_never_finishes", 0.5);
  EXPECT_EQ(o.outcome, "timeout");
  EXPECT_NEAR(o.duration_s, 0.5, 0.01);
}

TEST(PluginHost, AStopConditionEndsThePrimitiveBeforeItsBudget) {
  // The trial's judge stops a primitive once the object has fallen off the table (there is no
  // floor; the fall would otherwise run on until the blow-up check calls it a sim_error).
  test::TableScene scene;
  int cycles = 0;
  const PrimitiveOutcome o = runBroken("broken_never_finishes", 5.0, scene, [&] { return ++cycles >= 100; });
  EXPECT_EQ(o.outcome, "stopped");
  EXPECT_EQ(cycles, 100);
  EXPECT_NEAR(o.duration_s, 100 * scene.session->params().control_period_s, 1e-9);
}

TEST(PluginHost, TheCommandThatComesWithSucceededIsApplied) {
  // A grasp's last cycle stops its last finger and sets its squeeze; the next primitive starts
  // from that (it was dropped before 2026-12-16, which left a thumb at its closing torque).
  test::TableScene scene;
  const PrimitiveOutcome o = runBroken("broken_finishes_at_once", 1.0, scene);
  ASSERT_EQ(o.outcome, "succeeded");
  EXPECT_EQ(o.duration_s, 0.0);
  EXPECT_DOUBLE_EQ(scene.session->fingers().target(0), 0.5);
  EXPECT_DOUBLE_EQ(scene.session->fingers().target(1), 0.6);
  EXPECT_DOUBLE_EQ(scene.session->fingers().target(2), 0.7);
}

// compliant_grasp on synthetic sensor frames (no physics): every finger at 1.0 rad with its gauge
// at 2000 counts, 300 control cycles of 2 ms in which `finger1` sets finger 1's strain and stuck
// flag for the cycle; returns the last command. finger1TargetAfter: finger 1's motor target (rad)
// in it, 1.03 while it closes by waypoints (the others never reach theirs, so the waypoints do not
// advance), 1.6 once it squeezes.
// A compliant_grasp started on that synthetic frame (every finger at 1.0 rad, 2000 counts).
std::unique_ptr<PrimitiveInstance> startedGrasp(const std::map<std::string, ParameterValue>& parameters, grasplab_sensor_frame& frame) {
  auto grasp = test::makePrimitive("compliant_grasp", parameters);
  frame = grasplab_sensor_frame{};
  frame.struct_size = sizeof(frame);
  for (int f = 0; f < 3; ++f) frame.strain_counts[f] = 2000, frame.finger_inner_rad[f] = frame.finger_motor_rad[f] = 1.0;
  std::string error;
  EXPECT_TRUE(grasp->start(frame, error)) << error;
  return grasp;
}

grasplab_command lastCommandAfter(const std::map<std::string, ParameterValue>& parameters,
                                  const std::function<void(int cycle, grasplab_sensor_frame& frame)>& finger1) {
  grasplab_sensor_frame frame;
  auto grasp = startedGrasp(parameters, frame);
  const double dt = 0.002;
  grasplab_command last{};
  for (int cycle = 0; cycle < 300; ++cycle) {
    frame.time_s = cycle * dt;
    finger1(cycle, frame);
    const PrimitiveStep step = grasp->update(frame, dt);
    EXPECT_EQ(step.code, GRASPLAB_RUNNING);
    last = step.command;
  }
  return last;
}

double finger1TargetAfter(const std::map<std::string, ParameterValue>& parameters,
                          const std::function<void(int cycle, grasplab_sensor_frame& frame)>& finger1) {
  return lastCommandAfter(parameters, finger1).finger_target_rad[0];
}

// contact_persist_s: a strain spike shorter than it does not stop a finger (a tip that starts to
// slide on the table spikes its gauge for a few cycles, traced 2026-12-17); strain that stays past
// the threshold that long does.
TEST(CompliantGraspContact, AStrainSpikeShorterThanContactPersistDoesNotStopAFinger) {
  auto targetAfter = [](double persist_s, int spike_cycles) {
    return finger1TargetAfter({{"contact_persist_s", ParameterValue::of(persist_s)}}, [&](int cycle, grasplab_sensor_frame& frame) {
      // 500 counts up (the default threshold is 400) from 0.3 s for spike_cycles.
      frame.strain_counts[0] = cycle >= 150 && cycle < 150 + spike_cycles ? 2500 : 2000;
    });
  };
  EXPECT_NEAR(targetAfter(0.0, 5), 1.6, 1e-9) << "without persistence a 10 ms spike counts as the object";
  EXPECT_NEAR(targetAfter(0.05, 5), 1.03, 1e-9) << "a 10 ms spike is not the object with 50 ms persistence";
  EXPECT_NEAR(targetAfter(0.05, 40), 1.6, 1e-9) << "80 ms past the threshold is the object";
}

// blocked_contact_counts: a blocked finger (its controller's stuck flag) whose strain is that far
// off its reference, below the threshold, is on the object (a closing torque under the breakaway
// presses an object with a few hundred counts; the table's hold on a tip gives tens).
TEST(CompliantGraspContact, ABlockedFingerWithStrainPastBlockedContactCountsStopsOnTheObject) {
  auto targetAfter = [](double blocked_counts, int strain_change) {
    return finger1TargetAfter({{"blocked_contact_counts", ParameterValue::of(blocked_counts)}}, [&](int cycle, grasplab_sensor_frame& frame) {
      const bool blocked = cycle >= 150;  // from 0.3 s
      frame.finger_stuck[0] = blocked ? 1 : 0;
      frame.strain_counts[0] = 2000 + (blocked ? strain_change : 0);
    });
  };
  EXPECT_NEAR(targetAfter(0.0, 250), 1.03, 1e-9) << "off: a blocked finger below the threshold waits";
  EXPECT_NEAR(targetAfter(200.0, 250), 1.6, 1e-9) << "blocked with 250 counts is on the object";
  EXPECT_NEAR(targetAfter(200.0, -250), 1.6, 1e-9) << "either direction (the default contact_direction)";
  EXPECT_NEAR(targetAfter(200.0, 100), 1.03, 1e-9) << "blocked with the table's few tens of counts is not the object";
}

// stuck_relief_n: while a finger not yet on the object is stuck (held on the surface), the push on
// the surface is lower by it: with no force at the wrist the hand moves down more slowly.
TEST(CompliantGraspContact, AStuckFingerNotOnTheObjectEasesThePush) {
  auto descentAfter = [](double relief_n, bool stuck) {
    return lastCommandAfter({{"stuck_relief_n", ParameterValue::of(relief_n)}}, [&](int cycle, grasplab_sensor_frame& frame) {
             frame.finger_stuck[0] = stuck && cycle >= 150 ? 1 : 0;  // stuck from 0.3 s, no strain
           }).twist_linear_mps[2];
  };
  // v = K_fp * deadband(F_t - f_n): 0.004 m/s/N * (4 N - 0.5 N) without the relief, (1 N - 0.5 N) with 3 N.
  EXPECT_NEAR(descentAfter(0.0, true), 0.014, 1e-9);
  EXPECT_NEAR(descentAfter(3.0, true), 0.002, 1e-9);
  EXPECT_NEAR(descentAfter(3.0, false), 0.014, 1e-9) << "no stuck finger, no relief";
}

// last_finger: the finger whose touch completes the pinch (here the thumb, touching at 0.4 s after
// fingers 1 and 2 at 0.2 s) holds at its last waypoint at the closing torque (hold), keeps a
// target squeeze_rad past its contact at the closing torque (press), or squeezes at the grasp
// torque like the others (squeeze). Returns the thumb's target (rad) and torque ceiling (N m) in
// the command that comes with `succeeded`.
std::pair<double, double> thumbAtTheEndOfThePinch(const std::string& last_finger) {
  grasplab_sensor_frame frame;
  auto grasp = startedGrasp({{"last_finger", ParameterValue::of(last_finger)}}, frame);
  const double dt = 0.002;
  for (int cycle = 0; cycle < 400; ++cycle) {
    frame.time_s = cycle * dt;
    for (int f = 0; f < 3; ++f) frame.strain_counts[f] = cycle >= (f < 2 ? 100 : 200) ? 2500 : 2000;
    const PrimitiveStep step = grasp->update(frame, dt);
    if (step.code == GRASPLAB_SUCCEEDED) {
      EXPECT_GE(cycle, 200) << "the pinch ended before the thumb touched";
      return {step.command.finger_target_rad[2], step.command.finger_torque_limit_nm[2]};
    }
    EXPECT_EQ(step.code, GRASPLAB_RUNNING);
  }
  ADD_FAILURE() << "the pinch did not end";
  return {0.0, 0.0};
}

TEST(CompliantGraspContact, TheFingerThatCompletesThePinchHoldsPressesOrSqueezes) {
  // Defaults: squeeze_rad 0.6, closing torque 0.45 N m, grasp torque 0.7 N m; the thumb's motor
  // stays at 1.0 rad and its last waypoint was 1.03.
  const auto hold = thumbAtTheEndOfThePinch("hold");
  EXPECT_NEAR(hold.first, 1.03, 1e-9);
  EXPECT_NEAR(hold.second, 0.45, 1e-9);
  const auto press = thumbAtTheEndOfThePinch("press");
  EXPECT_NEAR(press.first, 1.6, 1e-9);
  EXPECT_NEAR(press.second, 0.45, 1e-9);
  const auto squeeze = thumbAtTheEndOfThePinch("squeeze");
  EXPECT_NEAR(squeeze.first, 1.6, 1e-9);
  EXPECT_NEAR(squeeze.second, 0.7, 1e-9);
}

// compliant_release's ease_backoff_radps, on synthetic frames: the hand pushed on the surface
// (contact), every finger at 1.5 rad; the thumb presses on the object while its target is above
// 1.3 rad (its gauge 4000 counts per rad below 2000 there, steady at 2000 below), fingers 1 and 2
// press on nothing; each motor follows its target at once. Returns each finger's target (rad)
// 0.4 s in, inside the 0.5 s easing.
std::array<double, 3> releaseTargetsWhileEasing(double backoff_radps, bool thumb_blocked = false) {
  auto release = test::makePrimitive("compliant_release", {{"ease_backoff_radps", ParameterValue::of(backoff_radps)}});
  grasplab_sensor_frame frame{};
  frame.struct_size = sizeof(frame);
  frame.palm_orientation_xyzw[3] = frame.sensor_in_palm_xyzw[3] = frame.object_orientation_xyzw[3] = 1.0;
  frame.surface_normal[2] = 1.0;
  for (int f = 0; f < 3; ++f) frame.strain_counts[f] = 2000, frame.finger_inner_rad[f] = frame.finger_motor_rad[f] = 1.5;
  std::string error;
  EXPECT_TRUE(release->start(frame, error)) << error;
  const double dt = 0.002;
  std::array<double, 3> targets{1.5, 1.5, 1.5};  // where the fingers are until the first targets
  for (int cycle = 1; cycle <= 200; ++cycle) {
    frame.time_s = cycle * dt;
    frame.wrist_force_n[2] = -10.0;  // 10 N along the release's direction (palm -z): the surface
    const PrimitiveStep step = release->update(frame, dt);
    EXPECT_EQ(step.code, GRASPLAB_RUNNING);
    if (step.command.flags & GRASPLAB_COMMAND_FINGER_TARGETS)
      for (int f = 0; f < 3; ++f) targets[static_cast<std::size_t>(f)] = step.command.finger_target_rad[f];
    // The motors follow their targets; the thumb's gauge shows its press.
    for (int f = 0; f < 3; ++f) frame.finger_motor_rad[f] = targets[static_cast<std::size_t>(f)];
    if (thumb_blocked) frame.finger_motor_rad[2] = 1.5;  // held where it is: pressing, steady
    frame.strain_counts[2] = 2000 - static_cast<int>(4000.0 * std::max(0.0, frame.finger_motor_rad[2] - 1.3));
  }
  return targets;
}

TEST(CompliantReleaseEasing, ABackingOffFingerStopsWhereItsGaugeHoldsSteady) {
  // Off (the default): the easing's targets stay loosen_squeeze_rad (0.05) past the fingers.
  const auto off = releaseTargetsWhileEasing(0.0);
  for (double t : off) EXPECT_NEAR(t, 1.55, 1e-9);
  // 1 rad/s: fingers 1 and 2, steady from the start, stop after the first 0.1 s window (0.1 rad
  // back from 1.55); the thumb backs off until its press is gone (1.3 rad, about 0.25 s) and at
  // most two windows more (the window in which the press ends still shows a change).
  const auto on = releaseTargetsWhileEasing(1.0);
  EXPECT_NEAR(on[0], 1.45, 0.01);
  EXPECT_NEAR(on[1], 1.45, 0.01);
  EXPECT_LT(on[2], 1.3 + 1e-9) << "the thumb still presses";
  EXPECT_GT(on[2], 1.3 - 2 * 1.0 * 0.1 - 0.01) << "the thumb backed off past its steady windows";
  // A thumb whose motor does not follow is blocked, not free: its steady gauge does not end its
  // back-off (about 0.38 s of it by 0.4 s).
  const auto blocked = releaseTargetsWhileEasing(1.0, true);
  EXPECT_LT(blocked[2], 1.55 - 0.3);
}

}  // namespace
}  // namespace grasplab

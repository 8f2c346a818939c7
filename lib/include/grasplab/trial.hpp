// One trial of a study: a fresh world built from models compiled once per study, the object
// placed and the scene perceived from the trial's own seed, the hand launched, the method's
// primitives run, and the outcome judged on ground truth.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "grasplab/experiment.hpp"
#include "grasplab/grasp_planner.hpp"
#include "grasplab/materials.hpp"
#include "grasplab/model.hpp"
#include "grasplab/plugin_host.hpp"
#include "grasplab/solver_work.hpp"

namespace grasplab {

// A study with everything loaded and checked: models parsed once, plugins found and their
// parameters resolved. Immutable and shared by every trial (and every thread).
struct CompiledStudy {
  struct Step {
    StepSpec spec;
    std::shared_ptr<PluginLibrary> plugin;
    std::vector<double> parameter_values;  // in the plugin's declaration order
  };
  ExperimentSpec spec;
  std::string asset_directory;
  MaterialTable materials;
  std::shared_ptr<const RobotModel> robot, table;
  std::vector<std::shared_ptr<const RobotModel>> objects;  // parallel to spec.objects
  // Per object (parallel to objects): the chance of each of its natural poses when they are drawn
  // by chance (natural_poses = "by_chance"), else empty (drawn uniformly from spec's indices).
  std::vector<std::vector<double>> natural_pose_chances;
  std::vector<PerceptionErrorSpec> perception;             // spec.perception, or one level "exact"
  std::vector<std::vector<Step>> methods;                  // parallel to spec.methods
  // The geometric grasp planner per object (parallel to objects; empty when the robot is not a
  // hand it can model). Trials offer it on their perceived scene to plugins that declare
  // GRASPLAB_SENSE_GRASP_PLANNER, and use its hand and object geometry to keep the launch above
  // the perceived object (launch.clearance_m).
  std::vector<std::shared_ptr<const GeometricGraspPlanner>> planners;
  // What compiling decided that the descriptor did not say (for example the resting poses
  // computed for an object whose URDF declares none), one line each, for `validate` and `run`.
  std::vector<std::string> notes;
};

// Loads and checks everything; throws InputError listing every problem (file and location).
CompiledStudy compileStudy(const ExperimentSpec& spec, const PluginRegistry& plugins);

// One cell of the crossed factors.
struct Condition {
  int index = 0;
  std::string id;  // "object=maglite,preshape=cup,perception=table1,method=compliant"
  int object = 0, preshape = 0, perception = 0, method = 0;  // indices into the compiled study
  int trials = 0;
  std::vector<std::pair<std::string, std::string>> factors;  // name -> level, in factor order
};

// Object x preshape x perception x method, each over its factor levels (all entries when the
// factor is not given).
std::vector<Condition> expandConditions(const CompiledStudy& study);

// The natural pose a placement draw u in [0, 1) picks: one of `indices` uniformly when `chances`
// is empty, else pose k with chance chances[k] (CompiledStudy::natural_pose_chances).
int chooseNaturalPose(const std::vector<int>& indices, const std::vector<double>& chances, double u);

// The seed of trial `trial_index` under `condition`. It depends on the study seed, the
// condition's factors except the method, and the index, so that every method sees the same
// placement, perception and sensor noise for the same trial (common random numbers).
std::uint64_t trialSeed(const CompiledStudy& study, const Condition& condition, int trial_index);

// What a trial produced. Forces in N, lengths in m, times in s.
struct TrialRecord {
  std::string condition_id;
  int trial_index = 0;
  std::uint64_t seed = 0;
  std::string outcome;       // "success" or a failure class (see README)
  std::string reason;        // free text for failures
  std::string failed_step;   // plugin that ended the trial, "" when none
  // Ground truth, N: the largest per-finger normal force, summed over the finger's inner and outer
  // links (the name is older than the split below: it is the whole finger's, not the tip's).
  double peak_fingertip_force_n = 0.0;
  // Ground truth, N: the largest normal force on any finger's outer (distal) link, the one the
  // BH8-280's fingertip-force rating (15 N active) is about. NAN when read from results written
  // before it was recorded (2026-12-24).
  double peak_outer_link_force_n = 0.0;
  double peak_wrist_force_n = 0.0;      // |F - F_launch| of the wrist sensor reading
  double object_rise_m = 0.0;           // object centre-of-mass rise at the end of the lift (ground truth)
  double transport_error_m = NAN;       // horizontal lag of the object behind the carry
  double placement_error_m = NAN;       // horizontal, where released vs where carried
  double placement_tilt_rad = NAN;      // change of the long axis elevation over the trial
  // Ground truth: how far the object turned in the hand (rad) from the start of the lift step (the
  // grasp's end) to the end of its hold: the angle of the rotation of the object's root frame
  // expressed in the palm frame. NAN when the trial ended before the lift's hold.
  double in_hand_rotation_rad = NAN;
  std::string touch_order;              // e.g. "2,1,3" (fingers 1..3) from the landing's metrics
  std::vector<std::pair<std::string, double>> durations_s;  // per step, by plugin name
  // Per step, what it cost (benchmarks; not stored): wall seconds and Bullet's solver rows and sweeps.
  struct StepCost {
    std::string step;  // plugin name
    double wall_s = 0.0;
    SolverWork solver;
  };
  std::vector<StepCost> step_costs;
  std::vector<std::pair<std::string, double>> metrics;      // "plugin.metric" -> value
  std::vector<std::pair<std::string, double>> samples;      // what was drawn: placement, errors
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;             // not reproducible; excluded from comparisons
  double physics_wall_time_s = 0.0;     // of wall_time_s, inside Bullet's step (benchmarks); not stored
  std::int64_t physics_steps = 0;       // physics steps the trial took
  std::uint64_t final_state_hash = 0;   // World::stateHash() at the end of the trial
  std::vector<std::pair<double, std::uint64_t>> state_hashes;  // (world time, hash) at each step's end
};

// Ground truth, for traces: one contact point after the last physics step, between two bodies of
// the world (World::contacts), with the bodies' and links' names (they live as long as the
// trial's world, i.e. while the trace sink is called).
struct TraceContact {
  std::string_view body_a, link_a, body_b, link_b;  // body name in the world, model link name
  double position_world[3]{};     // m, world: the point on b
  double normal_on_b[3]{};        // unit, world, from b toward a
  double point_on_a_in_link[3]{};  // m, the point on a in link_a's URDF frame
  double point_on_b_in_link[3]{};  // m, the point on b in link_b's URDF frame
  double distance_m = 0.0;        // m; negative when penetrating
  double normal_force_n = 0.0;    // N, from the last step's normal impulse
};

// One control cycle, for traces. Commanded values in the palm frame; heights in the world.
struct TraceRow {
  double t = 0.0;                        // s since the first primitive started
  const char* primitive = "";
  double wrist_force[3]{};               // N, sensor frame
  int strain[3]{};                       // counts
  int contact[3]{};                      // ground truth: finger touches anything (0/1)
  double finger_force[3]{};              // ground truth: normal force on each finger's links, N
  double finger_object_force[3]{};       // ground truth: the part of finger_force from the object, N
  double finger_outer_force[3]{};        // ground truth: the part of finger_force on the outer (distal) link, N
  double palm_force = 0.0;               // ground truth: normal force on the palm link, N
  double hand_v[3]{}, hand_w[3]{};       // commanded palm twist, m/s and rad/s
  double finger_q[3]{};                  // inner joint angles, rad
  double finger_target[3]{};             // finger motor targets, rad in inner-joint units
  double finger_motor[3]{};              // finger motor positions, same units (> finger_q after a breakaway)
  int finger_reached[3]{}, finger_stuck[3]{}, finger_broken_away[3]{};  // finger controller flags
  double palm_height = 0.0;              // m above the true table top (palm origin)
  double object_x = 0.0, object_y = 0.0, object_z = 0.0;  // m, object centre of mass, world
  double object_q[4]{0, 0, 0, 1};        // object root link orientation, world, quaternion x, y, z, w
  double object_elevation_deg = 0.0;     // angle between the object's long axis and the true table
                                         // plane, deg (0 lying flat, 90 standing on end; unsigned)
  double palm_position[3]{};             // m, true palm origin, world
  double palm_q[4]{0, 0, 0, 1};          // true palm orientation, world, quaternion x, y, z, w
  double palm_tilt_deg = 0.0;            // angle between the palm's approach axis (palm z) and the true
                                         // table's downward normal, deg (0 palm facing straight down)
  // Bullet's constraint solver over the physics steps since the previous row, per step: its
  // Gauss-Seidel iterations (at PhysicsSettings::solver_iterations the solve hit its cap rather
  // than converging) and its rows (World::solverWork).
  double solver_iterations = 0.0;
  double solver_rows = 0.0;
  // Ground truth: every contact point now, gathered on the first call (only a sink that writes
  // contacts pays for it); callable during the sink call only. Empty: the row has none to give.
  std::function<const std::vector<TraceContact>&()> contacts;
};
using TraceSink = std::function<void(const TraceRow&)>;

// Runs one trial. Never throws for what happens inside the trial: plugin errors, timeouts and
// blow-ups become outcomes; a plugin that cannot be created or configured ends as plugin_error,
// any other exception (a world or controller that cannot be built or run) as sim_error, with
// the exception's message as the reason.
TrialRecord runTrial(const CompiledStudy& study, const Condition& condition, int trial_index, const TraceSink& trace = {});

// Every outcome a trial can have, "success" first.
const std::vector<std::string>& trialOutcomes();

}  // namespace grasplab

// An experiment (a study): what to run, as plain data. Parsed from a TOML descriptor
// (experiment_toml.hpp) or built in C++; the study runner (study.hpp) turns it into trials.
//
// Frames: "table frame" is the support surface's frame (origin on the table top, z its outward
// normal, x as close to the world x as the normal allows). Units SI; angles in radians (the TOML
// descriptor also accepts degrees in keys ending in _deg).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "grasplab/error.hpp"
#include "grasplab/finger_drive.hpp"
#include "grasplab/physics_settings.hpp"
#include "grasplab/plugin_host.hpp"
#include "grasplab/rig_names.hpp"

namespace grasplab {

// One scalar error source. The same model serves positions (a 2-D error in the table plane, in
// m) and angles (rad):
//   none     : no error.
//   gaussian : each component ~ N(0, sigma).
//   uniform  : uniform in the disk (2-D) or the interval [-max, max] (1-D).
//   ring     : magnitude uniform in [min, max], direction (2-D) or sign (1-D) uniform; the paper's
//              "1-2 cm and 5-10 deg" is a ring of [0.01, 0.02] m and [5, 10] deg.
struct ErrorModel {
  enum class Kind { none, gaussian, uniform, ring };
  Kind kind = Kind::none;
  double sigma = 0.0;  // gaussian: standard deviation (m or rad)
  double min = 0.0;    // ring: smallest magnitude (m or rad)
  double max = 0.0;    // uniform and ring: largest magnitude (m or rad)
  static ErrorModel gaussianOf(double s) { return {Kind::gaussian, s, 0.0, 0.0}; }
  static ErrorModel uniformOf(double m) { return {Kind::uniform, 0.0, 0.0, m}; }
  static ErrorModel ringOf(double lo, double hi) { return {Kind::ring, 0.0, lo, hi}; }
};

// A level of the perception factor: how wrong the robot's picture of the scene is.
struct PerceptionErrorSpec {
  // The point the object's perceived pose is turned about (object_yaw, object_tilt) before it is
  // moved by object_position: the object's centre of mass (all its links', joints at 0; the
  // default since 2026-12-24, session 38), so that an error means the same whatever point an
  // URDF puts its frame at; or its root link frame's origin (GraspLab before session 38: a 10 deg
  // yaw then also moved a Maglite modelled from its tail 2.3 cm at its centre of mass).
  enum class TurnAbout { centre_of_mass, link_origin };
  std::string name;
  ErrorModel object_position;  // m, in the table plane
  ErrorModel object_yaw;       // rad, about the table normal through the turn_about point
  ErrorModel object_tilt;      // rad, about a random horizontal axis through the turn_about point
  ErrorModel table_height;     // m, along the table normal
  ErrorModel encoder_bias;     // rad, per arm joint (a calibration error of the arm encoders)
  TurnAbout turn_about = TurnAbout::centre_of_mass;
  SourceLocation where;
};

// Where objects are put: a rectangle in the table frame and a yaw range.
struct PlacementSpec {
  std::array<double, 2> center_m{-0.19, 0.0};    // table frame, m
  std::array<double, 2> half_size_m{0.0, 0.0};   // uniform in center +- half_size, m
  std::array<double, 2> yaw_rad{0.0, 0.0};       // uniform in [lo, hi], rad, about the normal
};

struct ObjectSpec {
  std::string name;             // the level name in the object factor
  std::string asset;            // URDF path, relative to the asset directory (or absolute)
  std::vector<int> natural_poses{0};  // indices into the URDF's natural poses, chosen uniformly
  // natural_poses = "by_chance": every resting pose computed from the collision geometry, drawn
  // with its quasi-static chance (resting_poses.hpp); for a URDF that declares no natural pose.
  bool natural_poses_by_chance = false;
  // inertia = "from_geometry": the centre of mass and inertia of the object's collision geometry at
  // uniform density and its declared mass replace the URDF's (mass_properties.hpp); "urdf" (the
  // default) keeps them, and the study notes where they disagree with the geometry.
  bool inertia_from_geometry = false;
  PlacementSpec placement;
  int trials = 0;               // trials per condition for this object; 0: the study's number
  SourceLocation where;
};

struct PreshapeSpec {
  std::string name;
  double spread_rad = 0.0;
  std::array<double, 3> inner_rad{1.0, 1.0, 1.0};  // inner-joint angles per finger, rad
  SourceLocation where;
};

// How the hand is put at the grasp launch pose before the first primitive (paper Section V):
// centred above the perceived object's grasp frame, palm x along its x, the fingertip plane
// parallel to the perceived table at `hover_m`, optionally tilted.
struct LaunchSpec {
  double hover_m = 0.03;                 // fingertip-plane height above the perceived table, m
  std::array<double, 2> tilt_rad{0.0, 0.0};  // launch tilt magnitude, uniform in [lo, hi], rad,
                                         // about a random horizontal axis through the fingertips
  double settle_s = 0.2;                 // s held still at the launch pose before the first step
  // The pre-shaped hand at the launch has its lowest point at least `clearance_m` above the
  // perceived object's highest point (its model at the perceived pose): a lower launch rises along
  // the perceived table normal by what it is short, at most `max_rise_m`. 0 turns it off.
  double clearance_m = 0.005;            // m
  double max_rise_m = 0.10;              // m
  // Arm joints the launch IK starts from (rad); empty: the WAM's palm-down configuration.
  std::vector<double> arm_start_rad;
};

// One primitive in a method. `role` says what the runner checks after it: "landing", "grasp",
// "lift" (lift criteria), "release" (release criteria) or "other" (nothing).
struct StepSpec {
  std::string plugin;
  std::string role = "other";
  std::map<std::string, ParameterValue> parameters;
  double time_budget_s = 30.0;  // s of simulated time; beyond it the trial ends as `timeout`
  SourceLocation where;
};

struct MethodSpec {
  std::string name;
  std::vector<StepSpec> steps;
  SourceLocation where;
};

// When a trial is a success. Evaluated on ground truth, after the steps with the matching role.
struct SuccessSpec {
  double lift_height_m = 0.10;        // object rise after the lift step, m
  double hold_s = 0.5;                // s held still after the lift before the rise is checked again; the
                                      // object must touch the table nowhere during it (else `missed`)
  double transport_tolerance_m = 0.03;  // m; how far the object may lag the hand's carry (horizontal)
  double release_tolerance_m = 0.01;  // m; placement error, horizontal, against where it was carried
  double release_tilt_tolerance_rad = 5.0 * 3.14159265358979323846 / 180.0;  // rad; "upright where upright"
  bool finger_overload_fails = true;  // a strain overload event ends the trial as finger_overload
};

struct SceneSpec {
  std::string robot = "robots/wam7_bh280.urdf";
  std::string table = "scenes/table.urdf";
  std::array<double, 3> table_position_m{0.75, 0.0, 0.10};  // world, m
  double table_yaw_rad = 0.0;
  int support_surface = 0;      // index into the table's declared support surfaces
  std::string materials;        // contact material table (TOML); empty: the asset directory's
  RigNames rig;                 // the robot's parts by name ([scene.rig]; defaults: the shipped WAM + BH8-280)
};

// The factors crossed into conditions, in this order. A factor left empty takes every entry of
// its kind (every object, method, ...), so a study with one method needs no method factor.
struct FactorLevels {
  std::vector<std::string> object, preshape, perception, method;
  SourceLocation where;  // the [factors] table, for messages
};

struct ExperimentSpec {
  std::string name = "study";
  std::uint64_t seed = 1;
  int trials_per_condition = 10;
  std::string source_file;      // the descriptor path ("" when built in C++)
  std::string descriptor_text;  // the descriptor as read (stored with the results)
  std::string asset_directory;  // relative asset paths resolve here; "" : the default one
  // Directories holding ROS-style packages for package:// URIs in the assets (grasplab's
  // --package-path), searched before the asset directory, the descriptor's folder and
  // $GRASPLAB_PACKAGE_PATH.
  std::vector<std::string> package_path;
  PhysicsSettings physics;
  FingerControlParams hand;     // the finger drive: speeds, TorqueSwitch, worm gear ([hand])
  SceneSpec scene;
  std::vector<ObjectSpec> objects;
  std::vector<PreshapeSpec> preshapes;
  LaunchSpec launch;
  std::vector<PerceptionErrorSpec> perception;
  std::vector<MethodSpec> methods;
  SuccessSpec success;
  FactorLevels factors;
  bool grant_ground_truth = false;  // primitives see ground truth (results say so); default off
  // Where the descriptor wrote each table and key, by dotted path ("scene", "scene.robot",
  // "methods.m.steps[0].plugin"): checks made after parsing name the line of what they refuse.
  // Empty for a study built in C++.
  std::map<std::string, SourceLocation> key_locations;
};

// Checks what needs more than the file itself: every factor level names an entry, assets exist
// and load, every plugin is found and its parameters are valid. Appends every problem.
void validateExperiment(const ExperimentSpec& spec, const PluginRegistry& plugins, DiagnosticList& problems);

// The WAM's palm-down arm configuration used when LaunchSpec::arm_start_rad is empty (rad).
const std::vector<double>& wamPalmDownJoints();

}  // namespace grasplab

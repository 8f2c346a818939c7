// The geometric grasp-planner baseline (GraspIt!/OpenRAVE style): sample hand poses around the
// perceived object, close the fingers kinematically until each link touches the object model,
// reject candidates whose hand comes within a margin of the perceived table (or hits the object
// on the way in), reject those whose Ferrari-Canny epsilon is too small, and keep the one that
// lifts the object's weight best per newton of squeeze (or the largest epsilon: rank_by_lift).
//
// It plans on models and perceived poses only: the hand's links and joints from its URDF model,
// the object's convex collision pieces (the hulls of its meshes) from its URDF model, and a
// perceived table plane. Queries between the hand and the object use FCL (GJK distance between
// convex shapes, pairs whose bounding spheres are too far apart to be the nearest skipped, which
// leaves every result exact); the table is a plane, so clearances to it are computed exactly from each
// shape's lowest point. Sampling is a deterministic low-discrepancy (Halton) sequence, so a plan
// depends only on its inputs, never on a random stream or a thread.
//
// Frames: "world" is the frame the poses are given in (a trial passes the robot's world); the
// palm frame is the hand's control frame (origin on the palm surface, z along the palm normal
// toward the fingertips). Units SI; angles in rad.
#pragma once

#include <LinearMath/btTransform.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "grasplab/grasp_quality.hpp"
#include "grasplab/model.hpp"
#include "grasplab/rig.hpp"

namespace grasplab {

struct GraspPlannerParams {
  int samples = 6000;                // candidate hand poses tried
  double table_margin_m = 0.005;     // every hand link keeps at least this clearance from the table, m
  double friction = 1.0;             // Coulomb mu assumed by the quality measure (the rubber finger pads
                                     // on wood and plastic, assets/materials.toml)
  double min_quality = 0.01;         // candidates with epsilon at or below this are rejected
  double max_tilt_rad = 0.4;         // approach within this angle of straight down the table normal, rad
  double max_roll_rad = 3.141592653589793;    // palm x within +-this of the object's x (seen along the approach), rad
  double max_spread_rad = 3.141592653589793;  // spread sampled in [0, this], rad (the BH8-280's whole range)
  double axial_range_m = 0.06;       // grasp centre sampled within +-this along the object's x from its grasp site, m
                                     // (0.06: the best of five ranges measured, plugins/geometric_grasp/README.md)
  double standoff_max_m = 0.02;      // after approaching until contact, back off by a sampled [0, this], m
  double open_inner_min_rad = 0.6;   // inner-joint angle of the open hand on the approach, sampled
  double open_inner_max_rad = 1.4;   //   in [min, max] (0: flat hand; about 1.0: fingertips farthest along the palm normal), rad
  double approach_distance_m = 0.10; // the straight approach (pre-grasp to grasp) checked free, m
  double approach_clearance_m = 0.01;  // the open hand stays this far from the object on its approach, m
  double contact_tolerance_m = 0.001;  // a link within this of the object touches it, m
  int cone_edges = 8;                // edges of each linearized friction cone
  double max_object_penetration_m = 0.002;  // an object perceived deeper than this inside the table fails the plan, m
  // Ranking of the candidates that pass: false, by epsilon (GraspIt!'s default); true, by the lift
  // capacity (the upward force, against the table normal, the grasp applies per newton of summed
  // normal force: a task wrench, the object's weight), epsilon breaking ties.
  bool rank_by_lift = true;
  // Robustness to pose error (after Weisz and Allen, ICRA 2012, "pose error robust grasping"):
  // the `robust_candidates` best-ranked candidates are closed again, the hand where planned, on
  // the object moved by +-robust_offset_m along and across its axis (in the table plane) and
  // turned by +-robust_yaw_rad about the table normal through its grasp site (six poses); a pose
  // where the open hand intersects the object, a link comes near the table or the grasp has no
  // force closure scores 0, the others their lift capacity (or epsilon). The plan is the
  // candidate with the best mean over the nominal and the six poses (rounded to 0.01), its
  // nominal rank breaking ties. 0 candidates: off.
  // (1 cm and 5 deg: the middle of compliant_vs_geometric's perception errors; the scan and a
  // held-out check are in plugins/geometric_grasp/README.md.)
  int robust_candidates = 40;
  double robust_offset_m = 0.01;      // m
  double robust_yaw_rad = 0.087;      // rad (5 deg)
};

// A grasp: hand pose and joint values. Angles in rad.
struct PlannedGrasp {
  btTransform palm_world = btTransform::getIdentity();  // palm (control) frame in world
  double spread_rad = 0.0;
  double open_inner_rad = 0.0;               // the open hand's inner-joint angle on the approach
  std::array<double, 3> inner_rad{0, 0, 0};  // at first contact (the kinematic closing's end)
  std::array<double, 3> outer_rad{0, 0, 0};
  std::array<bool, 3> finger_touches{false, false, false};
  double quality = 0.0;                      // Ferrari-Canny epsilon (torques over the object radius)
  double lift_capacity = 0.0;                // upward force per newton of summed normal force (dimensionless)
  double table_clearance_m = 0.0;            // smallest hand-table clearance over approach and closing, m
  double robust_score = 0.0;                 // mean lift capacity (or epsilon) over the perturbed poses
                                             // (GraspPlannerParams::robust_candidates; 0 when off)
  std::vector<GraspContact> contacts;        // world frame; normals point into the object
};

struct GraspPlanResult {
  bool found = false;
  std::string reason;          // why nothing was found (empty when found)
  PlannedGrasp best;
  int candidates = 0;          // poses tried
  int near_table = 0;          // rejected: a link within the margin of the table (open, approach or closing)
  int hits_object = 0;         // rejected: the open hand or its approach intersects the object
  int low_quality = 0;         // rejected: epsilon <= min_quality (includes no force closure)
  int valid = 0;               // passed every check (the best of them is returned)
};

// Hand configuration for queries: spread and per-finger inner and outer joint angles (rad).
struct HandConfiguration {
  double spread_rad = 0.0;
  std::array<double, 3> inner_rad{0, 0, 0};
  std::array<double, 3> outer_rad{0, 0, 0};
};

class GeometricGraspPlanner {
 public:
  // `robot`: the hand (and arm) model; the planner uses the links rigidly attached to the hand
  // link and everything below it. `object`: the object model planned on. Both must outlive it.
  // Throws std::invalid_argument when `names` does not match the robot.
  GeometricGraspPlanner(const RobotModel& robot, const RobotModel& object, const RigNames& names = {});
  ~GeometricGraspPlanner();
  GeometricGraspPlanner(const GeometricGraspPlanner&) = delete;
  GeometricGraspPlanner& operator=(const GeometricGraspPlanner&) = delete;

  // Plans a grasp of the object at `object_world` (its root link frame) resting near the table
  // plane through `surface_point` with outward unit normal `surface_normal`. Thread safe.
  GraspPlanResult plan(const btTransform& object_world, const btVector3& surface_point, const btVector3& surface_normal,
                       const GraspPlannerParams& params) const;

  // Smallest signed clearance (m) between the hand's links and the plane: negative when a link
  // crosses it.
  double tableClearance(const btTransform& palm_world, const HandConfiguration& q, const btVector3& surface_point,
                        const btVector3& surface_normal) const;
  // Smallest distance (m) between the hand's links and the object at `object_world`; 0 or less
  // when they intersect.
  double objectDistance(const btTransform& palm_world, const HandConfiguration& q, const btTransform& object_world) const;
  // Height (m) of the object's highest point at `object_world` above the plane through `point`
  // with unit normal `normal`.
  double objectTop(const btTransform& object_world, const btVector3& point, const btVector3& normal) const;
  // The hand with the given spread and inner-joint angles (rad) and its outer links on the
  // model's coupling (the URDF mimic multiplier; 1/3 for the BH8-280).
  HandConfiguration coupledConfiguration(double spread_rad, const std::array<double, 3>& inner_rad) const;
  // Fingertip centres (the rig's tip frames) in the palm frame for a configuration, m.
  std::array<btVector3, 3> fingertipsInPalm(const HandConfiguration& q) const;
  // The object's grasp site in its root link frame (graspSiteInLink, scene.hpp).
  const btTransform& graspSite() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace grasplab

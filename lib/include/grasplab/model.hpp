// The compiled, immutable description of one URDF robot or object: links with inertia,
// collision geometry and contact material; joints with limits and mimic couplings. Built once
// (see urdf_loader.hpp) and shared read-only by every world that instantiates it.
//
// Frames: each link has its URDF link frame. A link's inertial frame is its principal-axes frame
// at the centre of mass, given in the link frame. All lengths in m, masses in kg, inertia in
// kg m^2, angles in rad.
#pragma once

#include <LinearMath/btMatrix3x3.h>
#include <LinearMath/btTransform.h>
#include <LinearMath/btVector3.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "grasplab/error.hpp"
#include "grasplab/materials.hpp"

namespace grasplab {

enum class JointType { Fixed, Revolute, Continuous, Prismatic };
const char* toString(JointType type);

enum class ShapeKind { Box, Cylinder, Sphere, ConvexHull };
const char* toString(ShapeKind kind);

// One convex collision primitive, in its link's URDF frame.
struct CollisionShape {
  ShapeKind kind = ShapeKind::Box;
  btTransform origin_in_link = btTransform::getIdentity();  // shape frame in the link frame
  btVector3 box_size{0, 0, 0};        // m, full extents (Box)
  double radius_m = 0.0;              // m (Cylinder, Sphere)
  double length_m = 0.0;              // m, along the shape's z (Cylinder)
  std::vector<btVector3> hull_points;  // m, shape frame; already shrunk by margin_m (ConvexHull)
  double margin_m = 0.0;              // m; collision margin the shape is built with
  std::string source;                 // the mesh file a hull came from, or "" for primitives
};

struct Inertial {
  // From a mass, a centre of mass and the inertia tensor about it (kg m^2), both in the link
  // frame: the tensor's principal axes as a right-handed frame.
  static Inertial fromTensor(double mass_kg, const btVector3& com, btMatrix3x3 tensor);

  double mass_kg = 0.0;
  btTransform principal_frame = btTransform::getIdentity();  // COM and principal axes, link frame
  btVector3 principal_moments{0, 0, 0};                      // kg m^2 about the principal axes
  // Index (0..2) of the principal axis of least moment: a body's long axis (the first on a tie).
  int leastMomentAxis() const {
    int k = 0;
    for (int i = 1; i < 3; ++i)
      if (principal_moments[i] < principal_moments[k]) k = i;
    return k;
  }
};

struct Link {
  std::string name;
  Inertial inertial;
  std::vector<CollisionShape> collisions;
  std::string contact_material = "default";  // name in the MaterialTable
  ContactOverrides contact_overrides;         // explicit values from the URDF <contact>
  ContactCoefficients contact;                // resolved coefficients (material + overrides)
  int parent_joint = -1;                      // index into RobotModel::joints, -1 for the root
  std::vector<int> child_joints;
  int source_line = 0;                        // line of <link> in the URDF
};

struct Mimic {
  int leader_joint = -1;     // index into RobotModel::joints
  double multiplier = 1.0;   // q_follower = multiplier * q_leader + offset
  double offset = 0.0;       // rad or m
};

struct Joint {
  std::string name;
  JointType type = JointType::Fixed;
  int parent_link = -1;                            // index into RobotModel::links
  int child_link = -1;
  btTransform origin = btTransform::getIdentity();  // joint frame in the parent link frame
  btVector3 axis{1, 0, 0};                         // unit, joint (= child link) frame
  bool has_limits = false;                         // revolute and prismatic
  double lower = 0.0, upper = 0.0;                 // rad or m
  double effort_limit = 0.0;                       // N m or N (0: not given)
  double velocity_limit = 0.0;                     // rad/s or m/s (0: not given)
  // From <dynamics>, applied by the world as a resistance toward rest: viscous damping
  // tau = -damping * qdot and Coulomb friction up to |tau| = friction (held still below it).
  double damping = 0.0;                            // N m s/rad (N s/m prismatic), >= 0
  double friction = 0.0;                           // N m (N prismatic), >= 0
  std::optional<Mimic> mimic;
  int source_line = 0;
  bool movable() const { return type != JointType::Fixed; }
};

// A massless link on a fixed joint, folded into the link it hangs from, or the massive link a
// massless root without geometry is welded to, folded into the root: kept as a named frame.
struct Frame {
  std::string name;
  int link = -1;                                  // index of the link that carries it
  btTransform in_link = btTransform::getIdentity();  // frame in that link's URDF frame
};

// A pose an object rests in on a horizontal support surface: the object's link frame relative to
// a surface frame (origin on the surface, z along the outward normal).
struct NaturalPose {
  std::string name;
  btTransform on_surface = btTransform::getIdentity();
};

// Where on an object the hand should centre itself for a grasp (in the object's root link frame):
// the launch pose puts the palm above `in_link`'s origin with the palm x axis along its x axis.
// Objects without one are grasped about their centre of mass along their link x axis.
struct GraspSite {
  std::string name;
  btTransform in_link = btTransform::getIdentity();
};

// A flat support surface a scene declares (for example a table top): point and outward normal in
// its link's frame.
struct SupportSurface {
  int link = -1;
  btVector3 point{0, 0, 0};   // m, link frame
  btVector3 normal{0, 0, 1};  // unit, link frame
};

struct RobotModel {
  std::string name;
  std::string source_file;              // the URDF it came from
  // links[0] is the root; for i >= 1, links[i] hangs from joints[i - 1] (joints[i - 1].child_link
  // == i) and its parent link has a smaller index (depth-first, in file order).
  std::vector<Link> links;
  std::vector<Joint> joints;            // movable and fixed (massive) joints; see links
  int root_link = 0;
  std::vector<Frame> frames;            // folded links (Frame)
  std::vector<NaturalPose> natural_poses;
  std::vector<GraspSite> grasp_sites;
  std::vector<SupportSurface> support_surfaces;
  std::vector<std::pair<int, int>> disabled_collisions;  // link index pairs that never collide
  double collision_margin_m = 0.001;    // margin the hulls were shrunk by

  int findLink(const std::string& name) const;   // -1 when absent
  int findJoint(const std::string& name) const;  // -1 when absent
  int findFrame(const std::string& name) const;  // -1 when absent
  double totalMass() const;                      // kg
  // Degrees of freedom of the joints (mimic followers included; a floating base not counted).
  int dof() const;
  // Independent degrees of freedom (mimic followers excluded).
  int independentDof() const;
  // Each link's frame in the root link's frame with every joint at position 0.
  std::vector<btTransform> linkFramesAtZero() const;
  // The whole body's centre of mass and principal axes (columns) in the root link frame at joint
  // positions 0, and its principal moments about them (kg m^2): the root link's own for one link.
  Inertial compositeInertial() const;
};

// Why `model` cannot be a free body (a study's object: Bullet's floating base needs a root link
// with mass), at its root <link>; nullopt when it can be one.
std::optional<Diagnostic> freeBodyProblem(const RobotModel& model);

}  // namespace grasplab

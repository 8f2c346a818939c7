// Grasp quality for the geometric planner baseline: the Ferrari-Canny epsilon quality (Ferrari and
// Canny, ICRA 1992), the radius of the largest origin-centred ball inside the convex hull of the
// contact wrenches, with unit normal forces and linearized Coulomb friction cones. Zero when the
// grasp is not force closure (the origin is not strictly inside the hull).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace grasplab {

struct GraspContact {
  Eigen::Vector3d point;   // m, in the object's frame (or any frame shared with `centre`)
  Eigen::Vector3d normal;  // unit, pointing INTO the object (the direction the finger pushes)
};

struct WrenchSpaceOptions {
  double friction = 0.5;       // Coulomb coefficient mu
  int cone_edges = 8;          // edges of each linearized friction cone (2 in planar mode)
  double torque_scale_m = 0.05;  // m; torques are divided by it (the object's radius of gyration or
                                 // largest extent), so forces and torques share units
  bool planar = false;         // planar mode: contacts in the x-y plane, wrenches (fx, fy, tz)
};

// The primitive contact wrenches (6-D, or 3-D in planar mode), about `centre`.
std::vector<Eigen::VectorXd> contactWrenches(const std::vector<GraspContact>& contacts, const Eigen::Vector3d& centre,
                                             const WrenchSpaceOptions& options);

// Epsilon quality (dimensionless with the torque scale): the smallest distance from the origin to
// a facet of the hull of contactWrenches(); 0 when the origin is outside or on the hull, or the
// wrenches do not span the wrench space. Computed with Debian's qhull (reentrant libqhull_r).
double epsilonQuality(const std::vector<GraspContact>& contacts, const Eigen::Vector3d& centre, const WrenchSpaceOptions& options);

// The same for ready-made wrenches (all of one dimension, 2..6).
double epsilonQuality(const std::vector<Eigen::VectorXd>& wrenches);

// Both measures of one hull of contact wrenches (unit normal forces: a point of the hull is a
// wrench the contacts apply with normal forces summing to 1).
struct WrenchSpaceQuality {
  double epsilon = 0.0;  // Ferrari-Canny epsilon, as epsilonQuality()
  // The largest t for which t * direction (unit) lies in the hull: the wrench in that direction
  // the grasp applies per unit of summed normal force (a task wrench: for the upward force that
  // holds the object against gravity, t is the lift per newton of squeeze). Same units as the
  // wrenches; 0 when the grasp is not force closure.
  double along_direction = 0.0;
};
WrenchSpaceQuality wrenchSpaceQuality(const std::vector<Eigen::VectorXd>& wrenches, const Eigen::VectorXd& direction);

}  // namespace grasplab

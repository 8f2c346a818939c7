// Private: points on collision shapes' surfaces and their exact support function, shared by the
// resting poses (resting_poses.cpp) and the mass-property checks (mass_properties.cpp).
#pragma once

#include <LinearMath/btTransform.h>
#include <LinearMath/btVector3.h>

#include <utility>
#include <vector>

#include "grasplab/model.hpp"

namespace grasplab::detail {

// Points on every added shape's surface in one frame (for a convex hull's faces), and the shapes
// themselves (for exact support planes: a face of sampled points on a cylinder or a sphere lies
// a little inside it, and hull points are stored shrunk by their margin).
struct SurfacePoints {
  std::vector<btVector3> points;
  std::vector<std::pair<const CollisionShape*, btTransform>> shapes;  // shape, its frame in the common frame
  // Adds `shape` placed at `shape_frame` (the shape's frame in the common frame): its corners, or
  // `segments` (at least 8, a multiple of 4) points around a cylinder's rims and a sphere's
  // latitude circles, or a hull's points. `shape` must outlive this.
  void addShape(const CollisionShape& shape, const btTransform& shape_frame, int segments);
  // Largest p . n over the shapes' true surfaces (m), n a unit vector in the common frame.
  double support(const btVector3& n) const;
};

// Every collision shape of `model`, each link placed at frames[link] (the links' frames in the
// common frame, e.g. RobotModel::linkFramesAtZero()).
SurfacePoints samplePoints(const RobotModel& model, const std::vector<btTransform>& frames, int segments);

}  // namespace grasplab::detail

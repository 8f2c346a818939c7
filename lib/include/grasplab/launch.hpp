// The grasp launch pose (paper Section V): the hand above the perceived object, the fingertip
// plane parallel to the perceived support surface at a hover height, before compliant landing.
#pragma once

#include <LinearMath/btTransform.h>

#include <array>

#include "grasplab/rig.hpp"

namespace grasplab {

// The point the fingers close toward, in the palm frame (m): the centre of the circle through
// the three fingertip centres, projected on the palm plane (z = the tips' mean height). An
// object there is equally far from every fingertip, whatever the pre-shape; the centroid of the
// tips is not (two fingers on one side pull it toward them). Collinear tips give their centroid.
btVector3 graspCentreInPalm(const std::array<btVector3, 3>& tips_in_palm);

struct LaunchRequest {
  btVector3 target_world{0, 0, 0};    // where to centre the grasp (a perceived grasp frame), m
  btVector3 x_hint_world{1, 0, 0};    // palm x along this, projected on the surface
  btVector3 surface_point{0, 0, 0};   // perceived support surface, world, m
  btVector3 surface_normal{0, 0, 1};  // unit, outward
  double hover_m = 0.04;              // fingertip centres above the surface, m
  double tilt_rad = 0.0;              // launch tilt about tilt_axis_world through the grasp centre
  btVector3 tilt_axis_world{1, 0, 0};
};

// The palm pose (world) for a launch with the hand's current pre-shape: palm normal into the
// surface, grasp centre over the target at the hover height, then tilted.
btTransform launchPalmPose(const std::array<btVector3, 3>& tips_in_palm, const LaunchRequest& request);

// The unit direction in the surface plane that a launch takes for palm x from `x_hint` (world):
// the hint projected on the plane of the unit-length `surface_normal`, or world x (then y)
// projected when the hint is along the normal.
btVector3 palmXOnSurface(const btVector3& x_hint, const btVector3& surface_normal);

// How far a launch centred on a perceived grasp frame lands from the true one: the perceived
// frame's origin less the true one's, in the true frame's launch axes on the support surface
// (along: palmXOnSurface of the true frame's x; across: the surface normal cross along), and the
// perceived launch x's turn from the true one about the normal (right-handed). What the hand's
// grasp centre misses by, whatever frame the object is modelled in. Frames: world; m, rad.
struct GraspFrameError {
  double along_m = 0.0;
  double across_m = 0.0;
  double yaw_rad = 0.0;
};
GraspFrameError graspFrameError(const btTransform& true_site, const btTransform& perceived_site, const btVector3& surface_normal);

}  // namespace grasplab

// Hand kinematics for compliant landing (paper Section V-A, Fig. 7): the control point and axis
// chosen from the fingers' contact state, and the map from a velocity screw at the control point
// to the hand's velocity screw. All vectors in the palm frame (m, m/s, rad/s).
#pragma once

#include <LinearMath/btTransform.h>

#include <array>

#include "grasplab/arm_control.hpp"
#include "grasplab/rig.hpp"

namespace grasplab {

struct LandingControl {
  btVector3 point{0, 0, 0};  // control point (CP_100 ... CP_011, or the tips' centroid), m
  btVector3 axis{0, 0, 0};   // unit rotation axis through the point; zero when not rotating
  bool rotate = false;       // one or two fingers touch: rotate about the axis
  bool landed = false;       // all three touch
};

// `tips`: fingertip positions; `contact`: touch flags; `approach`: unit direction the hand moves
// to land (the palm normal, toward the surface). With one finger touching, the axis passes through
// its tip parallel to the line through the other two; with two, through both tips, the point at
// their midpoint. The axis is signed so that a positive angular speed about it brings the
// fingers that do not touch yet toward the surface.
LandingControl landingControl(const std::array<btVector3, 3>& tips, const std::array<bool, 3>& contact,
                              const btVector3& approach);

// The hand's twist (about `hand_origin`) equivalent to `at_point` (about `point`).
Twist twistAboutPoint(const Twist& at_point, const btVector3& point, const btVector3& hand_origin);

// Fingertip centres in the rig's control (palm) frame from the multibody's current state.
std::array<btVector3, 3> fingertipsInPalm(const HandArmRig& rig);

}  // namespace grasplab

// Resting poses of a rigid object on a horizontal plane, computed from its collision geometry:
// the natural poses of an object whose URDF declares none (<grasplab><natural_pose>), so that
// any object URDF (a dataset's, a user's) can be placed on the table.
//
// Method (the quasi-static estimator of Goldberg, Mirtich et al., "Part pose statistics:
// estimators and experiments", IEEE T-RA 1999): the object rests on a face of the convex hull
// of its collision shapes; a face is stable when the centre of mass projects inside it. Each face's share of the directions seen from the centre of
// mass (its solid angle / 4 pi) is the chance that the object, let go in a random orientation,
// first lands on it; an unstable face topples over the edge its centre-of-mass projection lies
// furthest beyond and passes its share on, until a stable face takes it. Adjacent stable faces
// at the same centre-of-mass height are one resting pose (the sides of a lying cylinder, the
// four equal sides of a square bar): the one whose outward normal is nearest the link's -z
// represents them, so an object modelled "z up" keeps its orientation where it can.
//
// Frames: link frame = the object's root link frame (the URDF's); surface frame = origin on the
// surface, z the outward normal (up). Lengths in m. Movable joints are taken at position 0.
#pragma once

#include <memory>
#include <vector>

#include "grasplab/model.hpp"

namespace grasplab {

struct RestingPoseOptions {
  int curve_segments = 48;         // points around a cylinder's rim and a sphere's latitude circles
  double same_height_m = 5e-4;     // m: adjacent stable faces this close in centre-of-mass height are one pose
  double min_probability = 0.01;   // poses less likely than this are left out (the most likely is always kept)
  int max_poses = 8;               // at most this many, the most likely first
};

struct RestingPose {
  // name "rest_K" (K = 0 the most likely); on_surface: the root link frame in the surface frame,
  // its origin above the surface frame's origin.
  NaturalPose pose;
  double probability = 0.0;      // quasi-static chance of landing in this pose (the kept ones need not sum to 1)
  double com_height_m = 0.0;     // m: the centre of mass above the surface
  double tipping_margin_m = 0.0; // m: distance from the centre of mass's projection to the nearest edge of the support face
};

// The resting poses of `object`, the most likely first; empty when it has no collision geometry.
// Deterministic: the same model and options give the same poses, bit for bit.
std::vector<RestingPose> computeRestingPoses(const RobotModel& object, const RestingPoseOptions& options = {});

// `object` itself when it declares natural poses; otherwise a copy whose natural poses are its
// computed resting poses (also stored in `*computed` when given; none for an object without
// collision geometry).
std::shared_ptr<const RobotModel> withRestingPoses(std::shared_ptr<const RobotModel> object,
                                                   std::vector<RestingPose>* computed = nullptr);

}  // namespace grasplab

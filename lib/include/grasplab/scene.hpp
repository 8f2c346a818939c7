// Helpers for placing objects on support surfaces.
#pragma once

#include <LinearMath/btTransform.h>

#include <array>
#include <optional>

#include "grasplab/model.hpp"

namespace grasplab {

class Body;

// World pose of an object's root link frame when it rests in natural pose `pose_index` on a
// surface whose frame (origin on the surface, z the outward normal) is `surface_world`, moved
// along the surface so that the object's centre of mass is above the surface frame's origin.
// Throws std::out_of_range for a missing pose.
btTransform restingPose(const RobotModel& object, int pose_index, const btTransform& surface_world);

// Where to centre a grasp on an object, in its root link frame: its first <grasp_site>, or else
// a frame at its centre of mass whose x axis is its long axis (the principal axis of least
// inertia, signed toward link +x; RobotModel::compositeInertial). That is the link frame's own
// orientation when link x is the long axis or no axis is longest (a sphere), so objects
// modelled along x keep it; an object modelled along y or z is still grasped across its length.
btTransform graspSiteInLink(const RobotModel& object);

// The same in the world.
btTransform graspFrame(const Body& object);

// Frame (origin on the surface, z along the outward normal, x as close to the link's x as the
// normal allows) of a body's declared support surface `index`, in the world.
btTransform supportSurfaceFrame(const Body& body, int index);

// The top of a table that declares no <grasplab><support_surface>, from its collision geometry
// with every joint at 0: the shapes' highest point along the root link's +z (the URDF
// convention: z up), centred on the (x, y) extent of the shapes' surface points within 2 mm of
// that height; on the root link, normal +z, root link frame (m). *extent_m: that extent along x
// and y (m). nullopt for a table without collision geometry.
std::optional<SupportSurface> topSupportSurface(const RobotModel& table, std::array<double, 2>* extent_m = nullptr);

}  // namespace grasplab

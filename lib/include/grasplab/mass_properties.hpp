// Mass properties of collision geometry at uniform density, and checks of a URDF's declared
// inertia against them. A dataset's URDF often declares a placeholder inertia (the same small
// value on every axis), one in the wrong units, or a centre of mass at the mesh file's origin
// far from the mesh; Bullet simulates whatever is declared. `checkInertia` says so before a study
// runs, and `withInertiaFromGeometry` (descriptor: `inertia = "from_geometry"`) replaces the
// declared centre of mass and inertia by the geometry's at the declared mass, as MuJoCo's
// `inertiafromgeom` and PyBullet's default loader (without URDF_USE_INERTIA_FROM_FILE) do.
//
// Frames: link frame = the link's URDF frame. Lengths in m, volumes in m^3, masses in kg,
// inertia in kg m^2.
#pragma once

#include <LinearMath/btMatrix3x3.h>
#include <LinearMath/btVector3.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grasplab/model.hpp"

namespace grasplab {

// The volume of solid shapes, its centroid and its central second moment (the integral of
// (x - c)(x - c)^T over the volume, m^5), in the link frame.
struct VolumeProperties {
  double volume_m3 = 0.0;
  btVector3 centroid{0, 0, 0};                                 // m, link frame
  btMatrix3x3 second_moment_m5{0, 0, 0, 0, 0, 0, 0, 0, 0};    // m^5, about the centroid, link frame
  // The inertia tensor (kg m^2, about the centroid, link frame) of `mass_kg` spread uniformly.
  btMatrix3x3 inertiaTensor(double mass_kg) const;
};

// One shape, in its link's frame. Boxes, cylinders and spheres exactly; a hull as the solid whose
// faces lie its margin outside the stored (shrunk) points, i.e. the mesh's convex hull it was built
// from (Bullet's rounding of its edges by the margin left out: a few 0.1% for centimetre parts).
VolumeProperties shapeVolume(const CollisionShape& shape);

// All of a link's collision shapes together; shapes that overlap count twice (as in MuJoCo).
// Zero volume for a link without collision geometry.
VolumeProperties linkVolume(const Link& link);

// The link's inertial with `mass_kg` spread uniformly over its collision shapes; nullopt when it
// has none (or they enclose no volume).
std::optional<Inertial> inertialFromGeometry(const Link& link, double mass_kg);

struct InertiaCheckOptions {
  double com_outside_m = 1e-3;       // the centre of mass further than this outside the convex hull of the link's shapes,
  double com_edge_share = 0.9;       // ... or inside it but further than this share of the way from the geometry's
                                     // centroid to its surface along one of the geometry's principal axes
  double moment_ratio = 10.0;        // a sorted principal moment more than this times larger or smaller than the geometry's
  double axis_angle_rad = 0.349;     // long axes further apart than this (20 deg), where both bodies have one:
  double clear_long_axis = 0.7;      // ... the least moment below this fraction of the next
};

// One sentence per concern, naming the link ("link 'bar': ..."); empty when every link with mass
// and collision geometry agrees with it. Links without either are not checked. The centroid and
// moments compared are the geometry's at uniform density, so a body of parts of different
// densities (a hammer's steel head on a wooden handle) differs from them within the bounds below.
std::vector<std::string> checkInertia(const RobotModel& model, const InertiaCheckOptions& options = {});

// A copy of `model` in which every link with mass and collision geometry has the centre of mass
// and inertia of its geometry at its declared mass (the others keep theirs).
std::shared_ptr<const RobotModel> withInertiaFromGeometry(std::shared_ptr<const RobotModel> model);

}  // namespace grasplab

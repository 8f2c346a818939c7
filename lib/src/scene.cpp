#include "grasplab/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "grasplab/world.hpp"
#include "surface_points.hpp"

namespace grasplab {

btTransform restingPose(const RobotModel& object, int pose_index, const btTransform& surface_world) {
  if (pose_index < 0 || pose_index >= static_cast<int>(object.natural_poses.size()))
    throw std::out_of_range("object '" + object.name + "' has no natural pose " + std::to_string(pose_index));
  btTransform on_surface = object.natural_poses[static_cast<std::size_t>(pose_index)].on_surface;
  // Centre of mass of the whole object in the surface frame; shift it over the origin.
  btVector3 com(0, 0, 0);
  double mass = 0.0;
  for (const Link& l : object.links) {
    com += l.inertial.mass_kg * l.inertial.principal_frame.getOrigin();
    mass += l.inertial.mass_kg;
  }
  if (mass > 0.0 && object.links.size() == 1) {
    const btVector3 c = on_surface * (com / mass);
    on_surface.getOrigin() -= btVector3(c.x(), c.y(), 0.0);
  }
  return surface_world * on_surface;
}

btTransform graspSiteInLink(const RobotModel& object) {
  if (!object.grasp_sites.empty()) return object.grasp_sites.front().in_link;
  const Inertial inertial = object.compositeInertial();
  btTransform site(btQuaternion::getIdentity(), inertial.principal_frame.getOrigin());
  const btVector3& moments = inertial.principal_moments;
  const int least = inertial.leastMomentAxis();
  // A tie for the least moment leaves no long axis (a sphere, a cube, a disc's plane).
  for (int i = 0; i < 3; ++i)
    if (i != least && moments[i] <= moments[least] * (1.0 + 1e-6)) return site;
  btVector3 axis = inertial.principal_frame.getBasis().getColumn(least).normalized();
  if (axis.x() < 0.0) axis = -axis;
  if (axis.x() > 1.0 - 1e-12) return site;  // link x is the long axis
  const btVector3 x(1, 0, 0), turn = x.cross(axis);
  site.setRotation(turn.length2() > 1e-24 ? btQuaternion(turn.normalized(), std::acos(std::clamp(axis.x(), -1.0, 1.0)))
                                          : btQuaternion(btVector3(0, 0, 1), M_PI));
  return site;
}

btTransform graspFrame(const Body& object) { return object.rootPose() * graspSiteInLink(object.model()); }

btTransform supportSurfaceFrame(const Body& body, int index) {
  const RobotModel& m = body.model();
  if (index < 0 || index >= static_cast<int>(m.support_surfaces.size()))
    throw std::out_of_range("body '" + body.name() + "' has no support surface " + std::to_string(index));
  const SupportSurface& s = m.support_surfaces[static_cast<std::size_t>(index)];
  const btVector3 z = s.normal.normalized();
  btVector3 x = btVector3(1, 0, 0) - z * z.x();
  if (x.length2() < 1e-12) x = btVector3(0, 1, 0) - z * z.y();
  x.normalize();
  const btVector3 y = z.cross(x);
  const btMatrix3x3 basis(x.x(), y.x(), z.x(), x.y(), y.y(), z.y(), x.z(), y.z(), z.z());
  return body.linkPose(s.link) * btTransform(basis, s.point);
}

std::optional<SupportSurface> topSupportSurface(const RobotModel& table, std::array<double, 2>* extent_m) {
  constexpr int kCurveSegments = 48;     // points around a cylinder's rims (a round table's edge)
  constexpr double kOnTheTopM = 2e-3;    // points this close below the highest count as the top's
  const detail::SurfacePoints surface = detail::samplePoints(table, table.linkFramesAtZero(), kCurveSegments);
  if (surface.points.empty()) return std::nullopt;
  const btVector3 up(0, 0, 1);
  const double top = surface.support(up);
  double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  double hi[2] = {-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const btVector3& p : surface.points)
    if (p.z() >= top - kOnTheTopM - table.collision_margin_m)
      for (int k = 0; k < 2; ++k) {
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
      }
  if (!(lo[0] <= hi[0])) return std::nullopt;
  if (extent_m) *extent_m = {hi[0] - lo[0], hi[1] - lo[1]};
  SupportSurface s;
  s.link = table.root_link;
  s.point = btVector3(0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), top);
  s.normal = up;
  return s;
}

}  // namespace grasplab

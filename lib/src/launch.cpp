#include "grasplab/launch.hpp"

#include <cmath>

namespace grasplab {

btVector3 graspCentreInPalm(const std::array<btVector3, 3>& tips) {
  const btVector3 centroid = (tips[0] + tips[1] + tips[2]) / 3.0;
  // Circumcentre of the triangle in the palm plane (x, y).
  const double ax = tips[0].x(), ay = tips[0].y(), bx = tips[1].x(), by = tips[1].y(), cx = tips[2].x(), cy = tips[2].y();
  const double d = 2.0 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by));
  const double scale = (tips[0] - tips[1]).length() + (tips[1] - tips[2]).length() + (tips[2] - tips[0]).length();
  if (std::fabs(d) < 1e-6 * scale * scale) return centroid;
  const double a2 = ax * ax + ay * ay, b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
  const double ux = (a2 * (by - cy) + b2 * (cy - ay) + c2 * (ay - by)) / d;
  const double uy = (a2 * (cx - bx) + b2 * (ax - cx) + c2 * (bx - ax)) / d;
  return btVector3(ux, uy, centroid.z());
}

btVector3 palmXOnSurface(const btVector3& x_hint, const btVector3& n) {
  btVector3 x = x_hint - n * x_hint.dot(n);
  if (x.length2() < 1e-12) x = btVector3(1, 0, 0) - n * n.x();
  if (x.length2() < 1e-12) x = btVector3(0, 1, 0) - n * n.y();
  return x.normalized();
}

GraspFrameError graspFrameError(const btTransform& true_site, const btTransform& perceived_site, const btVector3& surface_normal) {
  const btVector3 n = surface_normal.normalized();
  const btVector3 along = palmXOnSurface(true_site.getBasis().getColumn(0), n);
  const btVector3 across = n.cross(along);
  const btVector3 perceived_along = palmXOnSurface(perceived_site.getBasis().getColumn(0), n);
  const btVector3 offset = perceived_site.getOrigin() - true_site.getOrigin();
  GraspFrameError e;
  e.along_m = offset.dot(along);
  e.across_m = offset.dot(across);
  e.yaw_rad = std::atan2(along.cross(perceived_along).dot(n), along.dot(perceived_along));
  return e;
}

btTransform launchPalmPose(const std::array<btVector3, 3>& tips_in_palm, const LaunchRequest& r) {
  const btVector3 n = r.surface_normal.normalized();
  const btVector3 x = palmXOnSurface(r.x_hint_world, n);
  const btVector3 z = -n, y = z.cross(x);
  const btMatrix3x3 basis(x.x(), y.x(), z.x(), x.y(), y.y(), z.y(), x.z(), y.z(), z.z());
  const btVector3 centre = graspCentreInPalm(tips_in_palm);
  const btVector3 on_surface = r.target_world - n * (r.target_world - r.surface_point).dot(n);
  const btVector3 centre_world = on_surface + n * r.hover_m;
  btTransform palm(basis, centre_world - basis * centre);
  if (r.tilt_rad != 0.0) {
    const btTransform about(btQuaternion::getIdentity(), centre_world);
    palm = about * btTransform(btQuaternion(r.tilt_axis_world.normalized(), r.tilt_rad)) * about.inverse() * palm;
  }
  return palm;
}

}  // namespace grasplab

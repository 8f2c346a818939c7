// Header-only landing geometry (paper Section V-A, Fig. 7), shared by the library and by
// primitive plugins (which use Eigen, not Bullet). Vectors in the palm frame, m.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cmath>

namespace grasplab::landing {

struct ControlAxis {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // control point: a tip, two tips' midpoint, or the centroid
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();   // unit; zero when not rotating
  bool rotate = false;                              // one or two fingers touch
  bool landed = false;                              // all three touch
};

// With one finger touching, the axis passes through its tip parallel to the line through the
// other two; with two, through both tips, the point at their midpoint. Signed so that a positive
// rotation moves the fingers that do not touch along `approach`.
inline ControlAxis controlAxis(const std::array<Eigen::Vector3d, 3>& tips, const std::array<bool, 3>& contact,
                               const Eigen::Vector3d& approach) {
  ControlAxis out;
  const int touching = int(contact[0]) + int(contact[1]) + int(contact[2]);
  out.point = (tips[0] + tips[1] + tips[2]) / 3.0;
  out.landed = touching == 3;
  if (touching == 0 || touching == 3) return out;
  int on[2] = {-1, -1}, off[2] = {-1, -1}, n_on = 0, n_off = 0;
  for (int f = 0; f < 3; ++f) {
    if (contact[static_cast<std::size_t>(f)]) on[n_on++] = f;
    else off[n_off++] = f;
  }
  auto tip = [&](int f) { return tips[static_cast<std::size_t>(f)]; };
  Eigen::Vector3d axis;
  if (touching == 1) {
    out.point = tip(on[0]);
    axis = tip(off[1]) - tip(off[0]);
  } else {
    out.point = 0.5 * (tip(on[0]) + tip(on[1]));
    axis = tip(on[1]) - tip(on[0]);
  }
  if (axis.norm() < 1e-9) return out;  // coincident fingertips
  axis.normalize();
  if (axis.cross(tip(off[0]) - out.point).dot(approach) < 0) axis = -axis;
  out.axis = axis;
  out.rotate = true;
  return out;
}

// Where to move the hand before landing again when some fingertips came down on something standing
// on the surface (`high`) and the others did not (on the surface, or not down yet). `axis` is the grasp axis (the launch's
// palm x, along the perceived grasp site's x), `normal` the surface normal, both in the palm frame
// like `tips`. Returns a unit vector in the surface plane (palm frame), or zero when the landing
// does not tell (every tip high, or none).
// A high tip and a low one whose separation lies mostly along the axis (two fingers side by side
// on one side of the object) say that the high one stands on an end of the object that reaches
// further than perceived (a hammer's head): move along the axis away from it. Otherwise the high
// tips are on the object's body, which lies further toward their side than perceived: move across
// the axis toward them.
inline Eigen::Vector3d relaunchShift(const std::array<Eigen::Vector3d, 3>& tips, const std::array<bool, 3>& high,
                                     const Eigen::Vector3d& axis, const Eigen::Vector3d& normal) {
  const Eigen::Vector3d n = normal.normalized();
  Eigen::Vector3d along = axis - n * axis.dot(n);
  if (along.norm() < 1e-9) return Eigen::Vector3d::Zero();
  along.normalize();
  const Eigen::Vector3d across = n.cross(along);
  double end_offset = 0.0, side_offset = 0.0;  // m: along the axis over side-by-side pairs; across over all
  bool any_pair = false, side_by_side = false;
  for (std::size_t h = 0; h < 3; ++h) {
    if (!high[h]) continue;
    for (std::size_t l = 0; l < 3; ++l) {
      if (high[l]) continue;
      const Eigen::Vector3d d = tips[h] - tips[l];
      any_pair = true;
      side_offset += d.dot(across);
      if (std::abs(d.dot(along)) > std::abs(d.dot(across))) {
        side_by_side = true;
        end_offset += d.dot(along);
      }
    }
  }
  if (!any_pair) return Eigen::Vector3d::Zero();
  if (side_by_side) return end_offset == 0.0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(end_offset > 0.0 ? -along : along);
  return side_offset == 0.0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(side_offset > 0.0 ? across : -across);
}

}  // namespace grasplab::landing

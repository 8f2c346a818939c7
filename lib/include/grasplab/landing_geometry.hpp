// Header-only landing geometry (paper Section V-A, Fig. 7), shared by the library and by
// primitive plugins (which use Eigen, not Bullet). Vectors in the palm frame, m.
#pragma once

#include <Eigen/Geometry>
#include <array>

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

}  // namespace grasplab::landing

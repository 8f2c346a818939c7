#include "grasplab/hand_kinematics.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <stdexcept>

namespace grasplab {

LandingControl landingControl(const std::array<btVector3, 3>& tips, const std::array<bool, 3>& contact,
                              const btVector3& approach) {
  LandingControl out;
  int touching = 0;
  for (bool c : contact) touching += c ? 1 : 0;
  if (touching == 0 || touching == 3) {
    out.point = (tips[0] + tips[1] + tips[2]) / 3.0;
    out.landed = touching == 3;
    return out;
  }
  int i = -1, j = -1, k = -1;  // one touch: i touches; two: i, j touch; k is a free finger
  for (int f = 0; f < 3; ++f) {
    if (contact[static_cast<std::size_t>(f)]) (i < 0 ? i : j) = f;
    else k = f;
  }
  btVector3 axis;
  if (touching == 1) {
    int a = -1, b = -1;
    for (int f = 0; f < 3; ++f)
      if (f != i) (a < 0 ? a : b) = f;
    out.point = tips[static_cast<std::size_t>(i)];
    axis = tips[static_cast<std::size_t>(b)] - tips[static_cast<std::size_t>(a)];
  } else {
    out.point = 0.5 * (tips[static_cast<std::size_t>(i)] + tips[static_cast<std::size_t>(j)]);
    axis = tips[static_cast<std::size_t>(j)] - tips[static_cast<std::size_t>(i)];
  }
  if (axis.length() < 1e-9) return out;  // degenerate: fingertips coincide
  axis.normalize();
  // A positive rotation must move the free fingertip along the approach direction.
  const btVector3 lever = tips[static_cast<std::size_t>(k)] - out.point;
  if (axis.cross(lever).dot(approach) < 0) axis = -axis;
  out.axis = axis;
  out.rotate = true;
  return out;
}

Twist twistAboutPoint(const Twist& at_point, const btVector3& point, const btVector3& hand_origin) {
  return Twist{at_point.linear + at_point.angular.cross(hand_origin - point), at_point.angular};
}

std::array<btVector3, 3> fingertipsInPalm(const HandArmRig& rig) {
  if (rig.fingers.size() != 3) throw std::invalid_argument("fingertipsInPalm: the rig needs three fingers");
  btMultiBody& mb = *rig.multibody;
  btAlignedObjectArray<btQuaternion> sq;
  btAlignedObjectArray<btVector3> sm;
  mb.forwardKinematics(sq, sm);
  const btTransform palm = mb.getLink(rig.tip_link).m_cachedWorldTransform * rig.control_in_tip;
  std::array<btVector3, 3> out;
  for (std::size_t f = 0; f < 3; ++f)
    out[f] = palm.inverse() * (mb.getLink(rig.fingers[f].outer_link).m_cachedWorldTransform * rig.fingers[f].tip_in_outer);
  return out;
}

}  // namespace grasplab

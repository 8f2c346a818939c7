#include "grasplab/hand_kinematics.hpp"

#include "grasplab/landing_geometry.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <stdexcept>

namespace grasplab {

LandingControl landingControl(const std::array<btVector3, 3>& tips, const std::array<bool, 3>& contact,
                              const btVector3& approach) {
  auto e = [](const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); };
  const landing::ControlAxis a = landing::controlAxis({e(tips[0]), e(tips[1]), e(tips[2])}, contact, e(approach));
  LandingControl out;
  out.point = btVector3(a.point.x(), a.point.y(), a.point.z());
  out.axis = btVector3(a.axis.x(), a.axis.y(), a.axis.z());
  out.rotate = a.rotate;
  out.landed = a.landed;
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

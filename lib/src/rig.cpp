#include "grasplab/rig.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <stdexcept>

#include "grasplab/world.hpp"

namespace grasplab {

void addJointTorqueAsLinkPair(btMultiBody& mb, int link, double torque) {
  const btMultibodyLink& l = mb.getLink(link);
  if (l.m_jointType != btMultibodyLink::eRevolute) {
    mb.addJointTorque(link, torque);
    return;
  }
  const btVector3 axis_world = mb.localDirToWorld(link, l.getAxisTop(0));
  mb.addLinkTorque(link, torque * axis_world);
  if (l.m_parent >= 0) mb.addLinkTorque(l.m_parent, -torque * axis_world);
  else mb.addBaseTorque(-torque * axis_world);
}

namespace {

int jointLink(const Body& body, const std::string& joint) {
  const int j = body.model().findJoint(joint);
  if (j < 0) throw std::invalid_argument("rig: model '" + body.model().name + "' has no joint '" + joint + "'");
  return Body::bulletLink(body.model().joints[static_cast<std::size_t>(j)].child_link);
}

// A link's or folded frame's pose in its carrying link's principal frame.
std::pair<int, btTransform> frameInPrincipal(const Body& body, const std::string& name) {
  const RobotModel& m = body.model();
  int link = m.findLink(name);
  btTransform in_link = btTransform::getIdentity();
  if (link < 0) {
    const int f = m.findFrame(name);
    if (f < 0) throw std::invalid_argument("rig: model '" + m.name + "' has no link or frame '" + name + "'");
    link = m.frames[static_cast<std::size_t>(f)].link;
    in_link = m.frames[static_cast<std::size_t>(f)].in_link;
  }
  return {link, m.links[static_cast<std::size_t>(link)].inertial.principal_frame.inverse() * in_link};
}

}  // namespace

HandArmRig makeRig(World& world, Body& body, const RigNames& names) {
  const RobotModel& m = body.model();
  HandArmRig rig;
  rig.multibody = &body.multibody();
  rig.world = &world.bullet();
  for (const std::string& j : names.arm_joints) {
    const int ji = m.findJoint(j);
    if (ji < 0) throw std::invalid_argument("rig: model '" + m.name + "' has no joint '" + j + "'");
    const Joint& joint = m.joints[static_cast<std::size_t>(ji)];
    rig.arm_links.push_back(Body::bulletLink(joint.child_link));
    rig.arm_torque_limits_nm.push_back(joint.effort_limit > 0 ? joint.effort_limit : 1e9);
    rig.arm_lower_rad.push_back(joint.has_limits ? joint.lower : -1e9);
    rig.arm_upper_rad.push_back(joint.has_limits ? joint.upper : 1e9);
  }
  const int hand = m.findLink(names.hand_link);
  if (hand < 0) throw std::invalid_argument("rig: model '" + m.name + "' has no link '" + names.hand_link + "'");
  rig.tip_link = Body::bulletLink(hand);
  auto [control_link, control] = frameInPrincipal(body, names.control_frame);
  if (control_link != hand) throw std::invalid_argument("rig: control frame '" + names.control_frame + "' is not on '" + names.hand_link + "'");
  rig.control_in_tip = control;
  if (!names.wrist_ft_joint.empty()) {
    rig.wrist_sensor_link = jointLink(body, names.wrist_ft_joint);
    // The sensor frame is the F/T joint's frame, i.e. the hand-side link's frame.
    const int sensor_model_link = rig.wrist_sensor_link + 1;  // model index = Bullet index + 1
    rig.sensor_in_link = m.links[static_cast<std::size_t>(sensor_model_link)].inertial.principal_frame.inverse();
  }
  if (!names.spread_joint.empty()) {
    rig.spread_link = jointLink(body, names.spread_joint);
    if (!names.spread_follower_joint.empty())
      rig.spread_coupling = body.mimicConstraint(m.findJoint(names.spread_follower_joint));
    const Joint& sj = m.joints[static_cast<std::size_t>(m.findJoint(names.spread_joint))];
    if (sj.effort_limit > 0) rig.spread_torque_limit_nm = sj.effort_limit;
  }
  if (names.inner_joints.size() != names.outer_joints.size() || names.inner_joints.size() != names.tip_frames.size())
    throw std::invalid_argument("rig: inner, outer and tip lists differ in length");
  for (std::size_t f = 0; f < names.inner_joints.size(); ++f) {
    FingerRig finger;
    finger.inner_link = jointLink(body, names.inner_joints[f]);
    finger.outer_link = jointLink(body, names.outer_joints[f]);
    auto [tip_link, tip] = frameInPrincipal(body, names.tip_frames[f]);
    if (Body::bulletLink(tip_link) != finger.outer_link)
      throw std::invalid_argument("rig: fingertip frame '" + names.tip_frames[f] + "' is not on the outer link");
    finger.tip_in_outer = tip.getOrigin();
    const int outer_joint = m.findJoint(names.outer_joints[f]);
    finger.coupling = body.mimicConstraint(outer_joint);
    const Joint& oj = m.joints[static_cast<std::size_t>(outer_joint)];
    if (oj.mimic) finger.coupling_ratio = oj.mimic->multiplier;
    const Joint& ij = m.joints[static_cast<std::size_t>(m.findJoint(names.inner_joints[f]))];
    if (ij.effort_limit > 0) rig.finger_torque_limit_nm = ij.effort_limit;
    rig.fingers.push_back(finger);
  }
  return rig;
}

}  // namespace grasplab

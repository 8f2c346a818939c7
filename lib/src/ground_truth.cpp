#include "grasplab/ground_truth.hpp"

#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>

namespace grasplab {

namespace {
// The normal force of one manifold's contacts in the last step, N.
double normalForce(const btPersistentManifold& manifold, double dt) {
  double force = 0.0;
  for (int k = 0; k < manifold.getNumContacts(); ++k) force += manifold.getContactPoint(k).getAppliedImpulse() / dt;
  return force;
}
}  // namespace

GroundTruthContacts measureContactForces(btMultiBodyDynamicsWorld& world, const HandArmRig& rig, const btMultiBody* object) {
  GroundTruthContacts out;
  out.finger_normal_force_n.assign(rig.fingers.size(), 0.0);
  out.finger_object_force_n.assign(rig.fingers.size(), 0.0);
  out.finger_outer_force_n.assign(rig.fingers.size(), 0.0);
  const double dt = world.getSolverInfo().m_timeStep;
  btDispatcher* dispatcher = world.getDispatcher();
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    const auto* a = btMultiBodyLinkCollider::upcast(manifold->getBody0());
    const auto* b = btMultiBodyLinkCollider::upcast(manifold->getBody1());
    const bool a_robot = a && a->m_multiBody == rig.multibody;
    const bool b_robot = b && b->m_multiBody == rig.multibody;
    if (a_robot == b_robot) continue;  // self contact or not the robot
    const int link = a_robot ? a->m_link : b->m_link;
    const auto* other = a_robot ? b : a;
    const bool on_object = object && other && other->m_multiBody == object;
    const double force = normalForce(*manifold, dt);
    if (link == rig.tip_link) out.palm_normal_force_n += force;
    for (std::size_t f = 0; f < rig.fingers.size(); ++f)
      if (link == rig.fingers[f].inner_link || link == rig.fingers[f].outer_link) {
        out.finger_normal_force_n[f] += force;
        if (on_object) out.finger_object_force_n[f] += force;
        if (link == rig.fingers[f].outer_link) out.finger_outer_force_n[f] += force;
      }
  }
  for (double f : out.finger_normal_force_n) out.peak_finger_force_n = std::max(out.peak_finger_force_n, f);
  for (double f : out.finger_outer_force_n) out.peak_outer_link_force_n = std::max(out.peak_outer_link_force_n, f);
  return out;
}

double contactForceBetween(btMultiBodyDynamicsWorld& world, const btMultiBody& a, const btMultiBody& b) {
  const double dt = world.getSolverInfo().m_timeStep;
  btDispatcher* dispatcher = world.getDispatcher();
  double force = 0.0;
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    const auto* c0 = btMultiBodyLinkCollider::upcast(manifold->getBody0());
    const auto* c1 = btMultiBodyLinkCollider::upcast(manifold->getBody1());
    if (!c0 || !c1) continue;
    const bool between = (c0->m_multiBody == &a && c1->m_multiBody == &b) || (c0->m_multiBody == &b && c1->m_multiBody == &a);
    if (between) force += normalForce(*manifold, dt);
  }
  return force;
}

}  // namespace grasplab

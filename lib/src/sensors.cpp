#include "grasplab/sensors.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace grasplab {

namespace {

double quantize(double v, double step) { return step > 0 ? step * std::round(v / step) : v; }
double clampAbs(double v, double limit) { return std::max(-limit, std::min(limit, v)); }

}  // namespace

// ---------------------------------------------------------------------------- force/torque

WristForceTorqueSensor::WristForceTorqueSensor(const HandArmRig& rig, const ForceTorqueSensorParams& params,
                                               std::uint64_t seed)
    : multibody_(rig.multibody), world_(rig.world), link_(rig.wrist_sensor_link), sensor_in_link_(rig.sensor_in_link),
      params_(params), noise_(deriveSeed(seed, "wrist_ft")) {
  if (!multibody_ || !world_ || link_ < 0) throw std::invalid_argument("WristForceTorqueSensor: the rig names no sensor link or world");
  const int n = multibody_->getNumLinks();
  in_hand_.assign(static_cast<std::size_t>(n), false);
  for (int l = 0; l < n; ++l) {
    int a = l;
    while (a >= 0 && a != link_) a = multibody_->getParent(a);
    if (a == link_) {
      in_hand_[static_cast<std::size_t>(l)] = true;
      hand_links_.push_back(l);
    }
  }
  std::vector<btVector3> w(static_cast<std::size_t>(n + 1)), v(static_cast<std::size_t>(n + 1));
  multibody_->compTreeLinkVelocities(w.data(), v.data());
  prev_w_ = w;
  prev_v_ = v;
  afterStep(0.0);
}

void WristForceTorqueSensor::addAppliedForce(int link, const btVector3& force_world, const btVector3& point_world) {
  applied_.push_back(Applied{link, force_world, point_world});
}

void WristForceTorqueSensor::afterStep(double dt_s) {
  btMultiBody& mb = *multibody_;
  const int n = mb.getNumLinks();
  v_.resize(static_cast<std::size_t>(n + 1));
  w_.resize(static_cast<std::size_t>(n + 1));
  std::vector<btVector3>& v = v_;
  std::vector<btVector3>& w = w_;
  mb.compTreeLinkVelocities(w.data(), v.data());  // index 0: base; link l at l + 1; world frame
  mb.forwardKinematics(scratch_q_, scratch_m_);
  const btVector3 g = world_->getGravity();
  const btTransform sensor = mb.getLink(link_).m_cachedWorldTransform * sensor_in_link_;
  const btVector3 o = sensor.getOrigin();
  // Rate of change of the hand's momentum and angular momentum about o, less gravity.
  btVector3 force(0, 0, 0), torque(0, 0, 0);
  for (int l : hand_links_) {
    const btMultibodyLink& link = mb.getLink(l);
    const std::size_t k = static_cast<std::size_t>(l + 1);
    const btVector3 a = dt_s > 0 ? (v[k] - prev_v_[k]) / dt_s : btVector3(0, 0, 0);
    const btVector3 alpha = dt_s > 0 ? (w[k] - prev_w_[k]) / dt_s : btVector3(0, 0, 0);
    const btMatrix3x3& r = link.m_cachedWorldTransform.getBasis();
    const btMatrix3x3 inertia = r.scaled(link.m_inertiaLocal) * r.transpose();
    const btVector3 c = link.m_cachedWorldTransform.getOrigin();
    const btVector3 f = link.m_mass * (a - g);
    force += f;
    torque += (c - o).cross(f) + inertia * alpha + w[k].cross(inertia * w[k]);
  }
  // Less the external forces on the hand: contacts with anything outside it, and declared pushes.
  if (dt_s > 0) {
    btDispatcher* dispatcher = world_->getDispatcher();
    for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
      const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
      const auto* a = btMultiBodyLinkCollider::upcast(manifold->getBody0());
      const auto* b = btMultiBodyLinkCollider::upcast(manifold->getBody1());
      const bool a_hand = a && a->m_multiBody == multibody_ && a->m_link >= 0 && in_hand_[static_cast<std::size_t>(a->m_link)];
      const bool b_hand = b && b->m_multiBody == multibody_ && b->m_link >= 0 && in_hand_[static_cast<std::size_t>(b->m_link)];
      if (a_hand == b_hand) continue;  // not touching the hand, or inside it
      for (int p = 0; p < manifold->getNumContacts(); ++p) {
        const btManifoldPoint& pt = manifold->getContactPoint(p);
        // Impulses act on body A along +normal and +friction directions, on B opposite.
        btVector3 impulse = pt.m_appliedImpulse * pt.m_normalWorldOnB + pt.m_appliedImpulseLateral1 * pt.m_lateralFrictionDir1 +
                            pt.m_appliedImpulseLateral2 * pt.m_lateralFrictionDir2;
        btVector3 at = pt.getPositionWorldOnA();
        if (b_hand) {
          impulse = -impulse;
          at = pt.getPositionWorldOnB();
        }
        const btVector3 f = impulse / dt_s;
        force -= f;
        torque -= (at - o).cross(f);
      }
    }
  }
  for (const Applied& ap : applied_) {
    if (ap.link < 0 || ap.link >= n || !in_hand_[static_cast<std::size_t>(ap.link)]) continue;
    force -= ap.force;
    torque -= (ap.point - o).cross(ap.force);
  }
  applied_.clear();
  std::swap(prev_v_, v_);
  std::swap(prev_w_, w_);
  const btMatrix3x3 to_sensor = sensor.getBasis().transpose();
  true_wrench_ = Wrench{to_sensor * force, to_sensor * torque};
}

Wrench WristForceTorqueSensor::read(double dt_s) {
  Wrench w = trueWrench();
  w.force += params_.force_bias_n;
  w.torque += params_.torque_bias_nm;
  if (params_.lowpass_cutoff_hz > 0.0 && dt_s > 0.0) {
    const double alpha = 1.0 - std::exp(-2.0 * M_PI * params_.lowpass_cutoff_hz * dt_s);
    if (!has_filtered_) filtered_ = w;
    filtered_.force += alpha * (w.force - filtered_.force);
    filtered_.torque += alpha * (w.torque - filtered_.torque);
    has_filtered_ = true;
    w = filtered_;
  }
  Wrench out;
  for (int k = 0; k < 3; ++k) {
    double f = w.force[k] + (params_.noise ? params_.force_noise_n[k] * noise_.normal() : 0.0);
    double t = w.torque[k] + (params_.noise ? params_.torque_noise_nm[k] * noise_.normal() : 0.0);
    out.force[k] = quantize(clampAbs(f, params_.force_range_n[k]), params_.force_resolution_n[k]);
    out.torque[k] = quantize(clampAbs(t, params_.torque_range_nm[k]), params_.torque_resolution_nm[k]);
  }
  return out;
}

// ---------------------------------------------------------------------------- strain gauges

StrainGauges::StrainGauges(const HandArmRig& rig, const StrainGaugeParams& params, std::uint64_t seed)
    : multibody_(rig.multibody), world_(rig.world), params_(params), noise_(deriveSeed(seed, "strain_gauges")) {
  if (!world_) throw std::invalid_argument("StrainGauges: the rig needs its world");
  // Constraint impulses and Jacobians are stored once a constraint is finalized (Bullet does it
  // lazily at the first step); finalize them now so that readings work before the first step.
  for (int c = 0; c < world_->getNumMultiBodyConstraints(); ++c) {
    btMultiBodyConstraint* con = world_->getMultiBodyConstraint(c);
    if (con->getMultiBodyA() == multibody_ || con->getMultiBodyB() == multibody_) con->finalizeMultiDof();
  }
  for (const FingerRig& f : rig.fingers) fingers_.push_back(Finger{f.outer_link});
  drift_.assign(fingers_.size(), 0.0);
  counts_.assign(fingers_.size(), static_cast<int>(std::lround(params_.counts_at_no_load)));
  reference_ = counts_;
  overloads_.assign(fingers_.size(), 0);
  if (!params_.calibration_offset_counts.empty() && params_.calibration_offset_counts.size() != fingers_.size())
    throw std::invalid_argument("StrainGauges: one calibration offset per finger");
}

StrainGauges::~StrainGauges() = default;

double StrainGauges::trueDistalTorque(int finger) const {
  // The torque across the distal joint is what the joint-space constraints on its degree of
  // freedom transmit (the coupling to the inner link, a motor after breakaway, the joint limit):
  // the sum of each row's impulse times its Jacobian entry for that degree of freedom, over the
  // step. (Bullet's joint feedback does not carry joint-space constraint torques along the axis.)
  const Finger& f = fingers_.at(static_cast<std::size_t>(finger));
  const int column = 6 + multibody_->getLink(f.outer_link).m_dofOffset;
  const double dt = world_->getSolverInfo().m_timeStep;
  double generalized_impulse = 0.0;
  for (int c = 0; c < world_->getNumMultiBodyConstraints(); ++c) {
    btMultiBodyConstraint* con = world_->getMultiBodyConstraint(c);
    const bool a = con->getMultiBodyA() == multibody_, b = con->getMultiBodyB() == multibody_;
    if (!a && !b) continue;
    // A constraint whose impulse ceiling is 0 transmits nothing; Bullet then builds no row for a
    // gear (the coupling after a TorqueSwitch breakaway) and its applied impulse is that of the
    // last step it had one, which must not be read as the link's load.
    if (con->getMaxAppliedImpulse() == 0.0) continue;
    for (int row = 0; row < con->getNumRows(); ++row) {
      double jac = 0.0;
      if (a) jac += con->jacobianA(row)[column];
      if (b) jac += con->jacobianB(row)[column];
      if (jac != 0.0) generalized_impulse += jac * con->getAppliedImpulse(row);
    }
  }
  return generalized_impulse / dt;
}

const std::vector<int>& StrainGauges::read(double dt_s) {
  for (std::size_t i = 0; i < fingers_.size(); ++i) {
    const double torque = trueDistalTorque(static_cast<int>(i));
    if (std::fabs(torque) > params_.overload_torque_nm) ++overloads_[i];
    if (params_.noise && dt_s > 0.0) drift_[i] += params_.drift_counts_per_sqrt_s * std::sqrt(dt_s) * noise_.normal();
    double s = params_.counts_at_no_load + params_.counts_per_nm * torque + drift_[i];
    if (!params_.calibration_offset_counts.empty()) s += params_.calibration_offset_counts[i];
    if (params_.noise) s += params_.noise_counts * noise_.normal();
    counts_[i] = static_cast<int>(std::lround(std::max(0.0, std::min(4095.0, s))));
  }
  return counts_;
}

void StrainGauges::recordReference() { reference_ = counts_; }

bool StrainGauges::contact(int finger) const {
  const std::size_t i = static_cast<std::size_t>(finger);
  return std::abs(counts_.at(i) - reference_.at(i)) > params_.contact_threshold_counts;
}

// ---------------------------------------------------------------------------- encoders

JointEncoders::JointEncoders(btMultiBody& multibody, std::vector<int> links, std::vector<double> bias_rad)
    : multibody_(&multibody), links_(std::move(links)), bias_(std::move(bias_rad)) {
  if (bias_.empty()) bias_.assign(links_.size(), 0.0);
  if (bias_.size() != links_.size()) throw std::invalid_argument("JointEncoders: one bias per joint");
}

std::vector<double> JointEncoders::positions() const {
  std::vector<double> q(links_.size());
  for (std::size_t i = 0; i < links_.size(); ++i) q[i] = multibody_->getJointPos(links_[i]) + bias_[i];
  return q;
}

std::vector<double> JointEncoders::velocities() const {
  std::vector<double> v(links_.size());
  for (std::size_t i = 0; i < links_.size(); ++i) v[i] = multibody_->getJointVel(links_[i]);
  return v;
}

}  // namespace grasplab

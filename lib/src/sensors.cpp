#include "grasplab/sensors.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointFeedback.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace grasplab {

namespace {

// Wrench the parent exerts on `link` (Bullet: linear in m_topVec, angular in m_bottomVec, in the
// link's principal frame, about its centre of mass), moved to `frame` (in that principal frame).
Wrench feedbackIn(const btMultiBodyJointFeedback& fb, const btTransform& frame) {
  const btVector3 f = fb.m_reactionForces.getLinear();
  const btVector3 t_com = fb.m_reactionForces.getAngular();
  const btVector3 t_origin = t_com - frame.getOrigin().cross(f);  // about the frame origin
  const btMatrix3x3 to_frame = frame.getBasis().transpose();
  return Wrench{to_frame * f, to_frame * t_origin};
}

double quantize(double v, double step) { return step > 0 ? step * std::round(v / step) : v; }
double clampAbs(double v, double limit) { return std::max(-limit, std::min(limit, v)); }

}  // namespace

// ---------------------------------------------------------------------------- force/torque

WristForceTorqueSensor::WristForceTorqueSensor(const HandArmRig& rig, const ForceTorqueSensorParams& params,
                                               std::uint64_t seed)
    : multibody_(rig.multibody), link_(rig.wrist_sensor_link), sensor_in_link_(rig.sensor_in_link), params_(params),
      noise_(deriveSeed(seed, "wrist_ft")), feedback_(std::make_unique<btMultiBodyJointFeedback>()) {
  if (!multibody_ || link_ < 0) throw std::invalid_argument("WristForceTorqueSensor: the rig names no sensor link");
  if (multibody_->getLink(link_).m_jointFeedback) throw std::invalid_argument("WristForceTorqueSensor: the link already has joint feedback");
  multibody_->getLink(link_).m_jointFeedback = feedback_.get();
}

WristForceTorqueSensor::~WristForceTorqueSensor() {
  if (multibody_->getLink(link_).m_jointFeedback == feedback_.get()) multibody_->getLink(link_).m_jointFeedback = nullptr;
}

Wrench WristForceTorqueSensor::trueWrench() const { return feedbackIn(*feedback_, sensor_in_link_); }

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

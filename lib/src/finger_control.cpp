#include "grasplab/finger_control.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace grasplab {

// A finger drive's motor: Bullet's velocity motor with a torque ceiling. With a brake (a worm
// gear, FingerControlParams::worm_hold_torque_nm) a load that would carry the joint faster than
// the motor turns is held back with up to the brake's impulse instead of the ceiling's: a worm
// gear is not turned by its load in either direction.
class DriveMotor : public btMultiBodyJointMotor {
 public:
  DriveMotor(btMultiBody* body, int link, double max_impulse) : btMultiBodyJointMotor(body, link, 0.0, max_impulse) {}
  void setBrakeImpulse(double impulse) { brake_impulse_ = impulse; }

  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override {
    const int first = rows.size();
    btMultiBodyJointMotor::createConstraintRows(rows, data, info);
    // No brake on an idle motor (ceiling 0: the outer link's while the finger is coupled).
    if (!(brake_impulse_ > 0.0) || m_desiredVelocity == 0.0 || !(getMaxAppliedImpulse() > 0.0)) return;
    const btScalar ceiling = getMaxAppliedImpulse(), brake = std::max<btScalar>(brake_impulse_, ceiling);
    for (int r = first; r < rows.size(); ++r) {
      rows[r].m_lowerLimit = m_desiredVelocity > 0.0 ? -brake : -ceiling;
      rows[r].m_upperLimit = m_desiredVelocity > 0.0 ? ceiling : brake;
    }
  }

 private:
  double brake_impulse_ = 0.0;
};

// The worm gear of a non-backdrivable finger drive, on the joint its motor drives: a
// joint-velocity row with at most the hold torque that keeps a load from turning the joint
// against the motor (while the motor closes the joint may not open, while it opens it may not
// close); with the motor's brake (DriveMotor) the joint's velocity then stays between zero and
// the motor's. It keeps the furthest angle reached in the motor's direction and pulls back to
// it (within the slip angle), so that what an unconverged solve lets through in one step does
// not add up to a creep.
class WormLock : public btMultiBodyJointMotor {
 public:
  // `hold_impulse`: the hold torque times the physics step (N m s); `gain_per_s`: the pull back
  // toward the held angle (1/s); `slip_rad`: a lag behind it beyond this is a slip.
  WormLock(btMultiBody* body, int link, double hold_impulse, double gain_per_s, double slip_rad)
      : btMultiBodyJointMotor(body, link, 0.0, 0.0), hold_impulse_(hold_impulse), gain_per_s_(gain_per_s), slip_rad_(slip_rad) {}

  // Once per control cycle. `motor_radps`: the velocity the motor is commanded to turn the joint
  // at (its sign is the direction; 0 keeps the last one); `q_rad`: the joint's angle now.
  void drive(double motor_radps, double q_rad) {
    int direction = motor_radps > 0.0 ? 1 : motor_radps < 0.0 ? -1 : direction_;
    if (direction == 0) direction = 1;
    if (direction != direction_) {
      direction_ = direction;
      held_rad_ = q_rad;
    }
    held_rad_ = direction > 0 ? std::max(held_rad_, q_rad) : std::min(held_rad_, q_rad);
    // A load above the hold torque turns the worm: it then holds where the joint went instead of
    // pulling the link back into whatever overpowered it.
    if (std::fabs(held_rad_ - q_rad) > slip_rad_) held_rad_ = q_rad;
    setVelocityTarget(gain_per_s_ * (held_rad_ - q_rad));
    setMaxAppliedImpulse(hold_impulse_);
  }
  // No hold (the joint is not the one the motor drives).
  void release() {
    direction_ = 0;
    setMaxAppliedImpulse(0.0);
  }

  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override {
    if (direction_ == 0 || !(getMaxAppliedImpulse() > 0.0)) return;  // no row (a gauge skips a zero ceiling)
    const int first = rows.size();
    btMultiBodyJointMotor::createConstraintRows(rows, data, info);
    for (int r = first; r < rows.size(); ++r) {
      rows[r].m_lowerLimit = direction_ > 0 ? btScalar(0) : -getMaxAppliedImpulse();
      rows[r].m_upperLimit = direction_ > 0 ? getMaxAppliedImpulse() : btScalar(0);
    }
  }

 private:
  double hold_impulse_, gain_per_s_, slip_rad_;
  int direction_ = 0;  // 0 released, +1 the motor closes (no opening), -1 it opens (no closing)
  double held_rad_ = 0.0;
};

FingerController::FingerController(const HandArmRig& rig, const FingerControlParams& params)
    : rig_(rig), params_(params) {
  if (!rig.world || !rig.multibody) throw std::invalid_argument("FingerController: the rig needs a world and a multibody");
  physics_dt_ = rig.world->getSolverInfo().m_timeStep;
  // Adds a joint constraint to the world; the controller owns it.
  auto own = [&](auto* c) {
    c->finalizeMultiDof();  // allocates the impulse storage, so torques can be read before a step
    rig.world->addMultiBodyConstraint(c);
    owned_.push_back(c);
    return c;
  };
  auto motor = [&](int link, double max_torque, double brake_torque) {
    auto* m = new DriveMotor(rig.multibody, link, max_torque * physics_dt_);
    m->setBrakeImpulse(brake_torque * physics_dt_);
    return own(m);
  };
  for (const FingerRig& fr : rig.fingers) {
    Finger f;
    f.rig = fr;
    f.torque_limit_nm = rig.finger_torque_limit_nm;
    f.inner_motor = motor(fr.inner_link, f.torque_limit_nm, params.worm_hold_torque_nm);
    f.outer_motor = motor(fr.outer_link, 0.0, params.worm_hold_torque_nm);  // idle while coupled
    f.coupling_max_impulse = fr.coupling ? fr.coupling->getMaxAppliedImpulse() : 0.0;
    if (params.worm_hold_torque_nm > 0.0) {
      auto lock = [&](int link) {
        return own(new WormLock(rig.multibody, link, params.worm_hold_torque_nm * physics_dt_, params.position_gain_per_s, params.worm_slip_rad));
      };
      f.inner_lock = lock(fr.inner_link);
      f.outer_lock = lock(fr.outer_link);
    }
    f.target = rig.multibody->getJointPos(fr.inner_link);
    f.progress_q = f.target;
    fingers_.push_back(f);
  }
  if (rig.spread_link >= 0) {
    spread_motor_ = motor(rig.spread_link, rig.spread_torque_limit_nm, 0.0);
    spread_target_ = rig.multibody->getJointPos(rig.spread_link);
  }
}

FingerController::~FingerController() {
  for (Finger& f : fingers_) setCoupled(f, true);
  for (btMultiBodyJointMotor* m : owned_) {
    rig_.world->removeMultiBodyConstraint(m);
    delete m;
  }
}

void FingerController::setCoupled(Finger& f, bool coupled) {
  if (f.rig.coupling) f.rig.coupling->setMaxAppliedImpulse(coupled ? f.coupling_max_impulse : 0.0);
  f.outer_motor->setMaxAppliedImpulse(coupled ? 0.0 : f.torque_limit_nm * physics_dt_);
}

void FingerController::setTarget(int finger, double inner_rad) {
  Finger& f = fingers_.at(static_cast<std::size_t>(finger));
  if (std::fabs(inner_rad - f.target) > 1e-12) {
    f.target = inner_rad;
    f.reached = false;
    f.stuck = false;
    f.progress_timer = 0.0;
    f.progress_q = innerPosition(finger);
  }
}

void FingerController::setTargets(const std::vector<double>& inner_rad) {
  if (inner_rad.size() != fingers_.size()) throw std::invalid_argument("FingerController::setTargets: one target per finger");
  for (std::size_t i = 0; i < inner_rad.size(); ++i) setTarget(static_cast<int>(i), inner_rad[i]);
}

void FingerController::setSpreadTarget(double rad) { spread_target_ = rad; }

void FingerController::setWaypoints(int finger, const std::vector<double>& inner_rad) {
  if (inner_rad.empty()) throw std::invalid_argument("FingerController::setWaypoints: no waypoints");
  Finger& f = fingers_.at(static_cast<std::size_t>(finger));
  f.waypoints = inner_rad;
  f.waypoint = 0;
  setTarget(finger, inner_rad.front());
}

bool FingerController::advanceWaypoint(int finger) {
  Finger& f = fingers_.at(static_cast<std::size_t>(finger));
  if (f.waypoint + 1 >= static_cast<int>(f.waypoints.size())) return false;
  ++f.waypoint;
  setTarget(finger, f.waypoints[static_cast<std::size_t>(f.waypoint)]);
  return true;
}

void FingerController::setTorqueLimit(int finger, double torque_nm) {
  Finger& f = fingers_.at(static_cast<std::size_t>(finger));
  f.torque_limit_nm = torque_nm;
  // The ceiling applies to the motor that drives the finger: the inner one while coupled, the
  // outer one after the TorqueSwitch broke away (the inner link then holds with hold_torque_nm).
  if (f.broken_away) f.outer_motor->setMaxAppliedImpulse(torque_nm * physics_dt_);
  else f.inner_motor->setMaxAppliedImpulse(torque_nm * physics_dt_);
}

double FingerController::innerPosition(int finger) const {
  return rig_.multibody->getJointPos(fingers_.at(static_cast<std::size_t>(finger)).rig.inner_link);
}
double FingerController::outerPosition(int finger) const {
  return rig_.multibody->getJointPos(fingers_.at(static_cast<std::size_t>(finger)).rig.outer_link);
}
double FingerController::motorPosition(int finger) const {
  const Finger& f = fingers_.at(static_cast<std::size_t>(finger));
  if (!f.broken_away || f.rig.coupling_ratio == 0.0) return innerPosition(finger);
  return f.break_inner + (outerPosition(finger) - f.break_outer) / f.rig.coupling_ratio;
}
double FingerController::spreadPosition() const {
  return rig_.spread_link >= 0 ? rig_.multibody->getJointPos(rig_.spread_link) : 0.0;
}
double FingerController::innerTorque(int finger) const {
  return fingers_.at(static_cast<std::size_t>(finger)).inner_motor->getAppliedImpulse(0) / physics_dt_;
}

bool FingerController::allReached() const {
  return std::all_of(fingers_.begin(), fingers_.end(), [](const Finger& f) { return f.reached; });
}

bool FingerController::spreadReached() const {
  return rig_.spread_link < 0 || std::fabs(spreadPosition() - spread_target_) < params_.reached_tolerance_rad;
}

// Velocity toward a position target: proportional near it, never faster than the speed limit or
// than allows stopping at the target under the acceleration limit.
static double approachVelocity(double error, double gain, double speed, double acceleration) {
  const double magnitude = std::min({gain * std::fabs(error), speed, std::sqrt(2.0 * acceleration * std::fabs(error))});
  return error < 0 ? -magnitude : magnitude;
}

double FingerController::outerTargetAfterBreakaway(const Finger& f) {
  return f.break_outer + (f.target - f.break_inner) * f.rig.coupling_ratio;
}

double FingerController::ramp(double& current, double desired, double dt_s) const {
  const double step = params_.max_acceleration_radps2 * dt_s;
  current += std::clamp(desired - current, -step, step);
  return current;
}

void FingerController::update(double dt_s) {
  const double gain = params_.position_gain_per_s;
  for (std::size_t i = 0; i < fingers_.size(); ++i) {
    Finger& f = fingers_[i];
    const double q = innerPosition(static_cast<int>(i));
    const double qo = outerPosition(static_cast<int>(i));
    bool outer_driven = false;  // the motor drives the outer link (after a breakaway), not the inner
    const bool opening = f.target < q - params_.reached_tolerance_rad;
    if (!f.broken_away && !opening && f.rig.coupling &&
        std::fabs(innerTorque(static_cast<int>(i))) >= params_.breakaway_torque_nm && f.target > q) {
      // TorqueSwitch: the inner link locks, the outer link is driven on its own.
      f.broken_away = true;
      f.break_inner = q;
      f.break_outer = qo;
      setCoupled(f, false);
      f.inner_motor->setMaxAppliedImpulse(params_.hold_torque_nm * physics_dt_);
    }
    if (f.broken_away && opening && !f.reengaging) f.reengaging = true;
    if (f.broken_away) {
      if (f.reengaging) {
        // Re-engage where the outer link meets the coupling line, and nothing closes on the way:
        // an outer link more closed than the line opens back onto it (the inner link held); one
        // pushed more open than the line by a load (the drive yields at its torque ceiling) stays
        // where it is while the inner link opens down to it. Closing it back onto the line
        // instead swept a released object across the table (a Maglite rolled 29 cm).
        const double ratio = f.rig.coupling_ratio;
        const double coupled_qo = ratio * q;
        if (qo >= coupled_qo || ratio <= 0.0) {
          outer_driven = true;
          f.inner_velocity = 0.0;
          f.outer_motor->setVelocityTarget(ramp(
              f.outer_velocity, approachVelocity(coupled_qo - qo, gain, params_.closing_speed_radps, params_.max_acceleration_radps2), dt_s));
        } else {
          // The inner link goes no lower than its target: reached there first, the finger stays
          // broken away from where it now is (the motor at its target, the outer link as it lies).
          const double line_meets_outer = qo / ratio;  // inner angle (rad) where the line meets the outer link
          const double inner_goal = std::max(f.target, line_meets_outer);
          f.outer_motor->setVelocityTarget(ramp(f.outer_velocity, 0.0, dt_s));
          ramp(f.inner_velocity, approachVelocity(inner_goal - q, gain, params_.closing_speed_radps, params_.max_acceleration_radps2), dt_s);
          if (f.target > line_meets_outer && std::fabs(f.target - q) < params_.reached_tolerance_rad) {
            f.reengaging = false;
            f.break_inner = q;
            f.break_outer = qo;
          }
        }
        f.inner_motor->setVelocityTarget(f.inner_velocity);
        if (f.reengaging && std::fabs(qo - coupled_qo) < params_.reengage_tolerance_rad) {
          f.broken_away = false;
          f.reengaging = false;
          setCoupled(f, true);
          f.inner_motor->setMaxAppliedImpulse(f.torque_limit_nm * physics_dt_);
        }
      } else {
        // The inner link is held where it broke away, with position feedback like the coupled
        // drive's: a velocity target of zero alone lets a held load creep it open.
        f.inner_velocity = approachVelocity(f.break_inner - q, gain, params_.closing_speed_radps, params_.max_acceleration_radps2);
        f.inner_motor->setVelocityTarget(f.inner_velocity);
        // The motor's remaining travel goes to the outer link through its own gearing: an inner
        // target `target` (the motor's position in inner-joint units) puts the outer link at
        // break_outer + (target - break_inner) x coupling_ratio, reached at the speed the outer
        // link had while coupled.
        const double ratio = f.rig.coupling_ratio;
        f.outer_velocity = ramp(f.outer_velocity,
                                approachVelocity(outerTargetAfterBreakaway(f) - qo, gain, params_.closing_speed_radps * ratio,
                                                 params_.max_acceleration_radps2 * ratio),
                                dt_s);
        f.outer_motor->setVelocityTarget(f.outer_velocity);
        outer_driven = true;
      }
    }
    if (!f.broken_away) {
      f.inner_motor->setVelocityTarget(ramp(
          f.inner_velocity, approachVelocity(f.target - q, gain, params_.closing_speed_radps, params_.max_acceleration_radps2), dt_s));
      f.outer_velocity = 0.0;
      outer_driven = false;
    }
    if (f.inner_lock) {
      // The worm gear sits on the joint the motor drives; the other one is held otherwise (the
      // inner link after a breakaway by the TorqueSwitch, the outer link while coupled by the
      // coupling).
      if (outer_driven) {
        f.inner_lock->release();
        f.outer_lock->drive(f.outer_velocity, qo);
      } else {
        f.outer_lock->release();
        f.inner_lock->drive(f.inner_velocity, q);
      }
    }
    // Flags.
    // The hand's position sensor is on the motor: after a breakaway the motor reaches its target
    // when the outer link reaches the matching angle.
    f.reached = f.broken_away ? !f.reengaging && std::fabs(outerTargetAfterBreakaway(f) - qo) <
                                                     params_.reached_tolerance_rad * f.rig.coupling_ratio
                              : std::fabs(f.target - q) < params_.reached_tolerance_rad;
    if (f.reached) {
      f.stuck = false;
      f.progress_timer = 0.0;
      f.progress_q = q;
    } else {
      const double progress = f.broken_away ? std::fabs(qo - f.progress_q) : std::fabs(q - f.progress_q);
      if (progress > params_.stuck_progress_rad) {
        f.progress_q = f.broken_away ? qo : q;
        f.progress_timer = 0.0;
        f.stuck = false;
      } else {
        f.progress_timer += dt_s;
        if (f.progress_timer >= params_.stuck_time_s) f.stuck = true;
      }
    }
  }
  if (spread_motor_) {
    const double q = spreadPosition();
    spread_motor_->setVelocityTarget(ramp(
        spread_velocity_, approachVelocity(spread_target_ - q, gain, params_.spread_speed_radps, params_.max_acceleration_radps2), dt_s));
  }
}

}  // namespace grasplab

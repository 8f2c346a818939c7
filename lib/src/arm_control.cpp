#include "grasplab/arm_control.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <stdexcept>

#include "rotation_angle.hpp"

namespace grasplab {

namespace {

KDL::Vector toKdl(const btVector3& v) { return KDL::Vector(v.x(), v.y(), v.z()); }
KDL::Rotation toKdl(const btMatrix3x3& m) {
  return KDL::Rotation(m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2]);
}
KDL::Frame toKdl(const btTransform& t) { return KDL::Frame(toKdl(t.getBasis()), toKdl(t.getOrigin())); }
btTransform toBullet(const KDL::Frame& f) {
  const KDL::Rotation& r = f.M;
  return btTransform(btMatrix3x3(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                     btVector3(f.p.x(), f.p.y(), f.p.z()));
}

KDL::RigidBodyInertia linkInertia(const btMultibodyLink& l) {
  return KDL::RigidBodyInertia(l.m_mass, KDL::Vector::Zero(),
                               KDL::RotationalInertia(l.m_inertiaLocal.x(), l.m_inertiaLocal.y(), l.m_inertiaLocal.z(), 0, 0, 0));
}

// Orientation error as a rotation vector (rad) taking `actual` to `reference`.
btVector3 rotationError(const btMatrix3x3& reference, const btMatrix3x3& actual) {
  btQuaternion q;
  (reference * actual.transpose()).getRotation(q);
  if (q.w() < 0) q = -q;
  const double angle = rotationAngle(q);
  const btVector3 axis(q.x(), q.y(), q.z());
  return axis.length() < 1e-15 ? btVector3(0, 0, 0) : axis.normalized() * angle;
}

btVector3 clampLength(const btVector3& v, double max) {
  const double l = v.length();
  return l > max ? v * (max / l) : v;
}

}  // namespace

struct OperationalSpaceController::Impl {
  HandArmRig rig;
  OscParams params;
  double hold_gain_position = 0.0, hold_gain_orientation = 0.0;  // 1/s, setHoldGains
  btTransform world_T_base;
  std::vector<int> path;    // Bullet links from the base's child to the tip
  KDL::Chain chain;         // base principal frame -> ... -> tip -> control frame
  int tip_segment = -1;
  KDL::RigidBodyInertia tip_own;
  std::unique_ptr<KDL::ChainDynParam> dyn;
  std::unique_ptr<KDL::ChainJntToJacSolver> jac;
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk;
  KDL::Vector gravity_base;
  Twist target;             // commanded twist, base frame
  Twist command;            // rate-limited toward target, base frame
  std::vector<double> extra_null;
  btTransform reference;    // control frame in base, integrated command
  std::vector<double> prev_qdot_d;
  btVector3 up_base{0, 0, 1};  // unit, against gravity, base frame
  double held_load_velocity = 0.0;  // u, m/s along up_base
  bool have_prev = false;
  std::vector<double> payload_q;  // hand joint positions the payload was computed at

  void buildSolvers() {
    dyn = std::make_unique<KDL::ChainDynParam>(chain, gravity_base);
    jac = std::make_unique<KDL::ChainJntToJacSolver>(chain);
    fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(chain);
  }
  KDL::JntArray toArray(const std::vector<double>& v) const {
    KDL::JntArray a(static_cast<unsigned>(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i) a(static_cast<unsigned>(i)) = v[i];
    return a;
  }
  btTransform controlInBase(const std::vector<double>& q) const {
    KDL::Frame f;
    fk->JntToCart(toArray(q), f);
    return toBullet(f);
  }
};

OperationalSpaceController::OperationalSpaceController(const HandArmRig& rig, const btVector3& gravity_world,
                                                       const OscParams& params)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.rig = rig;
  s.params = params;
  s.hold_gain_position = s.hold_gain_orientation = params.pose_hold_gain_per_s;
  btMultiBody& mb = *rig.multibody;
  if (!mb.hasFixedBase()) throw std::invalid_argument("OperationalSpaceController: the arm needs a fixed base");
  s.world_T_base = mb.getBaseWorldTransform();
  s.gravity_base = toKdl(s.world_T_base.getBasis().transpose() * gravity_world);
  if (gravity_world.length() > 0) s.up_base = -(s.world_T_base.getBasis().transpose() * gravity_world).normalized();
  for (int l = rig.tip_link; l >= 0; l = mb.getParent(l)) s.path.push_back(l);
  std::reverse(s.path.begin(), s.path.end());
  std::vector<int> movable;
  for (int l : s.path) {
    const btMultibodyLink& link = mb.getLink(l);
    const btMatrix3x3 r_pc = btMatrix3x3(link.m_zeroRotParentToThis.inverse());
    const KDL::Vector origin = toKdl(link.m_eVector);
    const KDL::Frame f_tip(toKdl(r_pc), toKdl(link.m_eVector + r_pc * link.m_dVector));
    KDL::Joint joint(KDL::Joint::None);
    if (link.m_jointType == btMultibodyLink::eRevolute) {
      joint = KDL::Joint("j" + std::to_string(l), origin, toKdl(r_pc * link.getAxisTop(0)), KDL::Joint::RotAxis);
      movable.push_back(l);
    } else if (link.m_jointType == btMultibodyLink::ePrismatic) {
      joint = KDL::Joint("j" + std::to_string(l), origin, toKdl(r_pc * link.getAxisBottom(0)), KDL::Joint::TransAxis);
      movable.push_back(l);
    } else if (link.m_jointType != btMultibodyLink::eFixed) {
      throw std::invalid_argument("OperationalSpaceController: only revolute, prismatic and fixed joints on the arm");
    }
    s.chain.addSegment(KDL::Segment("l" + std::to_string(l), joint, f_tip, linkInertia(link)));
  }
  if (movable != rig.arm_links)
    throw std::invalid_argument("OperationalSpaceController: the rig's arm joints are not the movable joints from base to tip");
  s.tip_segment = static_cast<int>(s.chain.getNrOfSegments()) - 1;
  s.tip_own = linkInertia(mb.getLink(rig.tip_link));
  s.chain.addSegment(KDL::Segment("control", KDL::Joint(KDL::Joint::None), toKdl(rig.control_in_tip)));
  refreshPayload();
  const std::size_t n = rig.arm_links.size();
  tau_.assign(n, 0.0);
  qdot_d_.assign(n, 0.0);
  s.extra_null.assign(n, 0.0);
  std::vector<double> q(n);
  for (std::size_t i = 0; i < n; ++i) q[i] = mb.getJointPos(rig.arm_links[i]);
  reset(q);
}

OperationalSpaceController::~OperationalSpaceController() = default;

double OperationalSpaceController::heldLoadVelocity() const { return impl_->held_load_velocity; }

int OperationalSpaceController::dof() const { return static_cast<int>(impl_->rig.arm_links.size()); }

void OperationalSpaceController::refreshPayload() {
  Impl& s = *impl_;
  btMultiBody& mb = *s.rig.multibody;
  btAlignedObjectArray<btQuaternion> sq;
  btAlignedObjectArray<btVector3> sm;
  mb.forwardKinematics(sq, sm);
  const btTransform world_T_tip = mb.getLink(s.rig.tip_link).m_cachedWorldTransform;
  KDL::RigidBodyInertia total = s.tip_own;
  s.payload_q.clear();
  for (int l = s.rig.tip_link + 1; l < mb.getNumLinks(); ++l) {
    // descendants of the tip (Bullet orders parents before children)
    int a = l;
    while (a >= 0 && a != s.rig.tip_link) a = mb.getParent(a);
    if (a != s.rig.tip_link) continue;
    const btTransform tip_T_link = world_T_tip.inverse() * mb.getLink(l).m_cachedWorldTransform;
    total = total + toKdl(tip_T_link) * linkInertia(mb.getLink(l));
    if (mb.getLink(l).m_dofCount > 0) s.payload_q.push_back(mb.getJointPos(l));
  }
  s.chain.segments[static_cast<std::size_t>(s.tip_segment)].setInertia(total);
  // The KDL solvers hold a reference to the chain and read segment inertias on every call, so
  // they are built once and see the new payload without being rebuilt.
  if (!s.dyn) s.buildSolvers();
}

void OperationalSpaceController::reset(const std::vector<double>& q) {
  Impl& s = *impl_;
  s.reference = s.controlInBase(q);
  s.command = Twist{};
  s.target = Twist{};
  s.have_prev = false;
  s.held_load_velocity = 0.0;
  std::fill(qdot_d_.begin(), qdot_d_.end(), 0.0);
}

void OperationalSpaceController::setHandTwist(const Twist& twist, TwistFrame frame) {
  Impl& s = *impl_;
  if (frame == TwistFrame::World) {
    const btMatrix3x3 r = s.world_T_base.getBasis().transpose();
    s.target = Twist{r * twist.linear, r * twist.angular};
  } else {
    const btMatrix3x3 r = s.reference.getBasis();  // palm axes (of the reference pose) in base
    s.target = Twist{r * twist.linear, r * twist.angular};
  }
}

void OperationalSpaceController::setHoldGains(double position_per_s, double orientation_per_s) {
  impl_->hold_gain_position = position_per_s >= 0 ? position_per_s : impl_->params.pose_hold_gain_per_s;
  impl_->hold_gain_orientation = orientation_per_s >= 0 ? orientation_per_s : impl_->params.pose_hold_gain_per_s;
}

void OperationalSpaceController::setNullspaceVelocity(const std::vector<double>& qdot) {
  if (qdot.size() != impl_->extra_null.size()) throw std::invalid_argument("setNullspaceVelocity: one value per arm joint");
  impl_->extra_null = qdot;
}

const std::vector<double>& OperationalSpaceController::update(const std::vector<double>& q, const std::vector<double>& qdot,
                                                              double dt_s) {
  Impl& s = *impl_;
  const std::size_t n = s.rig.arm_links.size();
  if (q.size() != n || qdot.size() != n) throw std::invalid_argument("OperationalSpaceController::update: one value per arm joint");
  // Refresh the lumped hand when the fingers have moved.
  {
    btMultiBody& mb = *s.rig.multibody;
    std::size_t k = 0;
    double moved = 0.0;
    for (int l = s.rig.tip_link + 1; l < mb.getNumLinks() && k < s.payload_q.size(); ++l)
      if (mb.getLink(l).m_dofCount > 0) moved = std::max(moved, std::fabs(mb.getJointPos(l) - s.payload_q[k++]));
    if (moved > 0.01) refreshPayload();
  }
  const KDL::JntArray qa = s.toArray(q);
  KDL::Jacobian j(static_cast<unsigned>(n));
  s.jac->JntToJac(qa, j);
  KDL::Frame pose;
  s.fk->JntToCart(qa, pose);
  const btTransform actual = toBullet(pose);

  // Rate-limit the command toward the target.
  s.command.linear += clampLength(s.target.linear - s.command.linear, s.params.max_linear_acceleration_mps2 * dt_s);
  s.command.angular += clampLength(s.target.angular - s.command.angular, s.params.max_angular_acceleration_radps2 * dt_s);
  // Integrate the command into the reference pose and correct drift toward it (saturated).
  s.reference.getOrigin() += s.command.linear * dt_s;
  const double w = s.command.angular.length();
  if (w > 0) s.reference.setBasis(btMatrix3x3(btQuaternion(s.command.angular / w, w * dt_s)) * s.reference.getBasis());
  btVector3 e_pos = s.reference.getOrigin() - actual.getOrigin();
  btVector3 e_rot = rotationError(s.reference.getBasis(), actual.getBasis());
  if (e_pos.length() > s.params.pose_hold_max_error_m) {
    // Let the reference follow the hand beyond the saturation limit (no wind-up).
    e_pos = clampLength(e_pos, s.params.pose_hold_max_error_m);
    s.reference.setOrigin(actual.getOrigin() + e_pos);
  }
  if (e_rot.length() > s.params.pose_hold_max_error_rad) {
    e_rot = clampLength(e_rot, s.params.pose_hold_max_error_rad);
    const double a = e_rot.length();
    s.reference.setBasis(btMatrix3x3(btQuaternion(e_rot / a, a)) * actual.getBasis());
  }
  const btVector3 v_asked = s.command.linear + s.hold_gain_position * e_pos;
  const btVector3 om = s.command.angular + s.hold_gain_orientation * e_rot;

  Eigen::Matrix<double, 6, Eigen::Dynamic> J = j.data;
  // Held-load compensation: integrate the upward velocity the hand falls short of (one-sided).
  if (s.params.load_integral_gain_per_s > 0) {
    const Eigen::Vector3d v_now = J.topRows(3) * Eigen::Map<const Eigen::VectorXd>(qdot.data(), static_cast<Eigen::Index>(n));
    const double shortfall = v_asked.dot(s.up_base) - btVector3(v_now.x(), v_now.y(), v_now.z()).dot(s.up_base);
    s.held_load_velocity = std::clamp(s.held_load_velocity + s.params.load_integral_gain_per_s * shortfall * dt_s, 0.0,
                                      s.params.load_integral_max_mps);
  }
  const btVector3 v = v_asked + s.up_base * s.held_load_velocity;
  Eigen::Matrix<double, 6, 1> xdot;
  xdot << v.x(), v.y(), v.z(), om.x(), om.y(), om.z();
  const double mu2 = s.params.pseudoinverse_damping * s.params.pseudoinverse_damping;
  const Eigen::Matrix<double, 6, 6> jjt = J * J.transpose() + mu2 * Eigen::Matrix<double, 6, 6>::Identity();
  const Eigen::MatrixXd jpinv = J.transpose() * jjt.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
  Eigen::VectorXd qd = jpinv * xdot;
  Eigen::VectorXd null(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double lo = s.rig.arm_lower_rad[i], hi = s.rig.arm_upper_rad[i];
    const double range = hi - lo;
    // H(q) = -sum ((q - mid) / range)^2: grad H pushes each joint toward the middle of its range.
    const double grad = range < 1e6 ? -2.0 * (q[i] - 0.5 * (lo + hi)) / (range * range) : 0.0;
    null(static_cast<Eigen::Index>(i)) = s.params.nullspace_gain * grad + s.extra_null[i];
  }
  const Eigen::MatrixXd projector = Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n)) - jpinv * J;
  qd += projector * null;

  for (std::size_t i = 0; i < n; ++i) qdot_d_[i] = qd(static_cast<Eigen::Index>(i));
  std::vector<double> qdd(n, 0.0);
  if (s.have_prev && dt_s > 0)
    for (std::size_t i = 0; i < n; ++i)
      qdd[i] = std::clamp((qdot_d_[i] - s.prev_qdot_d[i]) / dt_s, -s.params.max_qddot_radps2, s.params.max_qddot_radps2);
  s.prev_qdot_d = qdot_d_;
  s.have_prev = true;

  KDL::JntSpaceInertiaMatrix m(static_cast<unsigned>(n));
  KDL::JntArray c(static_cast<unsigned>(n)), g(static_cast<unsigned>(n));
  s.dyn->JntToMass(qa, m);
  s.dyn->JntToCoriolis(qa, s.toArray(qdot), c);
  s.dyn->JntToGravity(qa, g);
  // K = gain * M(q): the velocity error decays at `gain` in every direction of joint space,
  // whatever the arm's inertia coupling (a diagonal K can be unstable for a coupled arm).
  for (std::size_t i = 0; i < n; ++i) {
    double t = c(static_cast<unsigned>(i)) + g(static_cast<unsigned>(i));
    for (std::size_t k = 0; k < n; ++k)
      t += m(static_cast<unsigned>(i), static_cast<unsigned>(k)) * (qdd[k] + s.params.velocity_gain_per_s * (qdot_d_[k] - qdot[k]));
    tau_[i] = std::clamp(t, -s.rig.arm_torque_limits_nm[i], s.rig.arm_torque_limits_nm[i]);
  }
  return tau_;
}

void OperationalSpaceController::applyTorques() const {
  const HandArmRig& rig = impl_->rig;
  for (std::size_t i = 0; i < rig.arm_links.size(); ++i) addJointTorqueAsLinkPair(*rig.multibody, rig.arm_links[i], tau_[i]);
}

double OperationalSpaceController::solveIk(const btTransform& target_world, std::vector<double>& q, double* rotation_error,
                                           int max_iterations) const {
  const Impl& s = *impl_;
  const std::size_t n = s.rig.arm_links.size();
  const btTransform target = s.world_T_base.inverse() * target_world;
  double e_pos = 1e9, e_rot = 1e9;
  for (int it = 0; it < max_iterations; ++it) {
    const btTransform actual = s.controlInBase(q);
    const btVector3 dp = target.getOrigin() - actual.getOrigin();
    const btVector3 dr = rotationError(target.getBasis(), actual.getBasis());
    e_pos = dp.length();
    e_rot = dr.length();
    if (e_pos < 1e-7 && e_rot < 1e-7) break;
    KDL::Jacobian j(static_cast<unsigned>(n));
    s.jac->JntToJac(s.toArray(q), j);
    Eigen::Matrix<double, 6, Eigen::Dynamic> J = j.data;
    Eigen::Matrix<double, 6, 1> err;
    err << dp.x(), dp.y(), dp.z(), dr.x(), dr.y(), dr.z();
    const Eigen::Matrix<double, 6, 6> jjt = J * J.transpose() + 1e-4 * Eigen::Matrix<double, 6, 6>::Identity();
    const Eigen::VectorXd dq = J.transpose() * jjt.ldlt().solve(err);
    for (std::size_t i = 0; i < n; ++i)
      q[i] = std::clamp(q[i] + dq(static_cast<Eigen::Index>(i)), s.rig.arm_lower_rad[i], s.rig.arm_upper_rad[i]);
  }
  if (rotation_error) *rotation_error = e_rot;
  return e_pos;
}

btTransform OperationalSpaceController::controlFramePose(const std::vector<double>& q) const {
  return impl_->world_T_base * impl_->controlInBase(q);
}

void OperationalSpaceController::dynamics(const std::vector<double>& q, const std::vector<double>& qdot,
                                          std::vector<double>& mass, std::vector<double>& coriolis,
                                          std::vector<double>& gravity) const {
  const Impl& s = *impl_;
  const unsigned n = static_cast<unsigned>(s.rig.arm_links.size());
  KDL::JntSpaceInertiaMatrix m(n);
  KDL::JntArray c(n), g(n);
  s.dyn->JntToMass(s.toArray(q), m);
  s.dyn->JntToCoriolis(s.toArray(q), s.toArray(qdot), c);
  s.dyn->JntToGravity(s.toArray(q), g);
  mass.assign(n * n, 0.0);
  coriolis.assign(n, 0.0);
  gravity.assign(n, 0.0);
  for (unsigned i = 0; i < n; ++i) {
    coriolis[i] = c(i);
    gravity[i] = g(i);
    for (unsigned k = 0; k < n; ++k) mass[i * n + k] = m(i, k);
  }
}

}  // namespace grasplab

#include "grasplab/robot_session.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "grasplab/ground_truth.hpp"
#include "grasplab/hand_kinematics.hpp"

namespace grasplab {

namespace {
void put(double* out, const btVector3& v) {
  out[0] = v.x();
  out[1] = v.y();
  out[2] = v.z();
}
void put(double* out, const btQuaternion& q) {
  out[0] = q.x();
  out[1] = q.y();
  out[2] = q.z();
  out[3] = q.w();
}
}  // namespace

bool controlPeriodInWholeSteps(double control_period_s, double time_step_s) {
  if (!(control_period_s > 0.0) || !(time_step_s > 0.0)) return false;
  const double steps = control_period_s / time_step_s;
  return steps >= 1.0 - 1e-9 && std::fabs(steps - std::round(steps)) <= 1e-9 * steps;
}

RobotSession::RobotSession(World& world, Body& robot, const SessionParams& params, const RigNames& names)
    : world_(world), robot_(robot), params_(params), rig_(makeRig(world, robot, names)) {
  if (!controlPeriodInWholeSteps(params.control_period_s, world.settings().time_step_s))
    throw std::invalid_argument("RobotSession: the control period (" + std::to_string(params.control_period_s) +
                                " s) is not a whole number of physics steps (" + std::to_string(world.settings().time_step_s) + " s)");
  encoders_ = std::make_unique<JointEncoders>(*rig_.multibody, rig_.arm_links, params.arm_encoder_bias_rad);
  ft_ = std::make_unique<WristForceTorqueSensor>(rig_, params.wrist_ft, params.seed);
  strain_ = std::make_unique<StrainGauges>(rig_, params.strain, params.seed);
  const btVector3 g(world.settings().gravity_mps2[0], world.settings().gravity_mps2[1], world.settings().gravity_mps2[2]);
  arm_ = std::make_unique<OperationalSpaceController>(rig_, g, params.arm);
  fingers_ = std::make_unique<FingerController>(rig_, params.fingers);
  // The sensor frame and the palm frame are both on the hand side of the sensor's fixed joint:
  // their relation is fixed, taken here from the links' current poses (the same link's
  // principal frame when the sensor's link is the tip link).
  sensor_in_palm_ = rig_.control_in_tip.inverse() * rig_.sensor_in_link;
  if (rig_.wrist_sensor_link >= 0 && rig_.wrist_sensor_link != rig_.tip_link) {
    robot_.syncKinematics();
    const btTransform palm = rig_.multibody->getLink(rig_.tip_link).m_cachedWorldTransform * rig_.control_in_tip;
    const btTransform sensor = rig_.multibody->getLink(rig_.wrist_sensor_link).m_cachedWorldTransform * rig_.sensor_in_link;
    sensor_in_palm_ = palm.inverse() * sensor;
  }
}

RobotSession::~RobotSession() = default;

bool RobotSession::placePalm(const btTransform& palm_world, std::string* why) {
  btMultiBody& mb = *rig_.multibody;
  std::vector<double> q(rig_.arm_links.size());
  for (std::size_t i = 0; i < q.size(); ++i) q[i] = mb.getJointPos(rig_.arm_links[i]);
  double rot_error = 0.0;
  const double pos_error = arm_->solveIk(palm_world, q, &rot_error);
  for (std::size_t i = 0; i < q.size(); ++i) {
    mb.setJointPos(rig_.arm_links[i], q[i]);
    mb.setJointVel(rig_.arm_links[i], 0.0);
  }
  robot_.syncKinematics();
  arm_->refreshPayload();
  arm_->reset(encoders_->positions());
  if (pos_error > 1e-4 || rot_error > 1e-3) {
    if (why) {
      std::ostringstream msg;
      msg << std::fixed << std::setprecision(1) << "the palm pose is out of reach (residual " << pos_error * 1e3 << " mm, "
          << rot_error * 180.0 / M_PI << " deg)";
      *why = msg.str();
    }
    return false;
  }
  // A launch that puts the arm or hand inside the object or the table is no launch: the solver
  // would throw the two apart. Deeper than the collision margin counts.
  const std::vector<ContactPoint> deep = world_.penetrations(robot_.index(), world_.settings().collision_margin_m);
  if (!deep.empty()) {
    const ContactPoint& worst =
        *std::min_element(deep.begin(), deep.end(), [](const ContactPoint& a, const ContactPoint& b) { return a.distance_m < b.distance_m; });
    const Body& other = world_.body(worst.body_b);
    if (why) {
      std::ostringstream msg;
      msg << std::fixed << std::setprecision(1) << "the robot would start inside '" << other.name() << "' ("
          << robot_.model().links[static_cast<std::size_t>(worst.link_a)].name << " " << -worst.distance_m * 1e3 << " mm into "
          << other.model().links[static_cast<std::size_t>(worst.link_b)].name << ")";
      *why = msg.str();
    }
    return false;
  }
  return true;
}

void RobotSession::setPreshape(const HandPreshape& preshape) {
  const RobotModel& m = robot_.model();
  auto set = [&](int link, double q) {
    const int joint = m.links[static_cast<std::size_t>(link + 1)].parent_joint;
    robot_.resetJointPosition(joint, q);
  };
  if (rig_.spread_link >= 0) set(rig_.spread_link, preshape.spread_rad);
  for (std::size_t f = 0; f < rig_.fingers.size(); ++f) set(rig_.fingers[f].inner_link, preshape.inner_rad[f]);
  fingers_->setSpreadTarget(preshape.spread_rad);
  for (std::size_t f = 0; f < rig_.fingers.size(); ++f) fingers_->setTarget(static_cast<int>(f), preshape.inner_rad[f]);
  arm_->refreshPayload();
}

double RobotSession::time() const { return world_.time(); }

namespace {

void copyReason(grasplab_grasp_plan& plan, const std::string& text) {
  const std::size_t n = std::min(text.size(), sizeof plan.reason - 1);
  std::copy(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(n), plan.reason);
  plan.reason[n] = '\0';
}

// The C entry of the planning service: request -> GraspPlannerParams -> plan.
int planGraspEntry(void* context, const grasplab_grasp_request* request, grasplab_grasp_plan* plan) {
  if (!plan) return 1;
  *plan = grasplab_grasp_plan{};
  plan->struct_size = sizeof *plan;
  if (!request || request->struct_size != sizeof *request) {
    copyReason(*plan, "request struct size mismatch");
    return 1;
  }
  try {
    const auto& service = *static_cast<const RobotSession::GraspPlanningService*>(context);
    GraspPlannerParams p;
    p.samples = static_cast<int>(std::min<uint32_t>(request->samples, 100000));
    p.table_margin_m = request->table_margin_m;
    p.friction = request->friction;
    p.min_quality = request->min_quality;
    p.max_tilt_rad = request->max_tilt_rad;
    p.max_roll_rad = request->max_roll_rad;
    p.max_spread_rad = request->max_spread_rad;
    p.axial_range_m = request->axial_range_m;
    p.standoff_max_m = request->standoff_max_m;
    p.open_inner_min_rad = request->open_inner_min_rad;
    p.open_inner_max_rad = request->open_inner_max_rad;
    p.approach_distance_m = request->approach_distance_m;
    p.approach_clearance_m = request->approach_clearance_m;
    p.rank_by_lift = request->rank_by_lift != 0;
    p.robust_candidates = static_cast<int>(std::min<uint32_t>(request->robust_candidates, 100000));
    p.robust_offset_m = request->robust_offset_m;
    p.robust_yaw_rad = request->robust_yaw_rad;
    const GraspPlanResult r = service(p);
    plan->found = r.found ? 1 : 0;
    copyReason(*plan, r.reason);
    const PlannedGrasp& g = r.best;
    for (int k = 0; k < 3; ++k) plan->palm_position_m[k] = g.palm_world.getOrigin()[k];
    const btQuaternion o = g.palm_world.getRotation();
    plan->palm_orientation_xyzw[0] = o.x(), plan->palm_orientation_xyzw[1] = o.y();
    plan->palm_orientation_xyzw[2] = o.z(), plan->palm_orientation_xyzw[3] = o.w();
    plan->spread_rad = g.spread_rad;
    plan->open_inner_rad = g.open_inner_rad;
    for (int f = 0; f < GRASPLAB_FINGERS; ++f) {
      plan->finger_inner_rad[f] = g.inner_rad[static_cast<std::size_t>(f)];
      plan->finger_outer_rad[f] = g.outer_rad[static_cast<std::size_t>(f)];
    }
    plan->quality = g.quality;
    plan->lift_capacity = g.lift_capacity;
    plan->table_clearance_m = g.table_clearance_m;
    plan->robust_score = g.robust_score;
    plan->candidates = static_cast<uint32_t>(r.candidates);
    plan->near_table = static_cast<uint32_t>(r.near_table);
    plan->hits_object = static_cast<uint32_t>(r.hits_object);
    plan->low_quality = static_cast<uint32_t>(r.low_quality);
    return 0;
  } catch (const std::exception& e) {
    copyReason(*plan, e.what());
  }
  return 1;
}

}  // namespace

void RobotSession::setGraspPlanner(GraspPlanningService planner) {
  planner_ = std::move(planner);
  services_ = grasplab_host_services{};
  services_.struct_size = sizeof services_;
  services_.context = &planner_;
  services_.plan_grasp = &planGraspEntry;
}

grasplab_sensor_frame RobotSession::sense(double primitive_time_s) {
  grasplab_sensor_frame f{};
  f.struct_size = sizeof f;
  f.time_s = primitive_time_s;
  last_wrench_ = ft_->read(params_.control_period_s);
  put(f.wrist_force_n, last_wrench_.force);
  put(f.wrist_torque_nm, last_wrench_.torque);
  const std::vector<int>& counts = strain_->read(params_.control_period_s);
  for (std::size_t i = 0; i < counts.size() && i < GRASPLAB_FINGERS; ++i) f.strain_counts[i] = counts[i];
  for (int i = 0; i < fingers_->fingerCount() && i < GRASPLAB_FINGERS; ++i) {
    f.finger_inner_rad[i] = fingers_->innerPosition(i);
    f.finger_outer_rad[i] = fingers_->outerPosition(i);
    f.finger_motor_rad[i] = fingers_->motorPosition(i);
    f.finger_reached[i] = fingers_->reached(i);
    f.finger_stuck[i] = fingers_->stuck(i);
    f.finger_broken_away[i] = fingers_->brokenAway(i);
  }
  f.spread_rad = fingers_->spreadPosition();
  const std::vector<double> q = encoders_->positions(), qd = encoders_->velocities();
  f.arm_joint_count = static_cast<uint32_t>(std::min<std::size_t>(q.size(), GRASPLAB_MAX_ARM_JOINTS));
  for (uint32_t i = 0; i < f.arm_joint_count; ++i) f.arm_q_rad[i] = q[i], f.arm_qdot_radps[i] = qd[i];
  const btTransform palm = arm_->controlFramePose(q);  // from encoders (with their bias)
  put(f.palm_position_m, palm.getOrigin());
  put(f.palm_orientation_xyzw, palm.getRotation());
  if (rig_.fingers.size() == 3) {
    const auto tips = fingertipsInPalm(rig_);
    for (int i = 0; i < 3; ++i) put(f.fingertip_palm_m[i], tips[static_cast<std::size_t>(i)]);
  }
  put(f.sensor_in_palm_xyzw, sensor_in_palm_.getRotation());
  put(f.sensor_in_palm_m, sensor_in_palm_.getOrigin());
  put(f.object_position_m, perception_.object_pose.getOrigin());
  put(f.object_orientation_xyzw, perception_.object_pose.getRotation());
  put(f.surface_point_m, perception_.surface_point);
  put(f.surface_normal, perception_.surface_normal);
  f.services = planner_ ? &services_ : nullptr;
  if (params_.grant_ground_truth) {
    f.has_ground_truth = 1;
    if (object_) {
      put(f.true_object_position_m, object_->rootPose().getOrigin());
      put(f.true_object_orientation_xyzw, object_->rootPose().getRotation());
    }
    const GroundTruthContacts c = measureContactForces(world_.bullet(), rig_);
    for (std::size_t i = 0; i < c.finger_normal_force_n.size() && i < GRASPLAB_FINGERS; ++i)
      f.true_finger_force_n[i] = c.finger_normal_force_n[i];
  }
  return f;
}

void RobotSession::actuate(const grasplab_command& c) {
  if (c.flags & GRASPLAB_COMMAND_HAND_TWIST)
    arm_->setHandTwist(Twist{btVector3(c.twist_linear_mps[0], c.twist_linear_mps[1], c.twist_linear_mps[2]),
                             btVector3(c.twist_angular_radps[0], c.twist_angular_radps[1], c.twist_angular_radps[2])},
                       c.twist_frame == 1 ? TwistFrame::World : TwistFrame::Palm);
  if (c.flags & GRASPLAB_COMMAND_FINGER_TARGETS)
    for (int i = 0; i < fingers_->fingerCount() && i < GRASPLAB_FINGERS; ++i) fingers_->setTarget(i, c.finger_target_rad[i]);
  if (c.flags & GRASPLAB_COMMAND_SPREAD) fingers_->setSpreadTarget(c.spread_target_rad);
  if (c.flags & GRASPLAB_COMMAND_ARM_HOLD) arm_->setHoldGains(c.arm_hold_gain_per_s[0], c.arm_hold_gain_per_s[1]);
  if (c.flags & GRASPLAB_COMMAND_FINGER_TORQUE)
    for (int i = 0; i < fingers_->fingerCount() && i < GRASPLAB_FINGERS; ++i)
      fingers_->setTorqueLimit(i, std::max(0.0, c.finger_torque_limit_nm[i]));
}

void RobotSession::advance() {
  arm_->update(encoders_->positions(), encoders_->velocities(), params_.control_period_s);
  fingers_->update(params_.control_period_s);
  const int steps = static_cast<int>(std::lround(params_.control_period_s / world_.settings().time_step_s));  // whole (constructor)
  for (int s = 0; s < steps; ++s) {
    arm_->applyTorques();
    world_.step();
    ft_->afterStep(world_.settings().time_step_s);
  }
}

btTransform RobotSession::truePalmPose() const {
  const btMultiBody& mb = *rig_.multibody;
  return mb.getLink(rig_.tip_link).m_cachedWorldTransform * rig_.control_in_tip;
}

bool RobotSession::simulationFailed() const {
  for (int b = 0; b < world_.bodyCount(); ++b) {
    const btMultiBody& mb = world_.body(b).multibody();
    const btVector3 p = mb.getBasePos(), v = mb.getBaseVel();
    if (!std::isfinite(p.x() + p.y() + p.z() + v.x() + v.y() + v.z()) || v.length() > 50.0) return true;
    for (int l = 0; l < mb.getNumLinks(); ++l) {
      if (mb.getLink(l).m_dofCount == 0) continue;
      const double q = mb.getJointPos(l), qd = mb.getJointVel(l);
      if (!std::isfinite(q) || !std::isfinite(qd) || std::fabs(qd) > 200.0) return true;
    }
  }
  return false;
}

PrimitiveOutcome runPrimitive(RobotSession& session, PrimitiveInstance& primitive, double time_budget_s,
                              const std::function<void(const grasplab_sensor_frame&, const PrimitiveStep&)>& each_cycle,
                              const std::function<bool()>& stop_when) {
  PrimitiveOutcome out;
  out.primitive = primitive.description().name;
  const double dt = session.params().control_period_s;
  // Host services go only to plugins that declared them.
  const bool offer_services = (primitive.description().sensor_channels & GRASPLAB_SENSE_GRASP_PLANNER) != 0;
  session.arm().setHoldGains(-1.0, -1.0);  // every primitive starts with the arm's configured gains
  grasplab_sensor_frame frame = session.sense(0.0);
  if (!offer_services) frame.services = nullptr;
  std::string error;
  if (!primitive.start(frame, error)) {
    out.code = GRASPLAB_PLUGIN_ERROR;
    out.outcome = "plugin_error";
    out.reason = error;
    return out;
  }
  double t = 0.0;
  while (true) {
    const PrimitiveStep step = primitive.update(frame, dt);
    if (each_cycle) each_cycle(frame, step);
    out.metrics = step.metrics;
    if (step.code != GRASPLAB_RUNNING) {
      if (step.code == GRASPLAB_SUCCEEDED) session.actuate(step.command);
      out.code = step.code;
      out.reason = step.reason;
      out.outcome = step.code == GRASPLAB_SUCCEEDED ? "succeeded" : step.code == GRASPLAB_FAILED ? step.reason : "plugin_error";
      if (out.outcome.empty()) out.outcome = "failed";
      break;
    }
    if (t >= time_budget_s) {
      out.code = GRASPLAB_RUNNING;
      out.outcome = "timeout";
      out.reason = "the primitive did not finish within its time budget of " + std::to_string(time_budget_s) + " s";
      break;
    }
    session.actuate(step.command);
    session.advance();
    t += dt;
    if (stop_when && stop_when()) {
      out.code = GRASPLAB_FAILED;
      out.outcome = "stopped";
      out.reason = "the host stopped the primitive";
      break;
    }
    if (session.simulationFailed()) {
      out.code = GRASPLAB_FAILED;
      out.outcome = "sim_error";
      out.reason = "the simulation produced NaN or exploding velocities";
      break;
    }
    frame = session.sense(t);
    if (!offer_services) frame.services = nullptr;
  }
  out.duration_s = t;
  return out;
}

}  // namespace grasplab

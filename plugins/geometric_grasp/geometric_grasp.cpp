// geometric_grasp: the geometric grasp-planner baseline (GraspIt!/OpenRAVE style) as a primitive.
//
// At the start it asks the host's grasp planner for a grasp of the perceived object clear of the
// perceived table (GRASPLAB_SENSE_GRASP_PLANNER; the planner and its parameters are documented in
// lib/include/grasplab/grasp_planner.hpp and this plugin's README). No grasp: `plan_failed`. Then
// it executes the plan the way a geometric pipeline does, with position control only and no
// force feedback on the arm: rise, move to the pre-grasp (the planned pose backed off along the
// approach), open the hand to the planned pre-shape, approach in a straight line to the planned
// pose, and close the fingers toward the planned contact configuration, stopping each finger
// where its strain shows contact and keeping it squeezing there.
#include <grasplab/pose_servo.hpp>
#include <grasplab/primitive.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace {

using grasplab::plugin::Vec3;

class GeometricGrasp final : public grasplab::plugin::Primitive {
 public:
  static grasplab::plugin::PrimitiveInfo info() {
    using grasplab::plugin::integer;
    using grasplab::plugin::real;
    grasplab::plugin::PrimitiveInfo i;
    i.name = "geometric_grasp";
    i.version = "1.6.0";
    i.description = "Geometric planner baseline: plan a force-closure grasp clear of the table, execute it with position control";
    i.parameters = {
        // The planner (defaults equal GraspPlannerParams{}; a test checks that they stay equal).
        integer("samples", 6000, 1, 100000, "", "candidate hand poses the planner tries"),
        real("table_margin_m", 0.005, -0.01, 0.1, "m", "every hand link keeps this clearance from the perceived table"),
        real("friction", 1.0, 0.05, 3.0, "", "Coulomb mu assumed by the epsilon quality (rubber pads on wood and plastic)"),
        real("min_quality", 0.01, 0.0, 1.0, "", "candidates with Ferrari-Canny epsilon at or below this are rejected"),
        real("max_tilt_rad", 0.4, 0.0, 1.5, "rad", "approach within this angle of straight down the table normal"),
        real("max_roll_rad", 3.1415926535897931, 0.0, 3.1415926535897931, "rad", "palm x within +-this of the object's x axis (default: any roll)"),
        real("max_spread_rad", 3.1415926535897931, 0.0, 3.1415926535897931, "rad", "spread sampled in [0, this] (default: the whole range)"),
        real("axial_range_m", 0.06, 0.0, 0.5, "m", "grasp centre within +-this along the object's x from its grasp site"),
        real("standoff_max_m", 0.02, 0.0, 0.2, "m", "back-off after approaching until contact, sampled in [0, this]"),
        real("open_inner_min_rad", 0.6, 0.0, 2.4, "rad", "open hand's inner-joint angle on the approach, sampled from this"),
        real("open_inner_max_rad", 1.4, 0.0, 2.4, "rad", "... to this"),
        real("approach_distance_m", 0.10, 0.0, 0.5, "m", "the pre-grasp lies this far back along the approach; the path is checked free"),
        real("approach_clearance_m", 0.01, 0.0, 0.1, "m", "the open hand stays this far from the object on its approach (the fingers close over the gap)"),
        integer("robust_candidates", 40, 0, 100000, "", "best-ranked candidates re-scored on the object moved and turned by the two below (0: off; README)"),
        real("robust_offset_m", 0.01, 0.0, 0.1, "m", "the re-scoring's shifts of the perceived object along and across its axis on the table"),
        real("robust_yaw_rad", 0.087, 0.0, 0.8, "rad", "the re-scoring's turns of the perceived object about the table normal"),
        grasplab::plugin::choice("ranking", "lift,epsilon", 0,
                                 "lift: the passing candidate that lifts most per newton of squeeze (then epsilon); epsilon: the largest epsilon"),
        // Execution.
        real("move_speed_mps", 0.08, 0.005, 0.5, "m/s", "palm speed on the way to the pre-grasp"),
        real("approach_speed_mps", 0.03, 0.005, 0.5, "m/s", "palm speed on the straight approach"),
        real("turn_speed_radps", 0.6, 0.05, 3.0, "rad/s", "largest palm angular speed"),
        real("position_gain_per_s", 4.0, 0.1, 50.0, "1/s", "palm velocity per metre (and angular velocity per radian) of pose error"),
        real("reach_tolerance_m", 0.003, 0.0005, 0.05, "m", "a waypoint is reached within this distance ..."),
        real("reach_tolerance_rad", 0.03, 0.001, 0.5, "rad", "... and this angle"),
        real("move_timeout_s", 8.0, 0.1, 60.0, "s", "a waypoint not reached in this long is given up and the next phase starts"),
        real("close_overshoot_rad", 0.3, 0.0, 1.5, "rad", "finger targets lie this far past the planned contact angles"),
        real("close_step_rad", 0.03, 0.005, 2.5, "rad", "fingers close through waypoints this far apart (each sent when the finger reached the last; without synchronized_closing)"),
        grasplab::plugin::boolean("synchronized_closing", true,
                                  "close along one joint-space trajectory so that every finger reaches its planned contact at the same time (false: each at the same speed)"),
        real("closing_speed_radps", 0.75, 0.05, 5.0, "rad/s", "inner-joint speed of the finger with the farthest to go, with synchronized_closing"),
        real("strain_threshold_counts", 250, 1, 4000, "counts", "a finger stops where |S - S_ref| exceeds this (S_ref: before closing; its fingers never drag on the table, so lower than compliant_grasp's 400)"),
        real("closing_torque_nm", 0.45, 0.05, 1.5, "N m",
             "inner-joint torque ceiling while a finger closes toward its contact (as compliant_grasp: below the 0.6 N m TorqueSwitch breakaway)"),
        real("grasp_torque_nm", 0.7, 0.05, 1.5, "N m", "inner-joint torque ceiling of the squeeze (as compliant_grasp; 0.5 and 0.58, below the 0.6 N m breakaway, let every test grasp slip)"),
        grasplab::plugin::boolean("stop_when_blocked", false, "a finger that stops progressing (blocked, no strain) counts as in contact (as compliant_grasp: off)"),
        grasplab::plugin::boolean("squeeze_together", false,
                                  "fingers hold where they touch until every finger touched or closed, then squeeze together (false: each squeezes at once)"),
        real("squeeze_rad", 0.45, 0.0, 1.0, "rad", "a stopped finger's squeeze target lies this far past its contact, so it keeps pressing (README: 0.3 / 0.45 / 0.6 measured)"),
        real("squeeze_time_s", 0.3, 0.0, 5.0, "s", "squeeze this long before the grasp counts as done"),
        real("timeout_s", 40.0, 0.1, 300.0, "s", "fails with timeout after this long"),
    };
    i.sensor_channels = GRASPLAB_SENSE_STRAIN | GRASPLAB_SENSE_JOINTS | GRASPLAB_SENSE_HAND_POSE | GRASPLAB_SENSE_PERCEPTION |
                        GRASPLAB_SENSE_GRASP_PLANNER;
    i.command_channels = GRASPLAB_COMMAND_HAND_TWIST | GRASPLAB_COMMAND_FINGER_TARGETS | GRASPLAB_COMMAND_SPREAD |
                         GRASPLAB_COMMAND_FINGER_TORQUE;
    return i;
  }

  void configure(const grasplab::plugin::Parameters& p) override {
    request_ = grasplab_grasp_request{};
    request_.samples = static_cast<uint32_t>(p.getInt("samples"));
    request_.table_margin_m = p.get("table_margin_m");
    request_.friction = p.get("friction");
    request_.min_quality = p.get("min_quality");
    request_.max_tilt_rad = p.get("max_tilt_rad");
    request_.max_roll_rad = p.get("max_roll_rad");
    request_.max_spread_rad = p.get("max_spread_rad");
    request_.axial_range_m = p.get("axial_range_m");
    request_.standoff_max_m = p.get("standoff_max_m");
    request_.open_inner_min_rad = p.get("open_inner_min_rad");
    request_.open_inner_max_rad = p.get("open_inner_max_rad");
    request_.approach_distance_m = p.get("approach_distance_m");
    request_.approach_clearance_m = p.get("approach_clearance_m");
    request_.rank_by_lift = p.getInt("ranking") == 0 ? 1 : 0;
    request_.robust_candidates = static_cast<uint32_t>(p.getInt("robust_candidates"));
    request_.robust_offset_m = p.get("robust_offset_m");
    request_.robust_yaw_rad = p.get("robust_yaw_rad");
    if (request_.open_inner_max_rad < request_.open_inner_min_rad)
      throw std::invalid_argument("open_inner_max_rad must not be below open_inner_min_rad");
    move_speed_ = p.get("move_speed_mps");
    approach_speed_ = p.get("approach_speed_mps");
    servo_.max_turn_radps = p.get("turn_speed_radps");
    servo_.gain_per_s = p.get("position_gain_per_s");
    servo_.reach_m = p.get("reach_tolerance_m");
    servo_.reach_rad = p.get("reach_tolerance_rad");
    move_timeout_ = p.get("move_timeout_s");
    overshoot_ = p.get("close_overshoot_rad");
    close_step_ = p.get("close_step_rad");
    synchronized_ = p.get("synchronized_closing") != 0.0;
    closing_speed_ = p.get("closing_speed_radps");
    threshold_ = p.get("strain_threshold_counts");
    torque_ = p.get("grasp_torque_nm");
    closing_torque_ = p.get("closing_torque_nm");
    stop_when_blocked_ = p.get("stop_when_blocked") != 0.0;
    squeeze_together_ = p.get("squeeze_together") != 0.0;
    squeeze_ = p.get("squeeze_rad");
    squeeze_time_ = p.get("squeeze_time_s");
    timeout_ = p.get("timeout_s");
  }

  void start(const grasplab::plugin::SensorFrame& frame) override {
    plan_ = frame.planGrasp(request_);  // planning takes no simulated time
    phase_ = Phase::Rise;
    phase_start_ = 0.0;
    if (!plan_.found) return;
    grasp_.setIdentity();
    grasp_.linear() = grasplab::plugin::quat(plan_.palm_orientation_xyzw).toRotationMatrix();
    grasp_.translation() = grasplab::plugin::vec3(plan_.palm_position_m);
    pregrasp_ = grasp_;
    pregrasp_.translation() -= grasp_.linear().col(2) * request_.approach_distance_m;
    const Eigen::Isometry3d launch = frame.palmPose();
    rise_ = launch;
    rise_.translation().z() = std::max(launch.translation().z(), pregrasp_.translation().z());
  }

  grasplab::plugin::Status update(const grasplab::plugin::SensorFrame& frame, double, grasplab::plugin::Command& command) override {
    if (!plan_.found) return withPlan(grasplab::plugin::Status::failed(std::string("plan_failed: ") + plan_.reason));
    const double t = frame.time();
    switch (phase_) {
      case Phase::Rise:
        if (servo_.moveTo(frame, rise_, command, move_speed_) || t - phase_start_ > move_timeout_) next(Phase::Pregrasp, t);
        break;
      case Phase::Pregrasp:
        if (servo_.moveTo(frame, pregrasp_, command, move_speed_) || t - phase_start_ > move_timeout_) {
          next(Phase::Open, t);
          command.spread(plan_.spread_rad);
          command.fingerTargets({plan_.open_inner_rad, plan_.open_inner_rad, plan_.open_inner_rad});
        }
        break;
      case Phase::Open: {
        (void)servo_.moveTo(frame, pregrasp_, command, move_speed_);  // hold the pre-grasp
        bool there = std::fabs(frame.spread() - plan_.spread_rad) < 0.02;
        for (int f = 0; f < 3; ++f) there = there && (frame.fingerReached(f) || frame.fingerStuck(f));
        if ((there && t - phase_start_ > 0.1) || t - phase_start_ > 2.0) next(Phase::Approach, t);
        break;
      }
      case Phase::Approach:
        if (servo_.moveTo(frame, grasp_, command, approach_speed_) || t - phase_start_ > move_timeout_) {
          next(Phase::Close, t);
          squeezing_ = false;
          for (int f = 0; f < 3; ++f) {
            const std::size_t i = static_cast<std::size_t>(f);
            strain_ref_[i] = frame.strain(f);
            stopped_[i] = false;
            contact_time_[i] = -1.0;
            final_[i] = std::min(grasplab::plugin::kFingerClosedInnerRad, plan_.finger_inner_rad[i] + overshoot_);
            start_[i] = frame.fingerMotor(f);
            target_[i] = synchronized_ ? start_[i] : std::min(final_[i], frame.fingerMotor(f) + close_step_);
          }
          // One trajectory for the hand: the finger with the farthest to go sets its duration.
          double farthest = 0.0;
          for (std::size_t i = 0; i < 3; ++i) farthest = std::max(farthest, plan_.finger_inner_rad[i] - start_[i]);
          closing_duration_ = farthest / closing_speed_;
          command.fingerTorqueLimits({closing_torque_, closing_torque_, closing_torque_});
          command.fingerTargets(target_);
        }
        break;
      case Phase::Close: {
        (void)servo_.moveTo(frame, grasp_, command, approach_speed_);  // hold the planned pose
        bool settled = t - phase_start_ > 0.1;
        bool torque_changed = false;
        for (int f = 0; f < 3; ++f) {
          const std::size_t i = static_cast<std::size_t>(f);
          const bool there = frame.fingerReached(f) || frame.fingerStuck(f);
          const bool pressed = std::abs(frame.strain(f) - strain_ref_[i]) > threshold_;
          const bool blocked = stop_when_blocked_ && frame.fingerStuck(f) && target_[i] > frame.fingerMotor(f);
          if (!stopped_[i] && !squeezing_ && (pressed || blocked)) {
            stopped_[i] = true;
            contact_time_[i] = t - phase_start_;
            // Hold where it touched (squeeze_together) or squeeze at once.
            target_[i] = squeeze_together_ ? frame.fingerMotor(f) : std::min(grasplab::plugin::kFingerClosedInnerRad, frame.fingerMotor(f) + squeeze_);
            torque_changed = torque_changed || !squeeze_together_;
          }
          if (!stopped_[i] && synchronized_) {
            // The planned contact at closing_duration_, then on past it at closing_speed_.
            const double contact = plan_.finger_inner_rad[i];
            const double elapsed = t - phase_start_;
            const double along = elapsed < closing_duration_ ? start_[i] + (contact - start_[i]) * (elapsed / closing_duration_)
                                                             : contact + (elapsed - closing_duration_) * closing_speed_;
            target_[i] = std::min(final_[i], along);
          } else if (!stopped_[i] && there && target_[i] < final_[i]) {
            target_[i] = std::min(final_[i], target_[i] + close_step_);
          }
          settled = settled && (stopped_[i] || (there && target_[i] >= final_[i]));
        }
        if (settled && !squeezing_) {
          squeezing_ = true;  // every finger touched or closed: squeeze the touching ones together
          squeeze_start_ = t;
          if (squeeze_together_) {
            for (int f = 0; f < 3; ++f) {
              const std::size_t i = static_cast<std::size_t>(f);
              if (stopped_[i]) target_[i] = std::min(grasplab::plugin::kFingerClosedInnerRad, frame.fingerMotor(f) + squeeze_);
            }
            torque_changed = true;  // (squeezing at once already set each stopped finger's torque)
          }
        }
        if (torque_changed) {
          std::array<double, 3> limits{};
          for (std::size_t i = 0; i < 3; ++i) limits[i] = stopped_[i] ? torque_ : closing_torque_;
          command.fingerTorqueLimits(limits);
        }
        command.fingerTargets(target_);
        if (squeezing_ && t - squeeze_start_ >= squeeze_time_) {
          command.handTwist(Vec3::Zero(), Vec3::Zero(), grasplab::plugin::TwistFrame::World);
          auto s = grasplab::plugin::Status::succeeded();
          int stops = 0;
          for (std::size_t i = 0; i < 3; ++i) {
            stops += stopped_[i] ? 1 : 0;
            s.metric("contact_time_f" + std::to_string(i + 1) + "_s", contact_time_[i]);
          }
          s.metric("fingers_on_object", stops).metric("grasp_duration_s", t);
          return withPlan(std::move(s));
        }
        break;
      }
    }
    if (t > timeout_) return withPlan(grasplab::plugin::Status::failed("timeout"));
    return grasplab::plugin::Status::running();
  }

 private:
  enum class Phase { Rise, Pregrasp, Open, Approach, Close };

  void next(Phase p, double t) {
    phase_ = p;
    phase_start_ = t;
  }


  grasplab::plugin::Status withPlan(grasplab::plugin::Status s) const {
    return s.metric("plan_found", plan_.found)
        .metric("plan_quality", plan_.quality)
        .metric("plan_lift_capacity", plan_.lift_capacity)
        .metric("plan_robust_score", plan_.robust_score)
        .metric("plan_table_clearance_m", plan_.table_clearance_m)
        .metric("plan_candidates", plan_.candidates)
        .metric("plan_near_table", plan_.near_table)
        .metric("plan_hits_object", plan_.hits_object)
        .metric("plan_low_quality", plan_.low_quality);
  }

  grasplab_grasp_request request_{};
  grasplab_grasp_plan plan_{};
  Eigen::Isometry3d grasp_ = Eigen::Isometry3d::Identity(), pregrasp_ = Eigen::Isometry3d::Identity(), rise_ = Eigen::Isometry3d::Identity();
  Phase phase_ = Phase::Rise;
  double phase_start_ = 0.0;
  grasplab::plugin::PoseServo servo_;
  double move_speed_ = 0.08, approach_speed_ = 0.03;
  double move_timeout_ = 8.0, overshoot_ = 0.3, close_step_ = 0.03, threshold_ = 250, torque_ = 0.7, squeeze_ = 0.45, timeout_ = 40.0;
  double closing_torque_ = 0.45, squeeze_time_ = 0.3, squeeze_start_ = 0.0;
  bool stop_when_blocked_ = false, squeeze_together_ = false, squeezing_ = false, synchronized_ = true;
  double closing_speed_ = 0.75, closing_duration_ = 0.0;
  std::array<double, 3> start_{};
  std::array<int, 3> strain_ref_{};
  std::array<bool, 3> stopped_{};
  std::array<double, 3> contact_time_{}, target_{}, final_{};
};

}  // namespace

GRASPLAB_REGISTER_PRIMITIVE(GeometricGrasp)

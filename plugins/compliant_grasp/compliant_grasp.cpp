// compliant_grasp: force-compliant grasping (Kazemi et al. 2012, Section V-B, Algorithm 2).
//
// Starts with the fingertips on the support surface (after compliant_landing). Two loops run
// together: the hand moves only along its palm normal in compliance with the wrist force,
//     v = K_fp * deadband(F_t - f_n),  f_n = (F - F_r) . n,
// (F_r recorded at the start, with the tips already pressing on the surface after the landing)
// keeping that press, plus F_t, while the fingers advance through their waypoints; the next
// waypoints go out only when every finger has reached (or is blocked at) its current one, so
// lagging fingers are waited for; while a finger not yet on the object is stuck, F_t can be lower
// by stuck_relief_n (off by default: README) so that the press eases and its tip slides on.
// Pinch: a finger stops where its strain has departed from the reference by the threshold for
// contact_persist_s (contact_direction = either; `closing` counts only the object resisting the
// closing tip), where it is blocked with its strain past blocked_contact_counts, or where it is
// blocked at all (stop_when_blocked), and keeps squeezing with the grasp torque; the finger whose
// touch completes the pinch holds at its last waypoint, or presses or squeezes (last_finger).
// Envelop: after the pinch the fingers get more torque while the hand pushes down, so the object
// slips toward the palm, and they close fully.
// Regrasp (regrasp_attempts, one by default since 1.10.0; not in the paper): a pinch that ends with a finger
// closed to its last waypoint without touching anything, while another stopped on the object,
// opens again, lifts the hand, moves it along the palm x axis (the grasp axis) toward the
// fingers that found the object, comes down until the wrist force shows it pushing on the surface
// (regrasp_press_n), and closes again from there.
#include <grasplab/compliance.hpp>
#include <grasplab/primitive.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace {

using grasplab::plugin::Vec3;

class CompliantGrasp final : public grasplab::plugin::Primitive {
 public:
  static grasplab::plugin::PrimitiveInfo info() {
    using grasplab::plugin::real;
    grasplab::plugin::PrimitiveInfo i;
    i.name = "compliant_grasp";
    i.version = "1.10.0";
    i.description = "Force-compliant pinch or envelop grasp from the support surface (Algorithm 2)";
    i.parameters = {
        grasplab::plugin::choice("mode", "pinch,envelop", 0, "pinch: stop at object contact; envelop: then close around it"),
        real("final_inner_rad", 2.3, 0.5, grasplab::plugin::kFingerClosedInnerRad, "rad", "inner-joint angle of the last waypoint (fully closed is 2.44)"),
        real("waypoint_step_rad", 0.03, 0.005, 1.0, "rad", "spacing of the inner-joint waypoints (small: the fingers close slowly)"),
        real("strain_threshold_counts", 400, 1, 4000, "counts",
             "object contact when S - S_ref exceeds this (the object pushes the tip against its closing direction)"),
        grasplab::plugin::choice("contact_direction", "closing,either", 1,
                                 "closing: object contact only when S - S_ref exceeds the threshold; either: |S - S_ref|"),
        grasplab::plugin::boolean("stop_when_blocked", false,
                                  "also stop a finger that is blocked (not progressing) without strain (on: the thumb, stuck on the table, stopped before reaching the object)"),
        real("blocked_lag_rad", 0.15, 0.0, 2.0, "rad",
             "pinch: once a finger stopped on the object by strain, a finger whose motor lags its waypoint by more than this (blocked on the object below the strain threshold) stops as if on it; 0: off"),
        real("contact_persist_s", 0.03, 0.0, 1.0, "s",
             "object contact only once the strain has stayed past the threshold this long (0: at once); a tip that starts to slide on the table spikes its strain for a few cycles"),
        real("blocked_contact_counts", 200, 0, 4000, "counts",
             "a blocked finger (not progressing) whose strain departs from the reference by more than this (less than the threshold: a closing torque below the breakaway presses an object with only a few hundred counts) is on the object; 0: off"),
        real("reference_delay_s", 0.15, 0.0, 2.0, "s",
             "strain references follow the readings this long after the start (the landing press eases as the tips start to slide)"),
        real("attractive_force_n", 4.0, -10.0, 30.0, "N",
             "F_t: push on the surface added to the press at the start (landing leaves the tips pressing with its own F_t)"),
        real("stuck_relief_n", 0.0, 0.0, 20.0, "N",
             "F_t is lower by this while a finger not yet on the object is stuck (its tip held on the surface by friction), so that the press eases and it slides on; 0: off (3 N lifts more, releases worse: README)"),
        real("closing_torque_nm", 0.45, 0.05, 1.5, "N m",
             "inner-joint torque ceiling while a finger closes along the surface (below the TorqueSwitch breakaway, 0.6 N m, so that table friction does not break it away)"),
        real("grasp_torque_nm", 0.7, 0.05, 1.5, "N m",
             "inner-joint torque ceiling of a finger once it is on the object (the squeeze; above the breakaway the outer link takes over and can overload the strain gauge)"),
        grasplab::plugin::boolean("squeeze_together", false,
                                  "pinch: stopped fingers hold where they touched until every finger is done, then squeeze together (false: each squeezes at once)"),
        real("squeeze_rad", 0.6, 0.0, 1.0, "rad", "a stopped finger's target lies this far past its contact (inner-joint units of the motor; after the TorqueSwitch breaks away on the object the outer link closes a third of it), so it keeps pressing"),
        real("squeeze_time_s", 0.3, 0.0, 5.0, "s", "squeeze_together: squeeze this long before the grasp counts as done"),
        grasplab::plugin::choice("last_finger", "hold,press,squeeze", 0,
                                 "pinch: the finger whose touch completes the pinch holds at its last waypoint at the closing torque (hold: where it touched, or more than blocked_lag_rad ahead if it stopped for lagging), keeps a target squeeze_rad past its contact at the closing torque (press), or squeezes like the others (squeeze)"),
        real("envelop_torque_nm", 1.4, 0.05, 1.5, "N m", "envelop: inner-joint torque after the pinch"),
        real("envelop_push_n", 12.0, 0.0, 30.0, "N", "envelop: surface push while the object slips toward the palm"),
        real("timeout_s", 14.0, 0.1, 300.0, "s", "fails with timeout after this long (README: 1.9.0, 8 s before; fingers creeping along the surface are waited for)"),
        grasplab::plugin::integer("regrasp_attempts", 1, 0, 3, "",
                                  "pinch: times a grasp that ends with a finger closed without touching anything (another on the object) opens, moves along the palm x axis toward the fingers that found the object and closes again; 0: off, 1.9.0's grasp (README: 1.10.0)"),
        real("regrasp_lift_m", 0.02, 0.005, 0.1, "m", "regrasp: the hand rises this far along the palm normal before it moves"),
        real("regrasp_max_shift_m", 0.02, 0.0, 0.1, "m",
             "regrasp: the move along palm x is the mean x of the fingertips that found the object less that of all three (at the grasp's start), capped at this"),
        real("regrasp_speed_mps", 0.02, 0.001, 0.2, "m/s", "regrasp: the hand's speed as it rises, moves and comes down again"),
        real("regrasp_press_n", 5.0, 0.5, 10.0, "N",
             "regrasp: the hand comes down until it pushes on the surface with this (about the landing's settled press; against a blocked hand 0.02 m/s delivers about 7 N), then closes again"),
        real("arm_position_hold_gain_per_s", 4.0, 0.0, 100.0, "1/s", "how stiffly the arm holds the hand on its path while this runs (1/s; the arm's own is 10): lower lets the contacts push the hand aside as the fingers land and close, as a backdrivable arm yields, instead of the fingers pushing the object away"),
    };
    for (auto& c : grasplab::plugin::complianceParameters()) i.parameters.push_back(c);
    i.sensor_channels = GRASPLAB_SENSE_WRIST_FT | GRASPLAB_SENSE_STRAIN | GRASPLAB_SENSE_JOINTS | GRASPLAB_SENSE_HAND_POSE;
    i.command_channels = GRASPLAB_COMMAND_HAND_TWIST | GRASPLAB_COMMAND_FINGER_TARGETS | GRASPLAB_COMMAND_FINGER_TORQUE;
    return i;
  }

  void configure(const grasplab::plugin::Parameters& p) override {
    envelop_ = p.getInt("mode") == 1;
    final_ = p.get("final_inner_rad");
    step_ = p.get("waypoint_step_rad");
    threshold_ = p.get("strain_threshold_counts");
    either_direction_ = p.getInt("contact_direction") == 1;
    stop_when_blocked_ = p.get("stop_when_blocked") != 0.0;
    blocked_lag_ = p.get("blocked_lag_rad");
    reference_delay_ = p.get("reference_delay_s");
    contact_persist_ = p.get("contact_persist_s");
    blocked_contact_ = p.get("blocked_contact_counts");
    attractive_ = p.get("attractive_force_n");
    stuck_relief_ = p.get("stuck_relief_n");
    compliance_.configure(p);
    grasp_torque_ = p.get("grasp_torque_nm");
    closing_torque_ = p.get("closing_torque_nm");
    squeeze_ = p.get("squeeze_rad");
    squeeze_together_ = p.get("squeeze_together") != 0.0;
    squeeze_time_ = p.get("squeeze_time_s");
    last_finger_ = static_cast<LastFinger>(p.getInt("last_finger"));
    envelop_torque_ = p.get("envelop_torque_nm");
    envelop_push_ = p.get("envelop_push_n");
    timeout_ = p.get("timeout_s");
    hold_gain_ = p.get("arm_position_hold_gain_per_s");
    regrasp_attempts_ = p.getInt("regrasp_attempts");
    regrasp_lift_ = p.get("regrasp_lift_m");
    regrasp_max_shift_ = p.get("regrasp_max_shift_m");
    regrasp_speed_ = p.get("regrasp_speed_mps");
    regrasp_press_ = p.get("regrasp_press_n");
  }

  void start(const grasplab::plugin::SensorFrame& frame) override {
    phase_ = Phase::Closing;
    attempts_left_ = regrasp_attempts_;
    regrasps_ = 0;
    regrasp_shift_m_ = 0.0;
    for (int f = 0; f < 3; ++f) {
      start_tip_x_[static_cast<std::size_t>(f)] = frame.fingertip(f).x();
      open_motor_[static_cast<std::size_t>(f)] = frame.fingerMotor(f);
    }
    beginClosing(frame);
  }

  grasplab::plugin::Status update(const grasplab::plugin::SensorFrame& frame, double dt, grasplab::plugin::Command& command) override {
    if (phase_ != Phase::Closing) {
      if (frame.time() > timeout_) return grasplab::plugin::Status::failed("timeout");
      return regraspStep(frame, dt, command);
    }
    return closingStep(frame, dt, command);
  }

 private:
  // Closing: Algorithm 2 (each attempt); the rest are a regrasp's steps (regraspStep).
  enum class Phase { Closing, Reopen, Rise, Shift, Descend };
  Phase phase_ = Phase::Closing;

  // The closing of one attempt (Algorithm 2) from the fingers' present angles, with the wrist force
  // now as its reference F_r.
  void beginClosing(const grasplab::plugin::SensorFrame& frame) {
    attempt_start_s_ = frame.time();
    force_ref_ = frame.wristForcePalm();
    compliance_.reset();
    for (int f = 0; f < 3; ++f) {
      const std::size_t i = static_cast<std::size_t>(f);
      strain_ref_[i] = frame.strain(f);
      stopped_[i] = false;
      pressed_[i] = false;
      past_threshold_since_[i] = -1.0;
      contact_time_[i] = -1.0;
      waypoint_[i] = std::min(final_, frame.fingerMotor(f) + step_);
    }
    enveloping_ = false;
    squeezing_ = false;
    sent_torque_ = false;
  }

  grasplab::plugin::Status closingStep(const grasplab::plugin::SensorFrame& frame, double dt, grasplab::plugin::Command& command) {
    command.armHoldGains(enveloping_ ? -1.0 : hold_gain_, -1.0);  // the envelop pushes down: held as the arm holds
    if (!sent_torque_) {
      command.fingerTorqueLimits({closing_torque_, closing_torque_, closing_torque_});
      sent_torque_ = true;
    }
    // Object contact: strain departs from its value on the surface at the start (pinch stop).
    const bool detecting = frame.time() - attempt_start_s_ >= reference_delay_;
    bool torque_changed = false;
    std::array<bool, 3> stopped_now{};
    const std::array<double, 3> waypoint_before = waypoint_;
    for (int f = 0; f < 3; ++f) {
      const std::size_t i = static_cast<std::size_t>(f);
      if (!detecting) {
        strain_ref_[i] = frame.strain(f);
        continue;
      }
      // `closing`: only the object resisting the closing tip (positive strain) counts. A blocked
      // finger that is not stopped keeps its torque-limited target, and the coordination below
      // counts it as there.
      const int change = frame.strain(f) - strain_ref_[i];
      const auto departs = [&](double counts) { return either_direction_ ? std::abs(change) > counts : change > counts; };
      const bool stuck = frame.fingerStuck(f);
      const bool past_threshold = departs(threshold_);
      if (!past_threshold) past_threshold_since_[i] = -1.0;
      else if (past_threshold_since_[i] < 0.0) past_threshold_since_[i] = frame.time();
      const bool pressed_by_strain = past_threshold && frame.time() - past_threshold_since_[i] >= contact_persist_ - 1e-9;
      // A finger blocked with a strain the table's drag does not give (tens of counts) is blocked
      // by the object.
      const bool blocked_on_object = blocked_contact_ > 0 && stuck && departs(blocked_contact_);
      const bool pressed = pressed_by_strain || blocked_on_object;
      // Envelop: a blocked finger has done its part of the pinch (the envelop closes every finger
      // fully afterwards), so it always counts.
      const bool blocked = (stop_when_blocked_ || envelop_) && stuck;
      // A finger the waypoints have passed by (each time it was flagged stuck) while another one
      // already presses the object is blocked by the object too, below the strain threshold.
      const bool lagging = blocked_lag_ > 0 && !envelop_ && (pressed_[0] || pressed_[1] || pressed_[2]) &&
                           waypoint_[i] - frame.fingerMotor(f) > blocked_lag_;
      if (!stopped_[i] && !enveloping_ && !squeezing_ && (pressed || blocked || lagging)) {
        pressed_[i] = pressed;
        stopped_[i] = true;
        stopped_now[i] = true;
        contact_time_[i] = frame.time();
        // Keep pressing on the object now, or hold here until every finger is done.
        const bool hold = squeeze_together_ && !envelop_;
        waypoint_[i] = hold ? frame.fingerMotor(f) : std::min(grasplab::plugin::kFingerClosedInnerRad, frame.fingerMotor(f) + squeeze_);
        torque_changed = torque_changed || !hold;
      }
    }
    if (torque_changed && !enveloping_) {
      command.fingerTorqueLimits(torqueLimits(stopped_));
    }
    // Waypoint coordination: advance every moving finger only when all have reached theirs (or
    // are blocked at them).
    bool all_there = true, all_final = true;
    for (int f = 0; f < 3; ++f) {
      const std::size_t i = static_cast<std::size_t>(f);
      const bool there = stopped_[i] || frame.fingerReached(f) || frame.fingerStuck(f);
      all_there = all_there && there;
      all_final = all_final && (stopped_[i] || (waypoint_[i] >= final_ - 1e-9 && there));
    }
    if (all_there && !all_final)
      for (std::size_t i = 0; i < 3; ++i)
        if (!stopped_[i]) waypoint_[i] = std::min(final_, waypoint_[i] + step_);
    command.fingerTargets(waypoint_);

    const bool pinched = stopped_[0] && stopped_[1] && stopped_[2];
    if (envelop_ && pinched && !enveloping_) {
      enveloping_ = true;  // more torque, push down, close fully
      command.fingerTorqueLimits({envelop_torque_, envelop_torque_, envelop_torque_});
      for (std::size_t i = 0; i < 3; ++i) stopped_[i] = false, waypoint_[i] = grasplab::plugin::kFingerClosedInnerRad;
      envelop_start_ = frame.time();
    }
    // A finger not yet on the object that is stuck is held on the surface by friction: ease the
    // press until it slides on (paper, Section VI-B: the compliant motion keeps stuck fingers
    // from being pressed hard).
    bool stuck_on_surface = false;
    for (int f = 0; f < 3; ++f) stuck_on_surface = stuck_on_surface || (!stopped_[static_cast<std::size_t>(f)] && frame.fingerStuck(f));
    const double target_force = enveloping_ ? envelop_push_ : attractive_ - (stuck_on_surface ? stuck_relief_ : 0.0);
    compliance_.filter(pushAlongPalmNormal(frame, force_ref_), dt);
    const double v = compliance_.velocity(target_force);
    command.handTwist(Vec3(0, 0, v), Vec3::Zero());

    if (squeeze_together_ && !envelop_ && all_there && all_final && !squeezing_) {
      squeezing_ = true;  // every finger touched or closed: the touching ones squeeze together
      squeeze_start_ = frame.time();
      for (int f = 0; f < 3; ++f) {
        const std::size_t i = static_cast<std::size_t>(f);
        if (stopped_[i]) waypoint_[i] = std::min(grasplab::plugin::kFingerClosedInnerRad, frame.fingerMotor(f) + squeeze_);
      }
      command.fingerTorqueLimits(torqueLimits(stopped_));
      command.fingerTargets(waypoint_);
    }
    const bool pinch_done = squeeze_together_ ? squeezing_ && frame.time() - squeeze_start_ >= squeeze_time_ : all_there && all_final;
    bool done = enveloping_ ? frame.time() - envelop_start_ > 0.4 && settled(frame) : (envelop_ ? all_there && all_final : pinch_done);
    if (done && !envelop_ && beginRegrasp(frame, command)) return grasplab::plugin::Status::running();
    if (done) {
      if (!enveloping_ && !squeeze_together_) {
        // The finger whose touch completes the pinch holds at its last waypoint (where it touched;
        // a finger stopped for lagging: its waypoint, more than blocked_lag_rad ahead), at the closing
        // torque, below the TorqueSwitch breakaway: the others squeeze, it does not. Squeezing it
        // too (measured 2026-12-16, README) lifted more (Table I: 3 instead of 12 `missed`) but
        // released worse (`release_failed` 31 against 28, `finger_overload` 7 against 2; the
        // release test within its bounds in 3 of 8 placements instead of 8).
        // `press` keeps its target past the contact at the closing torque, so that it follows an
        // object that shifts away; `squeeze` treats it like the others.
        std::array<bool, 3> squeezing{};
        for (std::size_t i = 0; i < 3; ++i) {
          if (stopped_now[i] && last_finger_ == LastFinger::Hold) waypoint_[i] = waypoint_before[i];
          squeezing[i] = stopped_[i] && (!stopped_now[i] || last_finger_ == LastFinger::Squeeze);
        }
        command.fingerTorqueLimits(torqueLimits(squeezing));
        command.fingerTargets(waypoint_);
      }
      command.handTwist(Vec3::Zero(), Vec3::Zero());
      auto s = grasplab::plugin::Status::succeeded();
      int stops = 0;
      for (int f = 0; f < 3; ++f) {
        s.metric("contact_time_f" + std::to_string(f + 1) + "_s", contact_time_[static_cast<std::size_t>(f)]);
        stops += contact_time_[static_cast<std::size_t>(f)] >= 0 ? 1 : 0;
      }
      s.metric("fingers_on_object", stops).metric("grasp_duration_s", frame.time());
      if (regrasp_attempts_ > 0) s.metric("regrasps", regrasps_).metric("regrasp_shift_m", regrasp_shift_m_);  // (none with 0: 1.9.0's records)
      return s;
    }
    if (frame.time() > timeout_) return grasplab::plugin::Status::failed("timeout");
    return grasplab::plugin::Status::running();
  }

  // A pinch that ended with a finger closed to its last waypoint without stopping on anything,
  // while another stopped on the object, starts a regrasp when attempts are left (and time for
  // one): the move along palm x is the mean x of the fingertips that found the object less that
  // of all three, where they stood at the grasp's start (palm frame, m), capped. A move under 1 mm
  // (the thumb alone missing: the pair's mean is the hand's) is not worth one.
  bool beginRegrasp(const grasplab::plugin::SensorFrame& frame, grasplab::plugin::Command& command) {
    if (attempts_left_ <= 0 || frame.time() > timeout_ - kRegraspTimeS) return false;
    int found = 0;
    bool missed = false;
    double x_found = 0.0, x_all = 0.0;
    for (std::size_t i = 0; i < 3; ++i) {
      x_all += start_tip_x_[i];
      if (contact_time_[i] < 0.0) missed = true;
      else if (pressed_[i]) ++found, x_found += start_tip_x_[i];
    }
    if (!missed || found == 0) return false;
    const double shift = std::clamp(x_found / found - x_all / 3.0, -regrasp_max_shift_, regrasp_max_shift_);
    if (std::abs(shift) < 1e-3) return false;
    --attempts_left_;
    ++regrasps_;
    regrasp_shift_m_ += shift;
    shift_m_ = shift;
    phase_ = Phase::Reopen;
    phase_start_s_ = frame.time();
    waypoint_ = open_motor_;
    command.fingerTorqueLimits({closing_torque_, closing_torque_, closing_torque_});
    command.fingerTargets(waypoint_);
    command.handTwist(Vec3::Zero(), Vec3::Zero());
    return true;
  }

  // Reopen (the fingers back to where the grasp started them, the hand keeping its press on the
  // surface as while closing), rise along the palm normal, move along palm x, come down until the
  // hand pushes on the surface with regrasp_press_n (N, filtered, against the free-air reading at
  // the top of the rise), then close again.
  grasplab::plugin::Status regraspStep(const grasplab::plugin::SensorFrame& frame, double dt, grasplab::plugin::Command& command) {
    command.armHoldGains(hold_gain_, -1.0);
    const Vec3 palm = frame.palmPose().translation();
    switch (phase_) {
      case Phase::Reopen: {
        command.fingerTargets(waypoint_);
        compliance_.filter(pushAlongPalmNormal(frame, force_ref_), dt);
        command.handTwist(Vec3(0, 0, compliance_.velocity(attractive_)), Vec3::Zero());
        bool open = frame.time() - phase_start_s_ >= kSettleS;
        for (int f = 0; f < 3; ++f) open = open && (frame.fingerReached(f) || frame.fingerStuck(f));
        if (open) nextPhase(Phase::Rise, frame);
        break;
      }
      case Phase::Rise:
        command.handTwist(Vec3(0, 0, -regrasp_speed_), Vec3::Zero());
        if ((palm - phase_start_pos_).norm() >= regrasp_lift_) {
          air_force_ = frame.wristForcePalm();  // the hand's own load, moving steadily in free air
          nextPhase(Phase::Shift, frame);
        }
        break;
      case Phase::Shift: {
        const double moved = (palm - phase_start_pos_).dot(frame.palmPose().linear().col(0));  // along palm x
        command.handTwist(Vec3((shift_m_ > 0 ? 1.0 : -1.0) * regrasp_speed_, 0, 0), Vec3::Zero());
        if (std::abs(moved) >= std::abs(shift_m_)) {
          compliance_.reset();
          nextPhase(Phase::Descend, frame);
        }
        break;
      }
      case Phase::Descend: {
        command.handTwist(Vec3(0, 0, regrasp_speed_), Vec3::Zero());
        const double push = compliance_.filter(pushAlongPalmNormal(frame, air_force_), dt);
        if (push >= regrasp_press_) {
          command.handTwist(Vec3::Zero(), Vec3::Zero());
          compliance_.reset();
          phase_ = Phase::Closing;
          beginClosing(frame);
          break;
        }
        if ((palm - phase_start_pos_).norm() > regrasp_lift_ + kExtraDescentM)
          return grasplab::plugin::Status::failed("missed: the regrasp came down " + std::to_string(regrasp_lift_ + kExtraDescentM) +
                                                  " m without finding the surface");
        break;
      }
      case Phase::Closing:
        break;
    }
    return grasplab::plugin::Status::running();
  }

  // The hand's push along the palm normal (N, toward the fingertips) beyond a reference reading of
  // the wrist force (palm frame).
  static double pushAlongPalmNormal(const grasplab::plugin::SensorFrame& frame, const Vec3& reference) {
    return (frame.wristForcePalm() - reference).z();
  }

  void nextPhase(Phase next, const grasplab::plugin::SensorFrame& frame) {
    phase_ = next;
    phase_start_s_ = frame.time();
    phase_start_pos_ = frame.palmPose().translation();
  }

  // Inner-joint torque ceilings, N m: the grasp torque for the fingers that squeeze the object,
  // the closing torque for the others.
  std::array<double, 3> torqueLimits(const std::array<bool, 3>& squeezing) const {
    std::array<double, 3> limits{};
    for (std::size_t i = 0; i < 3; ++i) limits[i] = squeezing[i] ? grasp_torque_ : closing_torque_;
    return limits;
  }

  // Envelop ends when no finger is still moving toward its (fully closed) target.
  static bool settled(const grasplab::plugin::SensorFrame& frame) {
    for (int f = 0; f < 3; ++f)
      if (!frame.fingerReached(f) && !frame.fingerStuck(f)) return false;
    return true;
  }

  enum class LastFinger { Hold = 0, Press = 1, Squeeze = 2 };
  // Regrasp: time a regrasp needs at least (reopen, rise, move, come down, close: s), the wait
  // before the fingers' reached flags refer to the reopening targets (s), and how far past its
  // rise it may come down looking for the surface (m).
  static constexpr double kRegraspTimeS = 6.0, kSettleS = 0.1, kExtraDescentM = 0.03;
  int regrasp_attempts_ = 1, attempts_left_ = 0, regrasps_ = 0;
  double regrasp_lift_ = 0.02, regrasp_max_shift_ = 0.02, regrasp_speed_ = 0.02, regrasp_press_ = 5.0;
  double regrasp_shift_m_ = 0.0, shift_m_ = 0.0;           // m: the moves made in all, and the present one's
  double attempt_start_s_ = 0.0, phase_start_s_ = 0.0;     // s, since the primitive started
  std::array<double, 3> start_tip_x_{}, open_motor_{};     // m (palm x), rad: at the grasp's start
  Vec3 air_force_ = Vec3::Zero(), phase_start_pos_ = Vec3::Zero();  // N (palm frame): the hand in free air; m (world)
  LastFinger last_finger_ = LastFinger::Hold;
  double blocked_lag_ = 0.15;
  std::array<bool, 3> pressed_{};
  bool envelop_ = false, enveloping_ = false, sent_torque_ = false, either_direction_ = true, stop_when_blocked_ = false;
  double final_ = 2.3, step_ = 0.03, threshold_ = 400, attractive_ = 4;
  double grasp_torque_ = 0.7, closing_torque_ = 0.45, squeeze_ = 0.6, envelop_torque_ = 1.4, envelop_push_ = 12, timeout_ = 14;
  double envelop_start_ = 0, reference_delay_ = 0.15, squeeze_time_ = 0.3, squeeze_start_ = 0;
  double contact_persist_ = 0.03, blocked_contact_ = 200.0, stuck_relief_ = 0.0, hold_gain_ = 4.0;
  std::array<double, 3> past_threshold_since_{};  // s, when the strain last crossed the threshold; -1: not past it
  bool squeeze_together_ = false, squeezing_ = false;
  grasplab::plugin::ForceCompliance compliance_;
  Vec3 force_ref_ = Vec3::Zero();
  std::array<int, 3> strain_ref_{};
  std::array<bool, 3> stopped_{};
  std::array<double, 3> contact_time_{}, waypoint_{};
};

}  // namespace

GRASPLAB_REGISTER_PRIMITIVE(CompliantGrasp)

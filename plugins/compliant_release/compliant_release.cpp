// compliant_release: force-compliant object release (Kazemi et al. 2012, Section V-C).
//
// The hand, holding the object above the surface, moves down along the perceived surface normal
// (position-held across it) until the wrist force shows the surface: the push along the normal
// passes the contact level F_r. The grip then eases (the fingers' torque ceiling ramps from the
// grasp's squeeze to a light press, the targets just past where the fingers are), so that an
// object the squeeze held up in the fingers slides down onto the surface rather than dropping,
// while the hand holds the push at F_r (with ease_backoff_radps, for a drive that does not
// backdrive and so ignores the ceilings, each finger also backs off until its strain gauge holds
// steady). Then the fingers open along their waypoints while the
// hand complies with F_d = F - F_r' (v = K_fp * deadband(-F_d), F_r' recorded when the opening
// starts, with the object's weight on the surface): a curled fingertip that moves down as it
// opens lifts the hand instead of jamming. Then it retracts.
#include <grasplab/compliance.hpp>
#include <grasplab/primitive.hpp>

#include <algorithm>
#include <cmath>

namespace {

using grasplab::plugin::Vec3;

class CompliantRelease final : public grasplab::plugin::Primitive {
 public:
  static grasplab::plugin::PrimitiveInfo info() {
    using grasplab::plugin::real;
    grasplab::plugin::PrimitiveInfo i;
    i.name = "compliant_release";
    i.version = "1.6.0";
    i.description = "Force-compliant release of a held object onto the support surface";
    i.parameters = {
        real("descend_speed_mps", 0.02, 0.001, 0.2, "m/s", "speed along the surface normal while looking for the surface"),
        real("max_comply_speed_mps", 0.005, 0.0, 0.2, "m/s", "limit on the compliant velocity while the fingers open"),
        real("loosen_deadband_n", 8.0, 0.0, 30.0, "N", "while the grip eases, F - F_r within this moves nothing (the object's weight passing to the surface)"),
        real("open_deadband_n", 2.0, 0.0, 30.0, "N",
             "while opening, F - F_r' within this moves nothing (F_r' recorded when the opening starts; a tip opening against the surface lifts the hand)"),
        real("contact_force_n", 6.0, 0.1, 30.0, "N", "push along the surface normal that signals the surface (1.5 N fired on the carried load swinging; 3 N on a tilted object's first end down)"),
        real("max_descent_m", 0.25, 0.01, 1.0, "m", "release_failed when no surface within this"),
        real("open_inner_rad", 0.8, 0.0, 2.4, "rad", "inner-joint angle the fingers open to"),
        real("waypoint_step_rad", 0.02, 0.005, 1.0, "rad", "spacing of the opening waypoints"),
        real("grip_torque_nm", 0.7, 0.0, 1.5, "N m", "finger torque ceiling the grip starts from when the surface is found (the grasp's squeeze)"),
        real("loosen_torque_nm", 0.1, 0.0, 1.5, "N m", "finger torque ceiling the grip eases to before the fingers open"),
        real("loosen_time_s", 0.5, 0.0, 10.0, "s", "time over which the grip eases (0: open at once; README: 0 / 0.1 / 0.2 / 0.3 / 0.5 / 1 / 2 s measured)"),
        real("loosen_squeeze_rad", 0.05, 0.0, 1.0, "rad", "while easing, finger targets lie this far past the angles at surface contact, so the fingers keep pressing"),
        real("open_torque_nm", 0.45, 0.05, 1.5, "N m", "finger torque ceiling while opening"),
        real("ease_backoff_radps", 0.0, 0.0, 2.0, "rad/s",
             "while the grip eases, each finger's target also moves open at this speed until its strain gauge holds steady (it no longer presses): for a "
             "non-backdrivable (worm) drive, which ignores the lowered torque ceilings; 0: off"),
        real("ease_steady_counts", 40.0, 1.0, 1000.0, "counts",
             "ease_backoff_radps: a finger's strain whose range over 0.1 s while its motor backs off is less than this holds steady (noise: 6 counts standard deviation, a range of about 30 over 50 readings)"),
        real("ease_max_s", 1.0, 0.0, 10.0, "s", "ease_backoff_radps: the easing ends this long after loosen_time_s even if a gauge never holds steady"),
        grasplab::plugin::choice("lateral_hold", "descent,throughout", 1,
                                 "where the hand is position-held across the surface normal: on the way down only (1.4.0), or also while the grip "
                                 "eases, the fingers open and the hand retracts (README: 1.5.0)"),
        real("lateral_gain_per_s", 5.0, 0.0, 20.0, "1/s",
             "the hand holds the point above which the release started (lateral_hold): velocity across the surface normal per metre of drift"),
        real("retract_m", 0.05, 0.0, 0.5, "m", "retreat along the surface normal after opening"),
        real("timeout_s", 30.0, 0.1, 300.0, "s", "fails with timeout after this long (a study step's time_budget_s may end it sooner)"),
    };
    for (auto& c : grasplab::plugin::complianceParameters()) i.parameters.push_back(c);
    i.sensor_channels = GRASPLAB_SENSE_WRIST_FT | GRASPLAB_SENSE_STRAIN | GRASPLAB_SENSE_JOINTS | GRASPLAB_SENSE_HAND_POSE | GRASPLAB_SENSE_PERCEPTION;
    i.command_channels = GRASPLAB_COMMAND_HAND_TWIST | GRASPLAB_COMMAND_FINGER_TARGETS | GRASPLAB_COMMAND_FINGER_TORQUE;
    return i;
  }

  void configure(const grasplab::plugin::Parameters& p) override {
    descend_ = p.get("descend_speed_mps");
    max_comply_ = p.get("max_comply_speed_mps");
    open_deadband_ = p.get("open_deadband_n");
    loosen_deadband_ = p.get("loosen_deadband_n");
    contact_ = p.get("contact_force_n");
    max_descent_ = p.get("max_descent_m");
    open_ = p.get("open_inner_rad");
    step_ = p.get("waypoint_step_rad");
    grip_torque_ = p.get("grip_torque_nm");
    loosen_torque_ = p.get("loosen_torque_nm");
    loosen_time_ = p.get("loosen_time_s");
    loosen_squeeze_ = p.get("loosen_squeeze_rad");
    open_torque_ = p.get("open_torque_nm");
    backoff_speed_ = p.get("ease_backoff_radps");
    steady_counts_ = p.get("ease_steady_counts");
    ease_max_ = p.get("ease_max_s");
    compliance_.configure(p);
    retract_ = p.get("retract_m");
    lateral_gain_ = p.get("lateral_gain_per_s");
    hold_throughout_ = p.getInt("lateral_hold") == 1;
    timeout_ = p.get("timeout_s");
  }

  void start(const grasplab::plugin::SensorFrame& frame) override {
    phase_ = Phase::Descend;
    start_force_ = frame.wristForcePalm();
    compliance_.reset();
    start_pos_ = frame.palmPose().translation();
    for (int f = 0; f < 3; ++f) waypoint_[static_cast<std::size_t>(f)] = frame.fingerInner(f);
  }

  grasplab::plugin::Status update(const grasplab::plugin::SensorFrame& frame, double dt, grasplab::plugin::Command& command) override {
    // Down along the perceived surface normal, in the palm frame (not the palm normal: after a
    // grasp the palm can be tilted several degrees, and descending along it would carry the object
    // sideways before it is set down).
    const Eigen::Isometry3d palm_pose = frame.palmPose();
    const Vec3 up = frame.surfaceNormal().normalized();
    const Vec3 n = palm_pose.linear().transpose() * -up;
    const Vec3 palm = palm_pose.translation();
    // The push on the surface along its normal, against the free-air reading at the start.
    const double f_n = (frame.wristForcePalm() - start_force_).dot(n);
    const double push = compliance_.filter(f_n, dt);
    switch (phase_) {
      case Phase::Descend:
        if (push > contact_) {
          phase_ = Phase::Loosen;
          contact_time_ = frame.time();
          contact_push_ = push;  // F_r: the reading at the initial contact
          // Targets from the inner joints, not the motors (fingerMotor): a finger whose
          // TorqueSwitch broke away on the object has its motor beyond its inner joint, so these
          // targets first relax its curled outer link to where the inner link holds, every finger
          // alike; the opening below starts from the inner joints for the same reason. From the
          // motor positions the fingers that had not broken away opened first and the curled ones
          // pushed the object sideways (Table I, 2026-12-16: Maglite 6 of 24 against 14 of 24).
          for (int f = 0; f < 3; ++f) {
            const std::size_t i = static_cast<std::size_t>(f);
            waypoint_[i] = std::min(grasplab::plugin::kFingerClosedInnerRad, frame.fingerInner(f) + loosen_squeeze_);
            eased_[i] = false;
            strain_low_[i] = strain_high_[i] = frame.strain(f);
            motor_mark_[i] = frame.fingerMotor(f);
          }
          window_start_s_ = frame.time();
          command.fingerTargets(waypoint_);
          command.handTwist(Vec3::Zero(), Vec3::Zero());
          break;
        }
        if ((palm - start_pos_).norm() > max_descent_) return grasplab::plugin::Status::failed("release_failed");
        // On the way down the hand is position-held across the normal (the arm's velocity
        // tracking under the carried load otherwise drifts: 14 mm over a 13 cm descent in a
        // traced hammer release), and by default (lateral_hold) in every phase after it: the hand
        // complies only along the normal, as in the paper, and the fingertips' drag on the surface
        // as they open no longer pushes it aside (3 cm in a traced screwdriver release, the last
        // finger then rolling the handle 27 mm; Table I with 100 trials per object, 2026-12-23: 171
        // of 250 placements within 1 cm against 147, README).
        command.handTwist(descend_ * n + lateralHold(palm_pose, up), Vec3::Zero());
        break;
      case Phase::Loosen: {
        // The grip eases from the squeeze to a light press, so that an object held up in the
        // fingers by the squeeze slides down onto the surface instead of dropping when they open.
        const double s = loosen_time_ > 0 ? std::min(1.0, (frame.time() - contact_time_) / loosen_time_) : 1.0;
        const double torque = grip_torque_ + (loosen_torque_ - grip_torque_) * s;
        command.fingerTorqueLimits({torque, torque, torque});
        // With a back-off speed, each finger also opens until its gauge holds steady: a drive that
        // does not backdrive keeps pressing whatever its torque ceiling, and only opening relieves
        // it. Steady over 0.1 s while moving means the finger no longer presses on anything.
        // Without one there is nothing to wait for.
        bool all_eased = true;
        if (backoff_speed_ > 0.0) {
          const bool window_ends = frame.time() - window_start_s_ >= kSteadyWindowS;
          for (int f = 0; f < 3; ++f) {
            const std::size_t i = static_cast<std::size_t>(f);
            if (eased_[i]) continue;
            waypoint_[i] = std::max(open_, std::min(waypoint_[i], frame.fingerMotor(f)) - backoff_speed_ * dt);
            // Steady: the gauge's whole range over the window (not only its ends, which a press
            // that falls and rises again can bring back to the same reading) within the band.
            strain_low_[i] = std::min(strain_low_[i], frame.strain(f));
            strain_high_[i] = std::max(strain_high_[i], frame.strain(f));
            // And moving: a finger whose motor did not follow the back-off is blocked, not free
            // (its gauge holds steady at whatever it presses with).
            if (window_ends) {
              const bool moved = motor_mark_[i] - frame.fingerMotor(f) > 0.25 * backoff_speed_ * kSteadyWindowS;
              eased_[i] = moved && strain_high_[i] - strain_low_[i] < steady_counts_;
              strain_low_[i] = strain_high_[i] = frame.strain(f);
              motor_mark_[i] = frame.fingerMotor(f);
            }
            all_eased = all_eased && eased_[i];
          }
          if (window_ends) window_start_s_ = frame.time();
        }
        command.fingerTargets(waypoint_);
        command.handTwist(compliance_.velocity(contact_push_, loosen_deadband_, max_comply_) * n + heldAfterContact(palm_pose, up), Vec3::Zero());
        const bool easing_done = all_eased || frame.time() - contact_time_ >= loosen_time_ + ease_max_;
        if (s >= 1.0 && easing_done) {
          phase_ = Phase::Open;
          open_push_ = push;  // F_r': the object's weight now on the surface
          command.fingerTorqueLimits({open_torque_, open_torque_, open_torque_});
          for (int f = 0; f < 3; ++f) waypoint_[static_cast<std::size_t>(f)] = frame.fingerInner(f);
        }
        break;
      }
      case Phase::Open: {
        bool all_there = true, all_open = true;
        for (int f = 0; f < 3; ++f) {
          const bool there = frame.fingerReached(f) || frame.fingerStuck(f);
          all_there = all_there && there;
          all_open = all_open && there && waypoint_[static_cast<std::size_t>(f)] <= open_ + 1e-9;
        }
        if (all_there && !all_open)
          for (double& w : waypoint_) w = std::max(open_, w - step_);
        command.fingerTargets(waypoint_);
        // Comply with the surface: hold the push at its level when the opening started (F_d =
        // F - F_r'), neither pressing the object in nor lifting it while the fingers let go; a
        // curled fingertip that moves down as it opens pushes the hand up instead of jamming.
        command.handTwist(compliance_.velocity(open_push_, open_deadband_, max_comply_) * n + heldAfterContact(palm_pose, up), Vec3::Zero());
        if (all_open) {
          phase_ = Phase::Retract;
          retract_from_ = palm;
        }
        break;
      }
      case Phase::Retract:
        if ((palm - retract_from_).norm() >= retract_) {
          command.handTwist(Vec3::Zero(), Vec3::Zero());
          return grasplab::plugin::Status::succeeded().metric("surface_contact_time_s", contact_time_).metric("release_duration_s",
                                                                                                             frame.time());
        }
        command.handTwist(-2.0 * descend_ * n + heldAfterContact(palm_pose, up), Vec3::Zero());
        break;
    }
    if (frame.time() > timeout_) return grasplab::plugin::Status::failed("timeout");
    return grasplab::plugin::Status::running();
  }

 private:
  // Palm-frame velocity (m/s) back toward the line along the surface normal `up` (world) through
  // the point above which the release started, across the normal only.
  Vec3 lateralHold(const Eigen::Isometry3d& palm_pose, const Vec3& up) const {
    Vec3 drift = palm_pose.translation() - start_pos_;
    drift -= up * drift.dot(up);
    return palm_pose.linear().transpose() * (-lateral_gain_ * drift);
  }
  // The same hold once the surface is found, with lateral_hold = "throughout"; otherwise none.
  Vec3 heldAfterContact(const Eigen::Isometry3d& palm_pose, const Vec3& up) const {
    return hold_throughout_ ? lateralHold(palm_pose, up) : Vec3::Zero();
  }

  enum class Phase { Descend, Loosen, Open, Retract };
  Phase phase_ = Phase::Descend;
  double descend_ = 0.02, contact_ = 6.0, max_descent_ = 0.25, open_ = 0.8, step_ = 0.02;
  double grip_torque_ = 0.7, loosen_torque_ = 0.1, loosen_time_ = 0.5, loosen_squeeze_ = 0.05, open_torque_ = 0.45;
  static constexpr double kSteadyWindowS = 0.1;  // s, the window over which a backing-off finger's strain must hold steady
  double backoff_speed_ = 0.0, steady_counts_ = 40.0, ease_max_ = 1.0, window_start_s_ = 0.0;
  std::array<bool, 3> eased_{};
  std::array<int, 3> strain_low_{}, strain_high_{};  // counts, the range over the current window
  std::array<double, 3> motor_mark_{};                 // rad, each motor at the window's start
  double max_comply_ = 0.005, open_deadband_ = 2.0, contact_push_ = 0.0, open_push_ = 0.0, loosen_deadband_ = 8.0, retract_ = 0.05, lateral_gain_ = 5.0, timeout_ = 30, contact_time_ = -1;
  bool hold_throughout_ = true;  // lateral_hold
  grasplab::plugin::ForceCompliance compliance_;
  Vec3 start_force_ = Vec3::Zero(), start_pos_ = Vec3::Zero(), retract_from_ = Vec3::Zero();
  std::array<double, 3> waypoint_{};
};

}  // namespace

GRASPLAB_REGISTER_PRIMITIVE(CompliantRelease)

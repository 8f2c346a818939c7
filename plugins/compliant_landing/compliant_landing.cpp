// compliant_landing: force-compliant finger landing (Kazemi et al. 2012, Section V-A, Algorithm 1).
//
// From the launch pose (palm above the perceived surface, fingertip plane roughly parallel to it)
// the hand moves along its palm normal with the compliant velocity
//     v = K_fp * deadband(F_t - f_n),   f_n = (F - F_r) . n
// (F the wrist force, F_r its value at the start, n the palm normal; f_n is the push of the surface
// on the fingertips, so v approaches toward the surface while nothing touches and backs off when
// a finger presses too hard), applied at a control point chosen from the fingers' contact state
// (strain |S - S_ref| above the threshold): with one finger down the hand turns about the axis
// through its tip parallel to the line through the other two; with two, about the axis through
// both tips, at a constant angular speed; until all three touch. Then the hand stops turning and
// the force loop alone runs until the push on the surface has settled at F_t (the approach
// overshoots it on touching), so that the next primitive starts from a known, light press.
//
// Optionally (high_touch_m > 0, e.g. 0.02 m; off by default), a finger whose fingertip centre
// touches higher than high_touch_m above the perceived support surface has come down on something
// standing on it (part of the object), not on the surface. At that touch the hand backs off along
// the perceived surface normal by relaunch_rise_m, turns about the high fingertips back to its
// launch orientation (the landing may have tilted it to bring fingers down), moves along the
// surface by relaunch_shift_m, holds still, re-records its references and lands again, at most
// max_relaunches times. The direction is grasplab::landing::relaunchShift's, with the fingers
// that touched high as high and the rest (on the surface, or still above something lower) as
// low: a high tip beside a low one along the grasp axis (the pair of fingers on one side) stands
// on an end of the object, so the hand moves along the axis away from it; otherwise (the thumb)
// the object's body is under the high tip, so the hand moves across the axis toward it. A pair
// finger over the object's body is taken for one over an end (its neighbour has not come down
// yet). 1.2.0 moved toward the nearest other finger, which took the hand away from a Maglite's
// barrel under the thumb.
#include <grasplab/compliance.hpp>
#include <grasplab/landing_geometry.hpp>
#include <grasplab/primitive.hpp>

#include <algorithm>
#include <cmath>

namespace {

using grasplab::plugin::Vec3;

class CompliantLanding final : public grasplab::plugin::Primitive {
 public:
  static grasplab::plugin::PrimitiveInfo info() {
    using grasplab::plugin::real;
    grasplab::plugin::PrimitiveInfo i;
    i.name = "compliant_landing";
    i.version = "1.3.0";
    i.description = "Force-compliant finger landing on the support surface (Algorithm 1)";
    i.parameters = {
        real("strain_threshold_counts", 50, 1, 2000, "counts", "finger contact when |S - S_ref| exceeds this (paper: 50)"),
        grasplab::plugin::integer("contact_debounce_cycles", 2, 1, 50, "cycles", "a contact must persist this many control cycles"),
        real("contact_release_fraction", 0.5, 0.0, 1.0, "", "a contact ends when |S - S_ref| falls below this fraction of the threshold"),
        grasplab::plugin::boolean("latch_contacts", true, "a finger once down counts as down (the force loop keeps it there)"),
        real("attractive_force_n", 10.0, 0.0, 30.0, "N", "F_t: fingertip push the hand settles at; drives the approach in free space"),
        real("angular_speed_radps", 0.25, 0.0, 3.0, "rad/s", "rotation speed about the control axis"),
        real("timeout_s", 10.0, 0.1, 300.0, "s", "landing_timeout when a landing (from the launch, or again after the moves) takes longer"),
        real("settle_tolerance_n", 1.0, 0.0, 30.0, "N", "after the last touch: done once |f_n - F_t| stays below this"),
        real("settle_hold_s", 0.05, 0.0, 5.0, "s", "... for this long"),
        real("settle_max_s", 0.0, 0.0, 10.0, "s", "settling ends after this long even if the press still differs (0: no settling)"),
        real("high_touch_m", 0.0, 0.0, 0.5, "m",
             "a touch with the fingertip centre this far above the perceived surface is on the object: land again beside it (0: off)"),
        real("relaunch_rise_m", 0.02, 0.0, 0.2, "m", "before landing again: back off this far along the perceived surface normal"),
        real("relaunch_shift_m", 0.02, 0.0, 0.2, "m", "... then move this far along the surface (away from an end under one finger of a pair, else toward the high fingers)"),
        real("relaunch_speed_mps", 0.03, 0.001, 0.2, "m/s", "speed of those moves"),
        real("relaunch_turn_speed_radps", 0.5, 0.01, 3.0, "rad/s", "at most this fast while turning back level after a landing"),
        real("relaunch_pause_s", 0.2, 0.0, 2.0, "s", "held still after them before the references are re-recorded"),
        grasplab::plugin::integer("max_relaunches", 2, 0, 10, "", "at most this many landings again"),
    };
    for (auto& c : grasplab::plugin::complianceParameters()) i.parameters.push_back(c);
    i.sensor_channels = GRASPLAB_SENSE_WRIST_FT | GRASPLAB_SENSE_STRAIN | GRASPLAB_SENSE_HAND_POSE | GRASPLAB_SENSE_PERCEPTION;
    i.command_channels = GRASPLAB_COMMAND_HAND_TWIST;
    return i;
  }

  void configure(const grasplab::plugin::Parameters& p) override {
    threshold_ = p.get("strain_threshold_counts");
    debounce_ = p.getInt("contact_debounce_cycles");
    release_ = p.get("contact_release_fraction");
    latch_ = p.get("latch_contacts") != 0.0;
    attractive_ = p.get("attractive_force_n");
    compliance_.configure(p);
    angular_speed_ = p.get("angular_speed_radps");
    timeout_ = p.get("timeout_s");
    settle_tolerance_ = p.get("settle_tolerance_n");
    settle_hold_ = p.get("settle_hold_s");
    settle_max_ = p.get("settle_max_s");
    high_touch_ = p.get("high_touch_m");
    relaunch_rise_ = p.get("relaunch_rise_m");
    relaunch_shift_ = p.get("relaunch_shift_m");
    relaunch_speed_ = p.get("relaunch_speed_mps");
    relaunch_pause_ = p.get("relaunch_pause_s");
    relaunch_turn_speed_ = p.get("relaunch_turn_speed_radps");
    max_relaunches_ = p.getInt("max_relaunches");
  }

  void start(const grasplab::plugin::SensorFrame& frame) override {
    relaunches_ = 0;
    highest_touch_m_ = 0.0;
    launch_orientation_ = Eigen::Quaterniond(frame.palmPose().linear());
    phase_ = Phase::Landing;
    beginLanding(frame);
  }

  // References recorded in free air, contact state cleared: Algorithm 1 from its first line.
  void beginLanding(const grasplab::plugin::SensorFrame& frame) {
    for (int f = 0; f < 3; ++f) {
      strain_ref_[static_cast<std::size_t>(f)] = frame.strain(f);
      seen_[static_cast<std::size_t>(f)] = 0;
      contact_[static_cast<std::size_t>(f)] = false;
      touch_time_[static_cast<std::size_t>(f)] = -1.0;
      touch_height_[static_cast<std::size_t>(f)] = 0.0;
    }
    force_ref_ = frame.wristForcePalm();
    compliance_.reset();
    order_.clear();
    landed_time_ = -1.0;
    settled_since_ = -1.0;
    landing_start_ = frame.time();
  }

  grasplab::plugin::Status update(const grasplab::plugin::SensorFrame& frame, double dt, grasplab::plugin::Command& command) override {
    if (phase_ != Phase::Landing) {
      if (frame.time() - move_begin_ > timeout_) return timedOut(frame, command);
      relaunchStep(frame, command);
      return grasplab::plugin::Status::running();
    }
    std::array<bool, 3> contact{};
    for (int f = 0; f < 3; ++f) {
      const std::size_t i = static_cast<std::size_t>(f);
      // Hysteresis: contact starts above the threshold and ends below release x threshold.
      const int deviation = std::abs(frame.strain(f) - strain_ref_[i]);
      const bool now = contact_[i] ? deviation > release_ * threshold_ : deviation > threshold_;
      seen_[i] = now ? seen_[i] + 1 : 0;
      if (!contact_[i] && seen_[i] >= debounce_) contact_[i] = true;
      if (contact_[i] && !now && !latch_) contact_[i] = false;
      contact[i] = contact_[i];
      if (contact[i] && touch_time_[i] < 0) {
        touch_time_[i] = frame.time();
        order_.push_back(f + 1);
        touch_height_[i] = tipHeight(frame, f);
        highest_touch_m_ = std::max(highest_touch_m_, touch_height_[i]);
        if (touch_height_[i] > high_touch_ && beginRelaunch(frame)) {
          command.handTwist(Vec3::Zero(), Vec3::Zero());
          return grasplab::plugin::Status::running();
        }
      }
    }
    const Vec3 n(0, 0, 1);  // palm normal, palm frame
    const double f_n = (frame.wristForcePalm() - force_ref_).dot(n);
    compliance_.filter(f_n, dt);
    const double v = compliance_.velocity(attractive_);
    if (contact[0] && contact[1] && contact[2]) {
      if (landed_time_ < 0.0) landed_time_ = frame.time();
      const bool near = std::abs(compliance_.filtered() - attractive_) < settle_tolerance_;
      settled_since_ = near ? (settled_since_ < 0.0 ? frame.time() : settled_since_) : -1.0;
      const bool settled = settled_since_ >= 0.0 && frame.time() - settled_since_ >= settle_hold_;
      if (settled || frame.time() - landed_time_ >= settle_max_) {
        command.handTwist(Vec3::Zero(), Vec3::Zero());
        return withMetrics(grasplab::plugin::Status::succeeded(), frame.time());
      }
      command.handTwist(v * n, Vec3::Zero());  // force loop only
      return grasplab::plugin::Status::running();
    }
    if (frame.time() - landing_start_ > timeout_) return timedOut(frame, command);
    const std::array<Vec3, 3> tips{frame.fingertip(0), frame.fingertip(1), frame.fingertip(2)};
    const grasplab::landing::ControlAxis a = grasplab::landing::controlAxis(tips, contact, n);
    const Vec3 omega = a.rotate ? Vec3(angular_speed_ * a.axis) : Vec3::Zero();
    // Velocity screw at the control point -> the palm origin's twist.
    const Vec3 v_cp = v * n;
    const Vec3 v_palm = v_cp + omega.cross(Vec3::Zero() - a.point);
    command.handTwist(v_palm, omega);
    return grasplab::plugin::Status::running();
  }

 private:
  enum class Phase { Landing, Rise, Level, Shift, Pause };

  grasplab::plugin::Status timedOut(const grasplab::plugin::SensorFrame& frame, grasplab::plugin::Command& command) const {
    command.handTwist(Vec3::Zero(), Vec3::Zero());
    return withMetrics(grasplab::plugin::Status::failed("landing_timeout"), frame.time());
  }

  // The fingertip centre's height above the perceived support surface (m), from the palm pose.
  static double tipHeight(const grasplab::plugin::SensorFrame& frame, int finger) {
    const Vec3 tip = frame.palmPose() * frame.fingertip(finger);
    return (tip - frame.surfacePoint()).dot(frame.surfaceNormal().normalized());
  }

  // At a high touch: the fingers that touched high are on the object, the others (on the surface,
  // or still above something lower) not. Starts the moves to land again and returns true when
  // that tells a direction and landings are left.
  bool beginRelaunch(const grasplab::plugin::SensorFrame& frame) {
    if (high_touch_ <= 0.0 || relaunches_ >= max_relaunches_) return false;
    std::array<bool, 3> high{};
    for (std::size_t f = 0; f < 3; ++f) high[f] = touch_time_[f] >= 0.0 && touch_height_[f] > high_touch_;
    const Eigen::Isometry3d palm = frame.palmPose();
    const Vec3 up = frame.surfaceNormal().normalized();
    const std::array<Vec3, 3> tips{frame.fingertip(0), frame.fingertip(1), frame.fingertip(2)};
    const Vec3 shift_palm = grasplab::landing::relaunchShift(tips, high, Vec3::UnitX(), palm.linear().transpose() * up);
    if (shift_palm.isZero()) return false;
    Vec3 shift = palm.linear() * shift_palm;
    shift -= up * shift.dot(up);
    shift_direction_ = shift.normalized();
    Vec3 pivot = Vec3::Zero();
    int n_high = 0;
    for (std::size_t f = 0; f < 3; ++f)
      if (high[f]) pivot += tips[f], ++n_high;
    level_pivot_palm_ = pivot / n_high;
    move_start_ = palm.translation();
    move_begin_ = frame.time();
    phase_ = Phase::Rise;
    ++relaunches_;
    return true;
  }

  // The moves between two landings, in the world frame: up; turned level about the high tips (their
  // point fixed to the palm); along; still.
  void relaunchStep(const grasplab::plugin::SensorFrame& frame, grasplab::plugin::Command& command) {
    const Eigen::Isometry3d palm = frame.palmPose();
    const Vec3 up = frame.surfaceNormal().normalized();
    const Vec3 moved = palm.translation() - move_start_;
    const Eigen::AngleAxisd tilt(launch_orientation_ * Eigen::Quaterniond(palm.linear()).conjugate());  // now -> launch, world
    if (phase_ == Phase::Rise && moved.dot(up) >= relaunch_rise_) {
      phase_ = Phase::Level;
    } else if (phase_ == Phase::Level && std::abs(tilt.angle()) < kLevelToleranceRad) {
      phase_ = Phase::Shift;
      move_start_ = palm.translation();
    } else if (phase_ == Phase::Shift && moved.dot(shift_direction_) >= relaunch_shift_ - 1e-12) {  // a unit vector (beginRelaunch)
      phase_ = Phase::Pause;
      pause_until_ = frame.time() + relaunch_pause_;
    } else if (phase_ == Phase::Pause && frame.time() >= pause_until_) {
      phase_ = Phase::Landing;
      beginLanding(frame);
    }
    Vec3 v = Vec3::Zero(), omega = Vec3::Zero();
    if (phase_ == Phase::Rise) v = relaunch_speed_ * up;
    if (phase_ == Phase::Shift) v = relaunch_speed_ * shift_direction_;
    if (phase_ == Phase::Level) {
      // Proportional to the remaining turn (time constant kLevelTimeConstantS), at most relaunch_turn_speed_radps.
      const double rate = std::min(relaunch_turn_speed_, std::abs(tilt.angle()) / kLevelTimeConstantS);
      omega = rate * tilt.axis();  // AngleAxisd's angle is in [0, pi]
      v = omega.cross(palm.translation() - palm * level_pivot_palm_);
    }
    command.handTwist(v, omega, grasplab::plugin::TwistFrame::World);
  }

  grasplab::plugin::Status withMetrics(grasplab::plugin::Status s, double t) const {
    for (int f = 0; f < 3; ++f) s.metric("touch_time_f" + std::to_string(f + 1) + "_s", touch_time_[static_cast<std::size_t>(f)]);
    for (std::size_t k = 0; k < 3; ++k) s.metric("touch_order_" + std::to_string(k + 1), k < order_.size() ? order_[k] : 0);
    s.metric("landing_duration_s", t);
    s.metric("last_touch_s", landed_time_);
    s.metric("settled_press_n", compliance_.filtered());
    s.metric("relaunches", relaunches_);
    s.metric("highest_touch_m", highest_touch_m_);
    return s;
  }

  double threshold_ = 50, attractive_ = 6, angular_speed_ = 0.25, timeout_ = 10;
  grasplab::plugin::ForceCompliance compliance_;
  int debounce_ = 2;
  std::array<int, 3> strain_ref_{}, seen_{};
  std::array<bool, 3> contact_{};
  double release_ = 0.5;
  double settle_tolerance_ = 1.0, settle_hold_ = 0.05, settle_max_ = 0.0, landed_time_ = -1.0, settled_since_ = -1.0;
  bool latch_ = true;
  std::array<double, 3> touch_time_{}, touch_height_{};  // s; m above the perceived surface
  Vec3 force_ref_ = Vec3::Zero();
  std::vector<int> order_;
  double high_touch_ = 0.0, relaunch_rise_ = 0.02, relaunch_shift_ = 0.02, relaunch_speed_ = 0.03, relaunch_pause_ = 0.2, relaunch_turn_speed_ = 0.5;
  int max_relaunches_ = 2, relaunches_ = 0;
  double highest_touch_m_ = 0.0, pause_until_ = 0.0;
  double landing_start_ = 0.0, move_begin_ = 0.0;  // s: this landing began; the moves before the next began
  Phase phase_ = Phase::Landing;
  static constexpr double kLevelToleranceRad = 0.01;   // levelled within this of the launch orientation
  static constexpr double kLevelTimeConstantS = 0.2;   // the levelling's proportional gain is 1 / this
  Eigen::Quaterniond launch_orientation_ = Eigen::Quaterniond::Identity();  // palm in world at start
  Vec3 level_pivot_palm_ = Vec3::Zero();  // m, palm frame: the high tips' centroid
  Vec3 shift_direction_ = Vec3::Zero(), move_start_ = Vec3::Zero();
};

}  // namespace

GRASPLAB_REGISTER_PRIMITIVE(CompliantLanding)

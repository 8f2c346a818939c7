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
    i.version = "1.1.0";
    i.description = "Force-compliant finger landing on the support surface (Algorithm 1)";
    i.parameters = {
        real("strain_threshold_counts", 50, 1, 2000, "counts", "finger contact when |S - S_ref| exceeds this (paper: 50)"),
        grasplab::plugin::integer("contact_debounce_cycles", 2, 1, 50, "cycles", "a contact must persist this many control cycles"),
        real("contact_release_fraction", 0.5, 0.0, 1.0, "", "a contact ends when |S - S_ref| falls below this fraction of the threshold"),
        grasplab::plugin::boolean("latch_contacts", true, "a finger once down counts as down (the force loop keeps it there)"),
        real("attractive_force_n", 10.0, 0.0, 30.0, "N", "F_t: fingertip push the hand settles at; drives the approach in free space"),
        real("angular_speed_radps", 0.25, 0.0, 3.0, "rad/s", "rotation speed about the control axis"),
        real("timeout_s", 10.0, 0.1, 300.0, "s", "landing_timeout after this long"),
        real("settle_tolerance_n", 1.0, 0.0, 30.0, "N", "after the last touch: done once |f_n - F_t| stays below this"),
        real("settle_hold_s", 0.05, 0.0, 5.0, "s", "... for this long"),
        real("settle_max_s", 0.0, 0.0, 10.0, "s", "settling ends after this long even if the press still differs (0: no settling)"),
    };
    for (auto& c : grasplab::plugin::complianceParameters()) i.parameters.push_back(c);
    i.sensor_channels = GRASPLAB_SENSE_WRIST_FT | GRASPLAB_SENSE_STRAIN | GRASPLAB_SENSE_HAND_POSE;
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
  }

  void start(const grasplab::plugin::SensorFrame& frame) override {
    for (int f = 0; f < 3; ++f) {
      strain_ref_[static_cast<std::size_t>(f)] = frame.strain(f);
      seen_[static_cast<std::size_t>(f)] = 0;
      contact_[static_cast<std::size_t>(f)] = false;
      touch_time_[static_cast<std::size_t>(f)] = -1.0;
    }
    force_ref_ = frame.wristForcePalm();
    compliance_.reset();
    order_.clear();
    landed_time_ = -1.0;
    settled_since_ = -1.0;
  }

  grasplab::plugin::Status update(const grasplab::plugin::SensorFrame& frame, double dt, grasplab::plugin::Command& command) override {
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
    if (frame.time() > timeout_) {
      command.handTwist(Vec3::Zero(), Vec3::Zero());
      return withMetrics(grasplab::plugin::Status::failed("landing_timeout"), frame.time());
    }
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
  grasplab::plugin::Status withMetrics(grasplab::plugin::Status s, double t) const {
    for (int f = 0; f < 3; ++f) s.metric("touch_time_f" + std::to_string(f + 1) + "_s", touch_time_[static_cast<std::size_t>(f)]);
    for (std::size_t k = 0; k < 3; ++k) s.metric("touch_order_" + std::to_string(k + 1), k < order_.size() ? order_[k] : 0);
    s.metric("landing_duration_s", t);
    s.metric("last_touch_s", landed_time_);
    s.metric("settled_press_n", compliance_.filtered());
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
  std::array<double, 3> touch_time_{};
  Vec3 force_ref_ = Vec3::Zero();
  std::vector<int> order_;
};

}  // namespace

GRASPLAB_REGISTER_PRIMITIVE(CompliantLanding)

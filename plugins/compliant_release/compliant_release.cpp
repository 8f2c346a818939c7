// compliant_release: force-compliant object release (Kazemi et al. 2012, Section V-C).
//
// The hand, holding the object above the surface, moves down along its palm normal until the
// wrist force shows the surface (the object meeting it: the push along the palm normal passes
// the contact level F_r), and opens the fingers along their waypoints while the hand complies
// with F_d = F - F_r (v = K_fp * deadband(-F_d)), holding the push at that level so that opening
// neither presses the object into the surface nor lifts it. Then it retracts.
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
    i.version = "1.0.0";
    i.description = "Force-compliant release of a held object onto the support surface";
    i.parameters = {
        real("descend_speed_mps", 0.02, 0.001, 0.2, "m/s", "palm-normal speed while looking for the surface"),
        real("max_comply_speed_mps", 0.005, 0.0, 0.2, "m/s", "limit on the compliant velocity while the fingers open"),
        real("open_deadband_n", 8.0, 0.0, 30.0, "N", "while opening, F - F_r within this moves nothing (the object's weight passing to the surface)"),
        real("contact_force_n", 3.0, 0.1, 30.0, "N", "push along the palm normal that signals the surface (1.5 N fired on the carried load swinging, opening the hand in the air)"),
        real("max_descent_m", 0.25, 0.01, 1.0, "m", "release_failed when no surface within this"),
        real("open_inner_rad", 0.8, 0.0, 2.4, "rad", "inner-joint angle the fingers open to"),
        real("waypoint_step_rad", 0.02, 0.005, 1.0, "rad", "spacing of the opening waypoints"),
        real("retract_m", 0.05, 0.0, 0.5, "m", "palm-normal retreat after opening"),
        real("timeout_s", 20.0, 0.1, 300.0, "s", "fails with timeout after this long"),
    };
    for (auto& c : grasplab::plugin::complianceParameters()) i.parameters.push_back(c);
    i.sensor_channels = GRASPLAB_SENSE_WRIST_FT | GRASPLAB_SENSE_JOINTS | GRASPLAB_SENSE_HAND_POSE;
    i.command_channels = GRASPLAB_COMMAND_HAND_TWIST | GRASPLAB_COMMAND_FINGER_TARGETS;
    return i;
  }

  void configure(const grasplab::plugin::Parameters& p) override {
    descend_ = p.get("descend_speed_mps");
    max_comply_ = p.get("max_comply_speed_mps");
    open_deadband_ = p.get("open_deadband_n");
    contact_ = p.get("contact_force_n");
    max_descent_ = p.get("max_descent_m");
    open_ = p.get("open_inner_rad");
    step_ = p.get("waypoint_step_rad");
    compliance_.configure(p);
    retract_ = p.get("retract_m");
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
    const Vec3 n(0, 0, 1);
    const Vec3 palm = frame.palmPose().translation();
    // The push on the surface along the palm normal, against the free-air reading at the start.
    const double f_n = (frame.wristForcePalm() - start_force_).dot(n);
    const double push = compliance_.filter(f_n, dt);
    switch (phase_) {
      case Phase::Descend:
        if (push > contact_) {
          phase_ = Phase::Open;
          contact_time_ = frame.time();
          contact_push_ = push;  // F_r: the reading at the initial contact
          command.handTwist(Vec3::Zero(), Vec3::Zero());
          break;
        }
        if ((palm - start_pos_).norm() > max_descent_) return grasplab::plugin::Status::failed("release_failed");
        command.handTwist(descend_ * n, Vec3::Zero());
        break;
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
        // Comply with the surface: hold the push at the contact level (F_d = F - F_r with F_r
        // taken as the reading at the contact threshold), neither pressing the object in nor
        // lifting it while the fingers let go.
        command.handTwist(compliance_.velocity(contact_push_, open_deadband_, max_comply_) * n, Vec3::Zero());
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
        command.handTwist(-2.0 * descend_ * n, Vec3::Zero());
        break;
    }
    if (frame.time() > timeout_) return grasplab::plugin::Status::failed("timeout");
    return grasplab::plugin::Status::running();
  }

 private:
  enum class Phase { Descend, Open, Retract };
  Phase phase_ = Phase::Descend;
  double descend_ = 0.02, contact_ = 1.5, max_descent_ = 0.25, open_ = 0.8, step_ = 0.02;
  double max_comply_ = 0.005, open_deadband_ = 8.0, contact_push_ = 0.0, retract_ = 0.05, timeout_ = 20, contact_time_ = -1;
  grasplab::plugin::ForceCompliance compliance_;
  Vec3 start_force_ = Vec3::Zero(), start_pos_ = Vec3::Zero(), retract_from_ = Vec3::Zero();
  std::array<double, 3> waypoint_{};
};

}  // namespace

GRASPLAB_REGISTER_PRIMITIVE(CompliantRelease)

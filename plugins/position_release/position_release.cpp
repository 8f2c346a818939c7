// position_release: the release of a geometric pipeline ("open in place"). The hand, holding the
// object where the carry ended, moves straight down by a planned distance with position control
// (no force feedback: the place height comes from the plan, for example the lift height), opens
// the fingers there, and retracts straight up.
#include <grasplab/pose_servo.hpp>
#include <grasplab/primitive.hpp>

#include <algorithm>
#include <cmath>

namespace {

using grasplab::plugin::Vec3;

class PositionRelease final : public grasplab::plugin::Primitive {
 public:
  static grasplab::plugin::PrimitiveInfo info() {
    using grasplab::plugin::real;
    grasplab::plugin::PrimitiveInfo i;
    i.name = "position_release";
    i.version = "1.0.0";
    i.description = "Open-in-place release: lower by a planned distance with position control, open, retract";
    i.parameters = {
        real("descent_m", 0.15, 0.0, 1.0, "m", "straight down (world -z) before opening; set it to the lift height to put the object back at its height"),
        real("speed_mps", 0.03, 0.005, 0.5, "m/s", "palm speed while lowering and retracting"),
        real("position_gain_per_s", 4.0, 0.1, 50.0, "1/s", "palm velocity per metre of position error"),
        real("open_inner_rad", 0.8, 0.0, 2.4, "rad", "inner-joint angle the fingers open to"),
        real("retract_m", 0.05, 0.0, 0.5, "m", "straight up after opening"),
        real("timeout_s", 20.0, 0.1, 300.0, "s", "fails with timeout after this long"),
    };
    i.sensor_channels = GRASPLAB_SENSE_JOINTS | GRASPLAB_SENSE_HAND_POSE;
    i.command_channels = GRASPLAB_COMMAND_HAND_TWIST | GRASPLAB_COMMAND_FINGER_TARGETS;
    return i;
  }

  void configure(const grasplab::plugin::Parameters& p) override {
    descent_ = p.get("descent_m");
    servo_.max_speed_mps = p.get("speed_mps");
    servo_.gain_per_s = p.get("position_gain_per_s");
    servo_.reach_m = 0.002;
    open_ = p.get("open_inner_rad");
    retract_ = p.get("retract_m");
    timeout_ = p.get("timeout_s");
  }

  void start(const grasplab::plugin::SensorFrame& frame) override {
    place_ = frame.palmPose().translation() - Vec3(0, 0, descent_);
    away_ = place_ + Vec3(0, 0, retract_);
    phase_ = Phase::Lower;
  }

  grasplab::plugin::Status update(const grasplab::plugin::SensorFrame& frame, double, grasplab::plugin::Command& command) override {
    const double t = frame.time();
    switch (phase_) {
      case Phase::Lower:
        if (servo_.moveTo(frame, place_, command)) {
          phase_ = Phase::Open;
          open_since_ = t;
          command.fingerTargets({open_, open_, open_});
        }
        break;
      case Phase::Open: {
        (void)servo_.moveTo(frame, place_, command);
        bool open = true;
        for (int f = 0; f < 3; ++f) open = open && (frame.fingerReached(f) || frame.fingerStuck(f));
        if ((open && t - open_since_ > 0.1) || t - open_since_ > 2.0) phase_ = Phase::Retract;
        break;
      }
      case Phase::Retract:
        if (servo_.moveTo(frame, away_, command)) {
          command.handTwist(Vec3::Zero(), Vec3::Zero(), grasplab::plugin::TwistFrame::World);
          return grasplab::plugin::Status::succeeded().metric("release_duration_s", t);
        }
        break;
    }
    if (t > timeout_) return grasplab::plugin::Status::failed("timeout");
    return grasplab::plugin::Status::running();
  }

 private:
  enum class Phase { Lower, Open, Retract };


  Phase phase_ = Phase::Lower;
  grasplab::plugin::PoseServo servo_;
  double descent_ = 0.15, open_ = 0.8, retract_ = 0.05, timeout_ = 20, open_since_ = 0;
  Vec3 place_ = Vec3::Zero(), away_ = Vec3::Zero();
};

}  // namespace

GRASPLAB_REGISTER_PRIMITIVE(PositionRelease)

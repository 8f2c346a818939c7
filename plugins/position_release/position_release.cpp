// position_release: the release of a geometric pipeline ("open in place"). The hand, holding the
// object where the carry ended, moves straight down by a planned distance with position control
// (no force feedback: the place height comes from the plan, for example the lift height), opens
// the fingers there, and retracts straight up. The planned descent is cut short where the hand's
// current configuration (fingertips from the finger encoders) would bring a fingertip closer to
// the perceived table than `tip_clearance_m`: a planner checks the place pose against the table
// with the hand as it is, not as it was at the grasp. A move not reached within `move_timeout_s`
// (the object touched the table first: it sat lower in the hand than at the grasp) is given up and
// the next phase starts where the hand is, as the geometric grasp's moves are.
#include <grasplab/pose_servo.hpp>
#include <grasplab/primitive.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace {

using grasplab::plugin::Vec3;

class PositionRelease final : public grasplab::plugin::Primitive {
 public:
  static grasplab::plugin::PrimitiveInfo info() {
    using grasplab::plugin::real;
    grasplab::plugin::PrimitiveInfo i;
    i.name = "position_release";
    i.version = "1.2.0";
    i.description = "Open-in-place release: lower by a planned distance with position control, open, retract";
    i.parameters = {
        real("descent_m", 0.15, 0.0, 1.0, "m", "straight down (world -z) before opening; set it to the lift height to put the object back at its height"),
        real("speed_mps", 0.03, 0.005, 0.5, "m/s", "palm speed while lowering and retracting"),
        real("position_gain_per_s", 4.0, 0.1, 50.0, "1/s", "palm velocity per metre of position error"),
        real("open_inner_rad", 0.3, 0.0, 2.4, "rad",
             "inner-joint angle the fingers open to (0.8 left the hammer's handle caged by the curled outer links)"),
        real("retract_m", 0.05, 0.0, 0.5, "m", "straight up after opening"),
        real("tip_clearance_m", 0.012, -0.05, 0.2, "m",
             "the descent stops where the lowest fingertip centre would be this far above the perceived table (BH8-280 tip radius 9 mm + 3 mm)"),
        real("move_timeout_s", 8.0, 0.1, 60.0, "s", "a move not reached in this long is given up and the next phase starts"),
        real("timeout_s", 20.0, 0.1, 300.0, "s", "fails with timeout after this long"),
    };
    i.sensor_channels = GRASPLAB_SENSE_JOINTS | GRASPLAB_SENSE_HAND_POSE | GRASPLAB_SENSE_PERCEPTION;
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
    tip_clearance_ = p.get("tip_clearance_m");
    move_timeout_ = p.get("move_timeout_s");
    timeout_ = p.get("timeout_s");
  }

  void start(const grasplab::plugin::SensorFrame& frame) override {
    // How far the hand may go down (world -z) before a fingertip centre comes within
    // tip_clearance_ of the perceived table plane.
    const Eigen::Isometry3d palm = frame.palmPose();
    const Vec3 n = frame.surfaceNormal().normalized();
    double lowest = std::numeric_limits<double>::infinity();
    for (int f = 0; f < 3; ++f) lowest = std::min(lowest, (palm * frame.fingertip(f) - frame.surfacePoint()).dot(n));
    planned_descent_ = n.z() > 1e-6 ? std::clamp((lowest - tip_clearance_) / n.z(), 0.0, descent_) : descent_;
    place_ = palm.translation() - Vec3(0, 0, planned_descent_);
    phase_ = Phase::Lower;
    descent_given_up_ = false;
  }

  grasplab::plugin::Status update(const grasplab::plugin::SensorFrame& frame, double, grasplab::plugin::Command& command) override {
    const double t = frame.time();
    switch (phase_) {
      case Phase::Lower:
        descent_given_up_ = t > move_timeout_;
        if (servo_.moveTo(frame, place_, command) || descent_given_up_) {
          if (descent_given_up_) place_ = frame.palmPose().translation();  // open where the hand stopped
          away_ = place_ + Vec3(0, 0, retract_);
          phase_ = Phase::Open;
          open_since_ = t;
          command.fingerTargets({open_, open_, open_});
        }
        break;
      case Phase::Open: {
        (void)servo_.moveTo(frame, place_, command);
        bool open = true;
        for (int f = 0; f < 3; ++f) open = open && (frame.fingerReached(f) || frame.fingerStuck(f));
        if ((open && t - open_since_ > 0.1) || t - open_since_ > 2.0) {
          phase_ = Phase::Retract;
          retract_since_ = t;
        }
        break;
      }
      case Phase::Retract:
        if (servo_.moveTo(frame, away_, command) || t - retract_since_ > move_timeout_) {
          command.handTwist(Vec3::Zero(), Vec3::Zero(), grasplab::plugin::TwistFrame::World);
          return grasplab::plugin::Status::succeeded().metric("release_duration_s", t).metric("release_descent_m", planned_descent_)
              .metric("release_descent_given_up", descent_given_up_ ? 1.0 : 0.0);
        }
        break;
    }
    if (t > timeout_) return grasplab::plugin::Status::failed("timeout");
    return grasplab::plugin::Status::running();
  }

 private:
  enum class Phase { Lower, Open, Retract };


  Phase phase_ = Phase::Lower;
  bool descent_given_up_ = false;
  grasplab::plugin::PoseServo servo_;
  double descent_ = 0.15, open_ = 0.3, retract_ = 0.05, timeout_ = 20, open_since_ = 0, retract_since_ = 0, move_timeout_ = 8.0, tip_clearance_ = 0.012, planned_descent_ = 0.0;
  Vec3 place_ = Vec3::Zero(), away_ = Vec3::Zero();
};

}  // namespace

GRASPLAB_REGISTER_PRIMITIVE(PositionRelease)

// lift_transport: lift the grasped object to a height above where the grasp ended, carry it by a
// horizontal offset, and watch for a drop. A 0.3 s pause once the hand is clear of the surface
// weighs the load: the wrist force (hand plus object) and the squeezing fingers' strains are
// recorded; the object is
// "dropped" when the carried load falls by more than the drop force or when every finger loses its
// squeeze (strain back by more than the drop threshold). A finger reaching its target is no sign
// of an empty hand: after the TorqueSwitch breaks away on the object the motor reaches its
// target through the outer link while the finger still holds (1.1.0 dropped that signal).
#include <grasplab/primitive.hpp>

#include <algorithm>
#include <cmath>

namespace {

using grasplab::plugin::Vec3;

class LiftTransport final : public grasplab::plugin::Primitive {
 public:
  static grasplab::plugin::PrimitiveInfo info() {
    using grasplab::plugin::real;
    grasplab::plugin::PrimitiveInfo i;
    i.name = "lift_transport";
    i.version = "1.1.0";
    i.description = "Lift the grasped object, carry it to a target, detect a drop";
    i.parameters = {
        real("lift_height_m", 0.15, 0.0, 1.0, "m", "palm rise above its pose at the start"),
        real("transport_x_m", 0.0, -1.0, 1.0, "m", "world x offset of the carry"),
        real("transport_y_m", 0.0, -1.0, 1.0, "m", "world y offset of the carry"),
        real("speed_mps", 0.06, 0.005, 0.5, "m/s", "palm speed while lifting and carrying"),
        real("hold_s", 0.5, 0.0, 30.0, "s", "hold at the target before finishing"),
        real("clearance_m", 0.02, 0.0, 0.5, "m", "rise after which the grasp's strains are recorded as the held reference"),
        real("drop_threshold_counts", 400, 1, 4000, "counts", "a finger lost its squeeze when its strain moves this far from the held reference"),
        real("drop_force_n", 1.0, 0.01, 100.0, "N",
             "a fall of the carried load (along gravity) by this much, and by more than half the object's weighed load, is a drop (static readings wander by up to about 0.6 N)"),
        real("drop_confirm_s", 0.2, 0.0, 5.0, "s",
             "the load must stay lighter by drop_force_n this long (an object swinging in the hand lightens the reading for a moment)"),
        real("timeout_s", 20.0, 0.1, 300.0, "s", "fails with timeout after this long"),
    };
    i.sensor_channels = GRASPLAB_SENSE_WRIST_FT | GRASPLAB_SENSE_STRAIN | GRASPLAB_SENSE_JOINTS | GRASPLAB_SENSE_HAND_POSE;
    i.command_channels = GRASPLAB_COMMAND_HAND_TWIST;
    return i;
  }

  void configure(const grasplab::plugin::Parameters& p) override {
    lift_ = p.get("lift_height_m");
    offset_ = Vec3(p.get("transport_x_m"), p.get("transport_y_m"), 0.0);
    speed_ = p.get("speed_mps");
    hold_ = p.get("hold_s");
    clearance_ = p.get("clearance_m");
    drop_threshold_ = p.get("drop_threshold_counts");
    drop_force_ = p.get("drop_force_n");
    drop_confirm_ = p.get("drop_confirm_s");
    timeout_ = p.get("timeout_s");
  }

  void start(const grasplab::plugin::SensorFrame& frame) override {
    start_ = frame.palmPose().translation();
    goal_ = start_ + Vec3(0, 0, lift_) + offset_;
    at_goal_since_ = -1.0;
    has_held_ = false;
    weigh_since_ = -1.0;
    filtered_load_ = (frame.palmPose().linear() * frame.wristForcePalm()).z();
    start_load_ = filtered_load_;
    lighter_since_ = -1.0;
  }

  grasplab::plugin::Status update(const grasplab::plugin::SensorFrame& frame, double, grasplab::plugin::Command& command) override {
    const Vec3 palm = frame.palmPose().translation();
    const Vec3 load = frame.palmPose().linear() * frame.wristForcePalm();  // world frame
    filtered_load_ += 0.05 * (load.z() - filtered_load_);  // about 4 Hz at 500 Hz
    // Phases: rise to the clearance height, pause there to weigh the load, lift the rest of the
    // way, carry, hold at the goal.
    const Vec3 clear = start_ + Vec3(0, 0, std::min(clearance_, lift_));
    const Vec3 above = start_ + Vec3(0, 0, lift_);
    Vec3 target = goal_;
    if (!has_held_) {
      target = clear;
      if ((clear - palm).norm() < 0.002) {
        if (weigh_since_ < 0) weigh_since_ = frame.time();
        if (frame.time() - weigh_since_ > 0.3) {
          held_load_ = filtered_load_;
          for (int f = 0; f < 3; ++f) held_[static_cast<std::size_t>(f)] = frame.strain(f);
          has_held_ = true;
        }
      }
    } else if (palm.z() < above.z() - 0.005) {
      target = above;
    }
    const Vec3 error = target - palm;
    const double distance = error.norm();
    const Vec3 v = distance > 1e-9 ? Vec3(error * std::min(speed_, 2.0 * distance) / distance) : Vec3::Zero();
    command.handTwist(v, Vec3::Zero(), grasplab::plugin::TwistFrame::World);

    int released = 0;
    for (int f = 0; f < 3; ++f) {
      if (has_held_ && std::abs(frame.strain(f) - held_[static_cast<std::size_t>(f)]) > drop_threshold_) ++released;
    }
    if (has_held_ && (goal_ - palm).norm() < 0.005) {
      if (at_goal_since_ < 0) at_goal_since_ = frame.time();
    }
    // The arm holds the load up: a lost object lowers the upward force by its weight. Judged
    // while still (moving, the hand's own inertia swamps light objects).
    const bool holding = at_goal_since_ >= 0 && frame.time() - at_goal_since_ > 0.2;
    // Lighter by drop_force_n and by more than half the weighed object (held load less the
    // hand's own, read at the start while the object still rested on the table).
    const double object_load = held_load_ - start_load_;
    if (holding && held_load_ - filtered_load_ > std::max(drop_force_, 0.5 * object_load)) {
      if (lighter_since_ < 0) lighter_since_ = frame.time();
    } else {
      lighter_since_ = -1.0;
    }
    const bool lighter = lighter_since_ >= 0 && frame.time() - lighter_since_ >= drop_confirm_;
    const int signal = lighter ? 1 : released == 3 ? 2 : 0;
    if (signal != 0)  // drop_signal: 1 lighter load, 2 squeeze lost
      return grasplab::plugin::Status::failed("dropped")
          .metric("held_load_n", held_load_)
          .metric("load_n", filtered_load_)
          .metric("drop_signal", signal);
    if (holding && frame.time() - at_goal_since_ >= std::max(hold_, 0.2)) {
      command.handTwist(Vec3::Zero(), Vec3::Zero(), grasplab::plugin::TwistFrame::World);
      return grasplab::plugin::Status::succeeded().metric("lift_duration_s", frame.time()).metric("held_load_n", held_load_);
    }
    if (frame.time() > timeout_) return grasplab::plugin::Status::failed("timeout");
    return grasplab::plugin::Status::running();
  }

 private:
  double lift_ = 0.15, speed_ = 0.06, hold_ = 0.5, timeout_ = 20, at_goal_since_ = -1, clearance_ = 0.02, drop_threshold_ = 100;
  bool has_held_ = false;
  double drop_force_ = 1.0, drop_confirm_ = 0.2, start_load_ = 0, lighter_since_ = -1, held_load_ = 0, filtered_load_ = 0, weigh_since_ = -1;
  std::array<int, 3> held_{};
  Vec3 offset_ = Vec3::Zero(), start_ = Vec3::Zero(), goal_ = Vec3::Zero();
};

}  // namespace

GRASPLAB_REGISTER_PRIMITIVE(LiftTransport)

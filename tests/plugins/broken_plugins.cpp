// Test plugins for the host, one library per BROKEN_KIND: deliberately broken ones (1-5), one
// that finishes in its first cycle with a command (6), and one that refuses its parameters when
// configured (7).
#include <grasplab/primitive.hpp>

#include <limits>
#include <stdexcept>

namespace {

class Faulty final : public grasplab::plugin::Primitive {
 public:
  static grasplab::plugin::PrimitiveInfo info() {
    grasplab::plugin::PrimitiveInfo i;
    i.name = BROKEN_NAME;
    i.version = "0.0.1";
    i.description = "a deliberately broken test plugin";
    i.parameters = {grasplab::plugin::real("speed_mps", 0.01, 0.0, 1.0, "m/s", "test parameter"),
                    grasplab::plugin::choice("mode", "pinch,envelop", 0, "test choice")};
    i.command_channels = GRASPLAB_COMMAND_HAND_TWIST | GRASPLAB_COMMAND_FINGER_TARGETS;
    return i;
  }
#if BROKEN_KIND == 7
  void configure(const grasplab::plugin::Parameters&) override {
    throw std::invalid_argument("deliberately refuses every parameter set");
  }
#endif
  void start(const grasplab::plugin::SensorFrame&) override {}
  grasplab::plugin::Status update(const grasplab::plugin::SensorFrame& frame, double, grasplab::plugin::Command& command) override {
#if BROKEN_KIND == 3
    if (frame.time() >= 0.01) throw std::runtime_error(
        "deliberate failure in update, with a reason as long as a planner's: no valid grasp of 6000 candidates "
        "(1742 near table, 2210 without force closure, 1301 below quality, 747 colliding on approach); end of reason");
#elif BROKEN_KIND == 4
    command.handTwist(grasplab::plugin::Vec3(0, 0, std::numeric_limits<double>::quiet_NaN()), grasplab::plugin::Vec3::Zero());
    return grasplab::plugin::Status::running();
#elif BROKEN_KIND == 6
    command.fingerTargets({0.5, 0.6, 0.7});
    return grasplab::plugin::Status::succeeded();
#endif
    (void)frame;
    command.handTwist(grasplab::plugin::Vec3::Zero(), grasplab::plugin::Vec3::Zero());
    return grasplab::plugin::Status::running();  // BROKEN_KIND 5: never finishes
  }
};

}  // namespace

#if BROKEN_KIND == 1 || BROKEN_KIND == 2
// A hand-made table with a wrong ABI version (1) or a wrong struct size (2).
extern "C" __attribute__((visibility("default"))) const grasplab_plugin_api* grasplab_plugin_entry(void) {
  static grasplab_plugin_api api = [] {
    grasplab_plugin_api a = *grasplab::plugin::detail::Adapter<Faulty>::api();
#if BROKEN_KIND == 1
    a.abi_version = 99;
#else
    a.struct_size = sizeof(grasplab_plugin_api) + 8;
#endif
    return a;
  }();
  return &api;
}
#else
GRASPLAB_REGISTER_PRIMITIVE(Faulty)
#endif

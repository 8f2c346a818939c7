// A table, the WAM + BH8-280 and (optionally) an object, with a RobotSession: the scene the
// primitive tests run in.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "grasplab/experiment.hpp"
#include "grasplab/ground_truth.hpp"
#include "grasplab/hand_kinematics.hpp"
#include "grasplab/launch.hpp"
#include "grasplab/plugin_host.hpp"
#include "grasplab/robot_session.hpp"
#include "grasplab/scene.hpp"
#include "test_support.hpp"

namespace grasplab::test {

struct TableScene {
  std::unique_ptr<World> world;
  Body* table = nullptr;
  Body* robot = nullptr;
  Body* object = nullptr;
  std::unique_ptr<RobotSession> session;
  btTransform surface;  // table top frame, world

  // The surface at z = 0.10 m under the palm-down pose.
  // `object_yaw` turns the object about the surface normal (rad) where it is placed.
  explicit TableScene(const SessionParams& params = {}, const std::string& object_name = "", double object_yaw = 0.0) {
    world = std::make_unique<World>(PhysicsSettings{}, options().materials);
    table = &world->addBody(load("scenes/table.urdf"), btTransform(btQuaternion::getIdentity(), btVector3(0.75, 0.0, 0.10)),
                            BodyOptions{"table", true, false});
    surface = supportSurfaceFrame(*table, 0);
    robot = &world->addBody(load("robots/wam7_bh280.urdf"), btTransform::getIdentity(), BodyOptions{"robot", true, true});
    // Palm pointing straight down at about (0.56, 0, 0.24) m.
    const std::vector<double>& q = wamPalmDownJoints();
    for (std::size_t k = 0; k < q.size(); ++k) robot->resetJointPosition("wam_j" + std::to_string(k + 1), q[k]);
    if (!object_name.empty()) {
      auto model = load("objects/" + object_name + ".urdf");
      btTransform on_table = surface;
      on_table.getOrigin() += btVector3(-0.19, 0.0, 0.0);  // under the palm-down pose
      on_table.setBasis(on_table.getBasis() * btMatrix3x3(btQuaternion(btVector3(0, 0, 1), object_yaw)));
      object = &world->addBody(model, restingPose(*model, 0, on_table), BodyOptions{object_name, false, true});
    }
    session = std::make_unique<RobotSession>(*world, *robot, params);
    Perception p;
    p.surface_point = surface.getOrigin();
    p.surface_normal = surface.getBasis().getColumn(2);
    if (object) p.object_pose = object->rootPose();
    session->setPerception(p);
    session->setObject(object);
  }

  // Places the palm (grasplab::launchPalmPose) so that the fingertip centres are `hover_m` above
  // the surface, the grasp centre over `above` (world), palm x along `yaw`, tilted by `tilt`
  // (applied about the grasp centre).
  bool launch(const btVector3& above, double yaw, const btQuaternion& tilt, double hover_m, std::string* why = nullptr) {
    LaunchRequest r;
    r.target_world = above;
    r.x_hint_world = btVector3(std::cos(yaw), std::sin(yaw), 0.0);
    r.surface_point = surface.getOrigin();
    r.surface_normal = surface.getBasis().getColumn(2);
    r.hover_m = hover_m + kTipRadius;
    r.tilt_rad = tilt.getAngle();
    r.tilt_axis_world = tilt.getAngle() > 0.0 ? tilt.getAxis() : btVector3(1, 0, 0);
    return session->placePalm(launchPalmPose(fingertipsInPalm(session->rig()), r), why);
  }
  static constexpr double kTipRadius = 0.009;  // m; `hover_m` above is measured from the tips' bottom

  double peakFingerForce() const { return measureContactForces(world->bullet(), session->rig()).peak_finger_force_n; }
};

inline std::shared_ptr<PluginLibrary> builtPlugin(const std::string& name) {
  static const PluginRegistry registry({GRASPLAB_BUILT_PLUGIN_DIR});
  auto lib = registry.find(name);
  if (!lib) throw std::runtime_error("plugin '" + name + "' was not built into " GRASPLAB_BUILT_PLUGIN_DIR);
  return lib;
}

inline std::unique_ptr<PrimitiveInstance> makePrimitive(const std::string& name, const std::map<std::string, ParameterValue>& given = {}) {
  auto lib = builtPlugin(name);
  std::vector<std::string> problems;
  const std::vector<double> values = resolveParameters(lib->description(), given, problems);
  if (!problems.empty()) throw std::runtime_error(problems.front());
  return std::make_unique<PrimitiveInstance>(lib, values);
}

// A primitive's metric by name (PrimitiveOutcome::metrics), if it reported one.
inline std::optional<double> findMetric(const std::vector<std::pair<std::string, double>>& metrics, const std::string& name) {
  for (const auto& [key, value] : metrics)
    if (key == name) return value;
  return std::nullopt;
}

}  // namespace grasplab::test

#include "grasplab/trial.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <optional>
#include <set>
#include <sstream>

#include "grasplab/assets.hpp"
#include "grasplab/ground_truth.hpp"
#include "grasplab/hand_kinematics.hpp"
#include "grasplab/launch.hpp"
#include "grasplab/random.hpp"
#include "grasplab/mass_properties.hpp"
#include "grasplab/resting_poses.hpp"
#include "grasplab/rig.hpp"
#include "grasplab/robot_session.hpp"
#include "grasplab/scene.hpp"
#include "grasplab/urdf_loader.hpp"
#include "grasplab/world.hpp"
#include "rotation_angle.hpp"

namespace grasplab {

const std::vector<double>& wamPalmDownJoints() {
  static const std::vector<double> q{0, 0.85, 0, 2.05, 0, 0.241593, 0};
  return q;
}

const std::vector<std::string>& trialOutcomes() {
  static const std::vector<std::string> outcomes{"success",        "plan_failed",     "landing_timeout", "missed",
                                                 "dropped",        "release_failed",  "finger_overload", "timeout",
                                                 "sim_error",      "plugin_error"};
  return outcomes;
}

namespace {

namespace fs = std::filesystem;

// The arm's configuration at the start of a trial (rad): the descriptor's, or the WAM's palm-down.
const std::vector<double>& armStartJoints(const ExperimentSpec& spec) {
  return spec.launch.arm_start_rad.empty() ? wamPalmDownJoints() : spec.launch.arm_start_rad;
}

// A measured value in a trial's reason, to one decimal ("12.3"; never "-0.0").
std::string oneDecimal(double value) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1) << std::round(value * 10.0) / 10.0 + 0.0;
  return out.str();
}

// An object whose centre of mass is this far below where it lay on the table has left the table
// (no object rests on the table with its centre of mass 5 cm lower than it started).
constexpr double kFallenOffTheTableM = 0.05;
// An object that never rose this far with the hand was `missed`; one that did and was lost, `dropped`.
constexpr double kLeftTheTableM = 0.02;

SourceLocation specLocation(const ExperimentSpec& spec, const SourceLocation& where, const std::string& element) {
  SourceLocation w = where;
  if (w.file.empty()) w.file = spec.source_file.empty() ? "<experiment>" : spec.source_file;
  if (!element.empty()) w.element = element;
  // Without a line of its own: the key's, or that of the nearest enclosing table the descriptor
  // wrote (a key left at its default has none).
  for (std::string path = element; w.line == 0 && !path.empty();) {
    if (auto it = spec.key_locations.find(path); it != spec.key_locations.end()) {
      w.line = it->second.line;
      w.column = it->second.column;
    }
    const std::size_t dot = path.find_last_of('.');
    path = dot == std::string::npos ? std::string() : path.substr(0, dot);
  }
  return w;
}

// An asset path from a descriptor, resolved inside the first of `roots` (the asset directory,
// then the descriptor's own folder) that holds it; absolute paths and paths that leave every
// root are refused, so that a study folder and its assets move together.
std::string resolveAsset(const std::vector<std::string>& roots, const std::string& relative, std::string& problem) {
  if (relative.empty()) {
    problem = "empty asset path";
    return {};
  }
  const fs::path rel(relative);
  if (rel.is_absolute()) {
    problem = "asset paths are relative to the asset directory (" + roots.front() + ")" +
              (roots.size() > 1 ? " or the descriptor's folder" : "") + "; '" + relative + "' is absolute";
    return {};
  }
  std::string searched;
  for (const std::string& root : roots) {
    std::error_code ec;
    const fs::path base = fs::weakly_canonical(fs::path(root), ec);
    const fs::path full = fs::weakly_canonical(base / rel, ec);
    const std::string b = base.string(), f = full.string();
    if (ec || f.compare(0, b.size(), b) != 0 || (f.size() > b.size() && f[b.size()] != '/')) continue;
    searched += (searched.empty() ? "" : " or ") + b;
    if (fs::is_regular_file(full, ec)) return f;
  }
  if (searched.empty()) {
    problem = "'" + relative + "' leaves the asset directory " + roots.front() + (roots.size() > 1 ? " and the descriptor's folder " + roots.back() : "");
    return {};
  }
  problem = "asset '" + relative + "' not found in " + searched;
  return {};
}

// The table's pose in the world (its URDF frame): at table_position_m, turned by table_yaw about z.
btTransform tablePose(const SceneSpec& scene) {
  return btTransform(btQuaternion(btVector3(0, 0, 1), scene.table_yaw_rad),
                     btVector3(scene.table_position_m[0], scene.table_position_m[1], scene.table_position_m[2]));
}

void addAll(DiagnosticList& problems, const InputError& e) {
  for (const Diagnostic& d : e.diagnostics()) problems.add(d.where, d.message);
}

// How far (m) a launch rises along the perceived table normal so that the pre-shaped hand `q` at
// `palm` has its lowest point `launch.clearance_m` above the perceived object's highest point; 0
// when it already has, at most `launch.max_rise_m`. The hand moves rigidly with the hover height,
// so its clearance grows by exactly the rise.
double launchRise(const GeometricGraspPlanner& geometry, const btTransform& palm, const HandConfiguration& q,
                  const Perception& perception, const LaunchSpec& launch) {
  const btVector3& up = perception.surface_normal;
  const btVector3 over_object = perception.surface_point + up * geometry.objectTop(perception.object_pose, perception.surface_point, up);
  const double short_by = launch.clearance_m - geometry.tableClearance(palm, q, over_object, up);
  return short_by > 0.0 ? std::min(short_by, launch.max_rise_m) : 0.0;
}

// The palm pose of a trial's launch (paper Section V), world frame: the hand in its current
// pre-shape (`tips_in_palm`, palm frame, m) centred above the perceived grasp site of
// `study.objects[object]`, palm x along the site's x, the fingertip plane `hover_m` above the
// perceived table, tilted by `tilt_rad` about the horizontal axis `tilt_axis_angle_rad` from the
// true support surface's x; then risen along the perceived normal until the pre-shaped hand
// clears the perceived object (LaunchSpec::clearance_m). *rise_m: that rise, m.
btTransform trialLaunchPalm(const CompiledStudy& study, std::size_t object, const PreshapeSpec& preshape,
                            const std::array<btVector3, 3>& tips_in_palm, const Perception& perception, const btTransform& surface,
                            double tilt_rad, double tilt_axis_angle_rad, double* rise_m) {
  const LaunchSpec& spec = study.spec.launch;
  const btTransform perceived_site = perception.object_pose * graspSiteInLink(*study.objects[object]);
  const btVector3 sx = surface.getBasis().getColumn(0), sy = surface.getBasis().getColumn(1);
  LaunchRequest launch;
  launch.target_world = perceived_site.getOrigin();
  launch.x_hint_world = perceived_site.getBasis().getColumn(0);
  launch.surface_point = perception.surface_point;
  launch.surface_normal = perception.surface_normal;
  launch.hover_m = spec.hover_m;
  launch.tilt_rad = tilt_rad;
  launch.tilt_axis_world = sx * std::cos(tilt_axis_angle_rad) + sy * std::sin(tilt_axis_angle_rad);
  btTransform palm = launchPalmPose(tips_in_palm, launch);
  double rise = 0.0;
  // Clear of the perceived object (perception only; the check against the true scene is placePalm's).
  if (spec.clearance_m > 0.0 && object < study.planners.size()) {
    const GeometricGraspPlanner& geometry = *study.planners[object];
    rise = launchRise(geometry, palm, geometry.coupledConfiguration(preshape.spread_rad, preshape.inner_rad), perception, spec);
    if (rise > 0.0) {
      launch.hover_m = spec.hover_m + rise;
      palm = launchPalmPose(tips_in_palm, launch);
    }
  }
  if (rise_m) *rise_m = rise;
  return palm;
}

// Corner `corner` (0..3) of an object's placement rectangle, table frame (m): center_m -+ half_size_m.
std::array<double, 2> placementCorner(const PlacementSpec& place, int corner) {
  return {place.center_m[0] + ((corner & 1) ? place.half_size_m[0] : -place.half_size_m[0]),
          place.center_m[1] + ((corner & 2) ? place.half_size_m[1] : -place.half_size_m[1])};
}

// Puts the arm's joints (`arm_links`, rig.hpp) at `q` (rad), at rest.
void resetArm(Body& robot, const std::vector<int>& arm_links, const std::vector<double>& q) {
  for (std::size_t k = 0; k < q.size(); ++k)
    robot.resetJointPosition(robot.model().links[static_cast<std::size_t>(arm_links[k] + 1)].parent_joint, q[k]);
}

// Every trial of an (object, pre-shape) pair would end plan_failed when the launch above the
// middle of the object's placement (the rectangle's centre, the middle of its yaw range, the
// middle of the launch tilt range, exact perception) cannot be taken from the arm's start in any
// natural pose the object is drawn in: a table or placement out of the arm's reach, or a
// pre-shape that puts the hand into the table. That is a problem; a launch that fails only over
// some of the rectangle's corners is a note (those trials are plan_failed, an outcome).
void checkLaunchReach(const ExperimentSpec& spec, const CompiledStudy& compiled, Body& robot, RobotSession& session,
                      const btTransform& surface, DiagnosticList& problems, std::vector<std::string>& notes) {
  const btVector3 up = surface.getBasis().getColumn(2);
  const double tilt = 0.5 * (spec.launch.tilt_rad[0] + spec.launch.tilt_rad[1]);
  for (std::size_t k = 0; k < spec.objects.size() && k < compiled.objects.size(); ++k) {
    if (!compiled.objects[k]) continue;
    const ObjectSpec& o = spec.objects[k];
    const RobotModel& model = *compiled.objects[k];
    std::vector<int> poses = o.natural_poses;
    if (k < compiled.natural_pose_chances.size() && !compiled.natural_pose_chances[k].empty()) {
      poses.clear();
      for (std::size_t p = 0; p < compiled.natural_pose_chances[k].size(); ++p) poses.push_back(static_cast<int>(p));
    }
    const PlacementSpec& place = o.placement;
    const btQuaternion yaw(btVector3(0, 0, 1), 0.5 * (place.yaw_rad[0] + place.yaw_rad[1]));
    for (const PreshapeSpec& preshape : spec.preshapes) {
      session.setPreshape(HandPreshape{preshape.spread_rad, preshape.inner_rad});
      // Whether the launch over table-frame point (x, y) can be taken in some natural pose; why not.
      auto reachable = [&](double x, double y, std::string& why) {
        const btTransform on_table = surface * btTransform(yaw, btVector3(x, y, 0.0));
        for (int pose : poses) {
          if (pose < 0 || pose >= static_cast<int>(model.natural_poses.size())) continue;
          Perception exact;
          exact.object_pose = restingPose(model, pose, on_table);
          exact.surface_point = surface.getOrigin();
          exact.surface_normal = up;
          resetArm(robot, session.rig().arm_links, armStartJoints(spec));
          const btTransform palm = trialLaunchPalm(compiled, k, preshape, fingertipsInPalm(session.rig()), exact, surface, tilt, 0.0, nullptr);
          if (session.placePalm(palm, &why)) return true;
        }
        return why.empty();  // no pose to try: reported elsewhere
      };
      std::string why;
      if (!reachable(place.center_m[0], place.center_m[1], why)) {
        problems.add(specLocation(spec, o.where, "objects." + o.name),
                     "with pre-shape '" + preshape.name + "' the launch above the middle of the placement (exact perception) fails: " + why +
                         "; every trial would end plan_failed (table_position_m, the placement's center_m and launch.hover_m place it)");
        continue;
      }
      int failed_corners = 0;
      std::string first_why;
      if (place.half_size_m[0] > 0.0 || place.half_size_m[1] > 0.0)
        for (int corner = 0; corner < 4; ++corner) {
          const std::array<double, 2> at = placementCorner(place, corner);
          why.clear();
          if (!reachable(at[0], at[1], why)) {
            if (first_why.empty()) first_why = why;
            ++failed_corners;
          }
        }
      if (failed_corners > 0)
        notes.push_back("objects." + o.name + ": with pre-shape '" + preshape.name + "' the launch over " + std::to_string(failed_corners) +
                        " of the placement rectangle's 4 corners (exact perception) fails (" + first_why +
                        "); trials placed near there will be plan_failed");
    }
  }
}

// Mistakes of a scene's layout that every trial would fail on, found in a world built once: the
// table through the robot's fixed base (no arm motion leaves it; each launch would be
// plan_failed), an object's placement rectangle with a corner off the table top (a ray down
// onto the table within 2 mm of its support surface at each corner), whose objects would fall, a
// robot that is not the hand-arm rig, and launches the arm cannot take (checkLaunchReach).
void checkSceneLayout(const ExperimentSpec& spec, const CompiledStudy& compiled, DiagnosticList& problems, std::vector<std::string>& notes) {
  try {
    World world(spec.physics, compiled.materials);
    Body& table = world.addBody(compiled.table, tablePose(spec.scene), BodyOptions{"table", true, false});
    Body& robot = world.addBody(compiled.robot, btTransform::getIdentity(), BodyOptions{"robot", true, true});
    const btTransform surface = supportSurfaceFrame(table, spec.scene.support_surface);
    const btVector3 up = surface.getBasis().getColumn(2);
    world.bullet().updateAabbs();
    for (const ObjectSpec& o : spec.objects) {
      const PlacementSpec& place = o.placement;
      for (int corner = 0; corner < 4; ++corner) {
        const auto [x, y] = placementCorner(place, corner);
        const btVector3 point = surface * btVector3(x, y, 0);
        btCollisionWorld::ClosestRayResultCallback hit(point + up * 0.05, point - up * 0.01);
        world.bullet().rayTest(hit.m_rayFromWorld, hit.m_rayToWorld, hit);
        const btMultiBodyLinkCollider* collider = hit.hasHit() ? btMultiBodyLinkCollider::upcast(hit.m_collisionObject) : nullptr;
        const bool on_table = collider && collider->m_multiBody == &table.multibody() && std::fabs((hit.m_hitPointWorld - point).dot(up)) < 2e-3;
        if (!on_table) {
          std::ostringstream msg;
          msg << "the placement rectangle's corner (" << x << ", " << y << ") m (table frame: center_m +- half_size_m) lies off the table's support surface";
          problems.add(specLocation(spec, o.where, "objects." + o.name), msg.str());
          break;
        }
      }
    }
    const RobotModel& robot_model = *compiled.robot;
    double deepest = 0.0;
    for (const ContactPoint& c : world.penetrations(robot.index(), spec.physics.collision_margin_m))
      if (c.link_a == robot_model.root_link) deepest = std::max(deepest, -c.distance_m);
    if (deepest > 0.0)
      problems.add(specLocation(spec, SourceLocation{}, "scene.table_position_m"),
                   "the table overlaps the robot's base link '" + robot_model.links[static_cast<std::size_t>(robot_model.root_link)].name + "' (" +
                       oneDecimal(deepest * 1e3) + " mm deep; table_position_m and table_yaw place the table in the world, the robot's base is at its origin)");
    // The robot as every trial drives it: the hand-arm rig (rig.hpp's names), its sensors and
    // controllers, and the arm's start configuration; checked once here rather than failing
    // each trial.
    try {
      SessionParams params;
      params.fingers = spec.hand;
      RobotSession session(world, robot, params, spec.scene.rig);
      const std::size_t arm_joints = session.rig().arm_links.size();
      const std::size_t start = armStartJoints(spec).size();
      if (start != arm_joints)
        problems.add(specLocation(spec, SourceLocation{}, "launch.arm_start_rad"),
                     (spec.launch.arm_start_rad.empty() ? "not given, and the default (the WAM's) has " : "has ") + std::to_string(start) +
                         " values; the arm of '" + spec.scene.robot + "' has " + std::to_string(arm_joints) + " joints");
      else
        checkLaunchReach(spec, compiled, robot, session, surface, problems, notes);
    } catch (const std::exception& e) {
      problems.add(specLocation(spec, SourceLocation{}, spec.key_locations.count("scene.rig") ? "scene.rig" : "scene.robot"),
                   "'" + spec.scene.robot + "' cannot be driven as the hand-arm rig that GraspLab's sensors and controllers need: " + e.what());
    }
  } catch (const std::exception& e) {
    problems.add(specLocation(spec, SourceLocation{}, "scene"), std::string("the scene could not be built: ") + e.what());
  }
}


template <class T>
int indexOf(const std::vector<T>& entries, const std::string& name) {
  for (std::size_t i = 0; i < entries.size(); ++i)
    if (entries[i].name == name) return static_cast<int>(i);
  return -1;
}

template <class T>
std::vector<std::string> namesOf(const std::vector<T>& entries) {
  std::vector<std::string> n;
  for (const T& e : entries) n.push_back(e.name);
  return n;
}

template <class T>
void checkLevels(const ExperimentSpec& spec, const std::vector<std::string>& levels, const std::vector<T>& entries,
                 const std::string& factor, DiagnosticList& problems) {
  std::set<std::string> seen;
  for (const std::string& level : levels) {
    const SourceLocation where = specLocation(spec, spec.factors.where, "factors." + factor);
    if (!seen.insert(level).second) problems.add(where, "level '" + level + "' is listed twice");
    if (indexOf(entries, level) < 0) {
      const std::string near = closestMatch(level, namesOf(entries));
      problems.add(where, "no " + factor + " named '" + level + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)"));
    }
  }
}

double sample1D(RandomStream& rng, const ErrorModel& m) {
  switch (m.kind) {
    case ErrorModel::Kind::none: return 0.0;
    case ErrorModel::Kind::gaussian: return rng.normal(0.0, m.sigma);
    case ErrorModel::Kind::uniform: return rng.uniform(-m.max, m.max);
    case ErrorModel::Kind::ring: {
      const double mag = rng.uniform(m.min, m.max);
      return rng.uniform() < 0.5 ? -mag : mag;
    }
  }
  return 0.0;
}

std::array<double, 2> sample2D(RandomStream& rng, const ErrorModel& m) {
  switch (m.kind) {
    case ErrorModel::Kind::none: return {0.0, 0.0};
    case ErrorModel::Kind::gaussian: return {rng.normal(0.0, m.sigma), rng.normal(0.0, m.sigma)};
    case ErrorModel::Kind::uniform: {
      const double r = m.max * std::sqrt(rng.uniform()), a = rng.uniform(0.0, 2.0 * M_PI);
      return {r * std::cos(a), r * std::sin(a)};
    }
    case ErrorModel::Kind::ring: {
      // Uniform over the annulus' area.
      const double r = std::sqrt(rng.uniform(m.min * m.min, m.max * m.max)), a = rng.uniform(0.0, 2.0 * M_PI);
      return {r * std::cos(a), r * std::sin(a)};
    }
  }
  return {0.0, 0.0};
}

// The object's long axis in its root link frame: the principal axis of least inertia of all its
// links (joints at 0), as the default grasp site takes it (graspSiteInLink).
btVector3 longAxisInLink(const RobotModel& m) {
  const Inertial in = m.compositeInertial();
  return in.principal_frame.getBasis().getColumn(in.leastMomentAxis());
}

double elevation(const btVector3& axis, const btVector3& normal) {
  return std::asin(std::clamp(std::fabs(axis.normalized().dot(normal)), 0.0, 1.0));
}

// The failure class of a primitive's outcome: the reason's first word when it is a known class.
std::string failureClass(const PrimitiveOutcome& o, std::string& reason) {
  if (o.outcome == "timeout" || o.outcome == "sim_error" || o.outcome == "plugin_error") {
    reason = o.reason;
    return o.outcome;
  }
  std::string word = o.outcome.substr(0, o.outcome.find_first_of(": "));
  const auto& known = trialOutcomes();
  if (word != "success" && std::find(known.begin(), known.end(), word) != known.end()) {
    reason = o.reason;
    return word;
  }
  reason = "the plugin failed with '" + o.outcome + "', which is not a GraspLab failure class";
  return "plugin_error";
}


}  // namespace

int chooseNaturalPose(const std::vector<int>& indices, const std::vector<double>& chances, double u) {
  if (chances.empty())
    return indices[static_cast<std::size_t>(std::min<double>(static_cast<double>(indices.size()) - 1.0, std::floor(u * static_cast<double>(indices.size()))))];
  int k = 0;
  double below = chances.front();
  while (k + 1 < static_cast<int>(chances.size()) && u >= below) below += chances[static_cast<std::size_t>(++k)];
  return k;
}

CompiledStudy compileStudy(const ExperimentSpec& spec, const PluginRegistry& plugins) {
  DiagnosticList problems;
  CompiledStudy out;
  out.spec = spec;
  auto at = [&](const std::string& element) { return specLocation(spec, SourceLocation{}, element); };

  // Names and counts.
  if (spec.name.empty() || spec.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.") !=
                               std::string::npos || spec.name[0] == '.')
    problems.add(at("study.name"), "the study name must be letters, digits, '_', '-' or '.' (it names the output folder)");
  if (spec.trials_per_condition < 1 || spec.trials_per_condition > 1000000)
    problems.add(at("study.trials_per_condition"), "must be in [1, 1000000]");
  if (spec.objects.empty()) problems.add(at("objects"), "the study has no objects ([objects.NAME] with asset = ...)");
  if (spec.preshapes.empty()) problems.add(at("preshapes"), "the study has no pre-shapes ([preshapes.NAME])");
  if (spec.methods.empty()) problems.add(at("methods"), "the study has no methods ([methods.NAME] with steps = [...])");
  // The controllers run every control period (500 Hz) over a whole number of physics steps.
  const double control_period_s = SessionParams{}.control_period_s;
  if (!controlPeriodInWholeSteps(control_period_s, spec.physics.time_step_s)) {
    std::ostringstream msg;
    msg << "must divide the " << 1.0 / control_period_s << " Hz control period (" << control_period_s
        << " s) into whole physics steps (" << control_period_s << " / N s: 0.002, 0.001, 0.0005, ...); got " << spec.physics.time_step_s << " s";
    problems.add(at("physics.time_step_s"), msg.str());
  }
  checkLevels(spec, spec.factors.object, spec.objects, "object", problems);
  checkLevels(spec, spec.factors.preshape, spec.preshapes, "preshape", problems);
  checkLevels(spec, spec.factors.method, spec.methods, "method", problems);
  out.perception = spec.perception;
  if (out.perception.empty()) {
    PerceptionErrorSpec exact;
    exact.name = "exact";
    out.perception.push_back(exact);
  }
  checkLevels(spec, spec.factors.perception, out.perception, "perception", problems);

  // Assets.
  std::string assets = spec.asset_directory;
  if (assets.empty()) {
    assets = defaultAssetDirectory();
  } else if (fs::path(assets).is_relative() && !spec.source_file.empty()) {
    assets = (fs::path(spec.source_file).parent_path() / assets).lexically_normal().string();
  }
  if (assets.empty() || !fs::is_directory(assets)) {
    problems.add(at("study.assets"), "asset directory '" + assets + "' does not exist");
    problems.throwIfAny();
  }
  out.asset_directory = assets;
  // Asset paths resolve in the asset directory first, then in the descriptor's folder (a user's
  // objects, or robot, beside their study).
  std::vector<std::string> asset_roots{assets};
  if (!spec.source_file.empty()) asset_roots.push_back(fs::path(spec.source_file).parent_path().lexically_normal().string());
  if (asset_roots.size() > 1 && asset_roots.back().empty()) asset_roots.back() = ".";
  UrdfLoadOptions options;
  try {
    // package:// URIs: the given package directories, then packages in the asset roots.
    std::vector<std::string> package_dirs = spec.package_path;
    package_dirs.insert(package_dirs.end(), asset_roots.begin(), asset_roots.end());
    options = defaultLoadOptions(assets, package_dirs);
    if (!spec.scene.materials.empty()) {
      std::string why;
      const std::string path = resolveAsset(asset_roots, spec.scene.materials, why);
      if (path.empty()) problems.add(at("scene.materials"), why);
      else options.materials = MaterialTable::load(path);
    }
  } catch (const InputError& e) {
    addAll(problems, e);
  }
  options.collision_margin_m = spec.physics.collision_margin_m;
  options.max_hull_vertices = static_cast<std::size_t>(spec.physics.max_hull_vertices);
  out.materials = options.materials;
  auto loadAsset = [&](const std::string& relative, const SourceLocation& where) -> std::shared_ptr<const RobotModel> {
    std::string why;
    const std::string path = resolveAsset(asset_roots, relative, why);
    if (path.empty()) {
      problems.add(where, why);
      return nullptr;
    }
    try {
      return loadUrdfFile(path, options);
    } catch (const InputError& e) {
      addAll(problems, e);
      problems.add(where, "asset '" + relative + "' could not be loaded (see above)");
    }
    return nullptr;
  };
  out.robot = loadAsset(spec.scene.robot, at("scene.robot"));
  out.table = loadAsset(spec.scene.table, at("scene.table"));
  // A table from elsewhere declares no support surface: its top, computed from its geometry.
  if (out.table && out.table->support_surfaces.empty()) {
    std::array<double, 2> extent{};
    if (const std::optional<SupportSurface> top = topSupportSurface(*out.table, &extent)) {
      auto with_top = std::make_shared<RobotModel>(*out.table);
      with_top->support_surfaces.push_back(*top);
      out.table = with_top;
      auto mm = [](double v) { return std::round(v * 1e3) / 1e3 + 0.0; };  // to the millimetre, no "-0"
      std::ostringstream note;
      note << "scene.table: '" << spec.scene.table << "' declares no <grasplab><support_surface>; its top computed from its collision geometry: "
           << "at z = " << mm(top->point.z()) << " m, spanning " << mm(extent[0]) << " x " << mm(extent[1]) << " m along x and y, centred at ("
           << mm(top->point.x()) << ", " << mm(top->point.y()) << ") m, in its root link's frame (the placements' table frame)";
      out.notes.push_back(note.str());
    }
  }
  if (out.table && (spec.scene.support_surface < 0 || spec.scene.support_surface >= static_cast<int>(out.table->support_surfaces.size())))
    problems.add(at("scene.support_surface"),
                 out.table->support_surfaces.empty()
                     ? "the table '" + spec.scene.table + "' declares no <grasplab><support_surface> and has no collision geometry to stand objects on"
                     : "the table '" + spec.scene.table + "' declares " + std::to_string(out.table->support_surfaces.size()) +
                           " support surface(s); index " + std::to_string(spec.scene.support_surface) + " does not exist");

  std::set<std::string> object_names;
  for (const ObjectSpec& o : spec.objects) {
    const SourceLocation where = specLocation(spec, o.where, "objects." + o.name);
    if (!object_names.insert(o.name).second) problems.add(where, "object '" + o.name + "' is defined twice");
    // Its declared inertia checked against its collision geometry, or replaced by the geometry's
    // (mass_properties.hpp).
    std::shared_ptr<const RobotModel> loaded = loadAsset(o.asset, where);
    if (const std::optional<Diagnostic> not_free = loaded ? freeBodyProblem(*loaded) : std::nullopt) {
      // Checked here, before any trial, not when the first trial's world is built.
      problems.add(not_free->where, not_free->message);
      problems.add(where, "asset '" + o.asset + "' cannot be a free object (see above)");
      loaded = nullptr;
    }
    if (loaded && o.inertia_from_geometry) {
      loaded = withInertiaFromGeometry(loaded);
      const Inertial whole = loaded->compositeInertial();
      const btVector3 com = whole.principal_frame.getOrigin(), moments = whole.principal_moments;
      std::ostringstream note;
      note << "objects." << o.name << ": inertia from the collision geometry of '" << o.asset << "' at uniform density: "
           << std::setprecision(4) << whole.mass_kg << " kg, centre of mass (" << com.x() << ", " << com.y() << ", " << com.z()
           << ") m, principal moments (" << moments.x() << ", " << moments.y() << ", " << moments.z() << ") kg m^2";
      out.notes.push_back(note.str());
    } else if (loaded) {
      for (const std::string& concern : checkInertia(*loaded))
        out.notes.push_back("objects." + o.name + ": '" + o.asset + "' " + concern + "; inertia = \"from_geometry\" takes the geometry's");
    }
    // No declared natural pose: it rests as its collision geometry does (resting_poses.hpp).
    std::vector<RestingPose> computed;
    auto model = withRestingPoses(loaded, &computed);
    if (!computed.empty()) {
      std::ostringstream note;
      note << "objects." << o.name << ": '" << o.asset << "' declares no <grasplab><natural_pose>; resting poses computed from its collision geometry:";
      for (const RestingPose& r : computed) note << ' ' << r.pose.name << " (" << std::fixed << std::setprecision(1) << 100.0 * r.probability << "%)";
      out.notes.push_back(note.str());
    }
    out.objects.push_back(model);
    out.natural_pose_chances.emplace_back();
    if (!model) continue;
    if (o.trials < 0 || o.trials > 1000000) problems.add(where, "trials must be in [1, 1000000]");
    const std::string restless = "'" + o.asset + "' declares no <grasplab><natural_pose> and has no collision geometry to rest on";
    if (o.natural_poses_by_chance) {
      if (computed.empty())
        problems.add(where, model->natural_poses.empty() ? restless
                                                         : "natural_poses = \"by_chance\" needs poses computed from the collision geometry, but '" +
                                                               o.asset + "' declares its own (list their indices)");
      double total = 0.0;
      for (const RestingPose& r : computed) total += r.probability;
      for (const RestingPose& r : computed) out.natural_pose_chances.back().push_back(r.probability / total);
    } else if (o.natural_poses.empty()) {
      problems.add(where, "natural_poses must list at least one pose");
    } else if (model->natural_poses.empty()) {
      problems.add(where, restless);
    } else {
      for (int p : o.natural_poses)
        if (p < 0 || p >= static_cast<int>(model->natural_poses.size()))
          problems.add(where, "natural pose " + std::to_string(p) + " does not exist: '" + o.asset + "' " +
                                  (computed.empty() ? "declares " : "has ") + std::to_string(model->natural_poses.size()) +
                                  (computed.empty() ? " (<grasplab><natural_pose>)" : " (resting poses computed from its collision geometry)"));
    }
  }

  // Plugins and their parameters.
  std::vector<std::string> plugin_names;
  for (const auto& lib : plugins.plugins()) plugin_names.push_back(lib->description().name);
  for (const MethodSpec& m : spec.methods) {
    std::vector<CompiledStudy::Step> steps;
    if (m.steps.empty()) problems.add(specLocation(spec, m.where, "methods." + m.name), "a method needs at least one step");
    for (std::size_t k = 0; k < m.steps.size(); ++k) {
      const StepSpec& s = m.steps[k];
      const SourceLocation where = specLocation(spec, s.where, "methods." + m.name + ".steps[" + std::to_string(k + 1) + "]");
      CompiledStudy::Step step;
      step.spec = s;
      step.plugin = plugins.find(s.plugin);
      if (!step.plugin) {
        const std::string near = closestMatch(s.plugin, plugin_names);
        problems.add(where, "no plugin named '" + s.plugin + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                                "; `grasplab plugins` lists them");
        continue;
      }
      std::vector<std::string> param_problems;
      step.parameter_values = resolveParameters(step.plugin->description(), s.parameters, param_problems);
      for (const std::string& p : param_problems) problems.add(where, p);
      if (s.time_budget_s <= 0.0 || !std::isfinite(s.time_budget_s)) problems.add(where, "time_budget_s must be > 0");
      steps.push_back(std::move(step));
    }
    out.methods.push_back(std::move(steps));
  }
  bool needs_planner = false;
  for (const auto& method : out.methods)
    for (const CompiledStudy::Step& step : method)
      needs_planner = needs_planner || (step.plugin->description().sensor_channels & GRASPLAB_SENSE_GRASP_PLANNER) != 0;
  // Built for every study (a few hundred microseconds per object): the launch clearance uses its
  // hand and object geometry. A robot it cannot model is an error only when a plugin needs the planner.
  if (out.robot && std::all_of(out.objects.begin(), out.objects.end(), [](const auto& o) { return o != nullptr; }))
    for (std::size_t k = 0; k < out.objects.size(); ++k) {
      try {
        out.planners.push_back(std::make_shared<const GeometricGraspPlanner>(*out.robot, *out.objects[k], spec.scene.rig));
      } catch (const std::invalid_argument& e) {
        out.planners.clear();
        if (needs_planner) problems.add(at("scene.robot"), std::string("the grasp planner cannot use the robot: ") + e.what());
        break;
      }
    }
  // Checked in one world built here, once every model is loaded.
  if (out.robot && out.table && problems.empty()) checkSceneLayout(spec, out, problems, out.notes);
  problems.throwIfAny();
  return out;
}

void validateExperiment(const ExperimentSpec& spec, const PluginRegistry& plugins, DiagnosticList& problems) {
  try {
    (void)compileStudy(spec, plugins);
  } catch (const InputError& e) {
    addAll(problems, e);
  }
}

std::vector<Condition> expandConditions(const CompiledStudy& study) {
  const ExperimentSpec& spec = study.spec;
  auto levels = [](const std::vector<std::string>& given, const std::vector<std::string>& all) { return given.empty() ? all : given; };
  const auto objects = levels(spec.factors.object, namesOf(spec.objects));
  const auto preshapes = levels(spec.factors.preshape, namesOf(spec.preshapes));
  const auto perceptions = levels(spec.factors.perception, namesOf(study.perception));
  const auto methods = levels(spec.factors.method, namesOf(spec.methods));
  std::vector<Condition> out;
  for (const auto& o : objects)
    for (const auto& p : preshapes)
      for (const auto& e : perceptions)
        for (const auto& m : methods) {
          Condition c;
          c.index = static_cast<int>(out.size());
          c.object = indexOf(spec.objects, o);
          c.preshape = indexOf(spec.preshapes, p);
          c.perception = indexOf(study.perception, e);
          c.method = indexOf(spec.methods, m);
          c.factors = {{"object", o}, {"preshape", p}, {"perception", e}, {"method", m}};
          c.id = "object=" + o + ",preshape=" + p + ",perception=" + e + ",method=" + m;
          const int object_trials = spec.objects[static_cast<std::size_t>(c.object)].trials;
          c.trials = object_trials > 0 ? object_trials : spec.trials_per_condition;
          out.push_back(std::move(c));
        }
  return out;
}

namespace {
// Every contact point of `world` after its last step, named and in each link's frame, for a trace
// row (TraceRow::contacts): gathered on the first call after reset(), so that only a sink that
// writes contacts pays, and kept in one vector reused row after row. A row holds it by
// std::ref, which std::function stores without allocating.
class TraceContactsOnDemand {
 public:
  explicit TraceContactsOnDemand(const World& world) : world_(world) {}
  void reset() { gathered_ = false; }
  const std::vector<TraceContact>& operator()() {
    if (!gathered_) gather();
    return points_;
  }

 private:
  void gather() {
    points_.clear();
    for (const ContactPoint& p : world_.contacts()) {
      const Body& a = world_.body(p.body_a);
      const Body& b = world_.body(p.body_b);
      TraceContact tc;
      tc.body_a = a.name(), tc.body_b = b.name();
      tc.link_a = a.model().links[static_cast<std::size_t>(p.link_a)].name;
      tc.link_b = b.model().links[static_cast<std::size_t>(p.link_b)].name;
      const btVector3 on_a = p.position_on_b + p.normal_on_b * p.distance_m;
      const btVector3 a_local = a.linkPose(p.link_a).invXform(on_a), b_local = b.linkPose(p.link_b).invXform(p.position_on_b);
      for (int i = 0; i < 3; ++i) {
        tc.position_world[i] = p.position_on_b[i], tc.normal_on_b[i] = p.normal_on_b[i];
        tc.point_on_a_in_link[i] = a_local[i], tc.point_on_b_in_link[i] = b_local[i];
      }
      tc.distance_m = p.distance_m;
      tc.normal_force_n = p.normal_force_n;
      points_.push_back(tc);
    }
    gathered_ = true;
  }
  const World& world_;
  std::vector<TraceContact> points_;
  bool gathered_ = false;
};
}  // namespace

std::uint64_t trialSeed(const CompiledStudy& study, const Condition& condition, int trial_index) {
  std::uint64_t s = study.spec.seed;
  for (const auto& [factor, level] : condition.factors)
    if (factor != "method") s = deriveSeed(s, factor + "=" + level);
  return deriveSeed(s, static_cast<std::uint64_t>(trial_index));
}

namespace {

TrialRecord runTrialOrThrow(const CompiledStudy& study, const Condition& condition, int trial_index, const TraceSink& trace) {
  const auto wall_start = std::chrono::steady_clock::now();
  const ExperimentSpec& spec = study.spec;
  const ObjectSpec& object_spec = spec.objects[static_cast<std::size_t>(condition.object)];
  const RobotModel& object_model = *study.objects[static_cast<std::size_t>(condition.object)];
  const PreshapeSpec& preshape = spec.preshapes[static_cast<std::size_t>(condition.preshape)];
  const PerceptionErrorSpec& error = study.perception[static_cast<std::size_t>(condition.perception)];
  const auto& steps = study.methods[static_cast<std::size_t>(condition.method)];

  TrialRecord rec;
  rec.condition_id = condition.id;
  rec.trial_index = trial_index;
  rec.seed = trialSeed(study, condition, trial_index);
  RandomStream placement_rng(deriveSeed(rec.seed, "placement"));
  RandomStream perception_rng(deriveSeed(rec.seed, "perception"));
  RandomStream launch_rng(deriveSeed(rec.seed, "launch"));
  const World* world_for_record = nullptr;  // set once the world exists
  double sim_start = 0.0;
  auto finish = [&](const std::string& outcome, const std::string& reason) {
    if (world_for_record) {
      rec.sim_time_s = world_for_record->time() - sim_start;
      rec.final_state_hash = world_for_record->stateHash();
      rec.physics_wall_time_s = world_for_record->physicsWallSeconds();
      rec.physics_steps = world_for_record->stepCount();
    }
    rec.outcome = outcome;
    rec.reason = reason;
    rec.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };

  // --- The world.
  World world(spec.physics, study.materials);
  world_for_record = &world;
  Body& table = world.addBody(study.table, tablePose(spec.scene), BodyOptions{"table", true, false});
  const btTransform surface = supportSurfaceFrame(table, spec.scene.support_surface);
  const btVector3 normal = surface.getBasis().getColumn(2);
  Body& robot = world.addBody(study.robot, btTransform::getIdentity(), BodyOptions{"robot", true, true});
  const std::vector<double>& start = armStartJoints(spec);

  // --- The object, placed from the trial's placement stream.
  const PlacementSpec& region = object_spec.placement;
  const double px = region.center_m[0] + placement_rng.uniform(-region.half_size_m[0], region.half_size_m[0]);
  const double py = region.center_m[1] + placement_rng.uniform(-region.half_size_m[1], region.half_size_m[1]);
  const double pyaw = placement_rng.uniform(region.yaw_rad[0], region.yaw_rad[1]);
  const std::vector<double> uniform;
  const std::vector<double>& chances = static_cast<std::size_t>(condition.object) < study.natural_pose_chances.size()
                                           ? study.natural_pose_chances[static_cast<std::size_t>(condition.object)]
                                           : uniform;
  const int pose_index = chooseNaturalPose(object_spec.natural_poses, chances, placement_rng.uniform());
  btTransform on_table = surface * btTransform(btQuaternion(btVector3(0, 0, 1), pyaw), btVector3(px, py, 0.0));
  Body& object = world.addBody(study.objects[static_cast<std::size_t>(condition.object)], restingPose(object_model, pose_index, on_table),
                               BodyOptions{object_spec.name, false, true});
  rec.samples = {{"place_x_m", px}, {"place_y_m", py}, {"place_yaw_rad", pyaw}, {"natural_pose", pose_index}};

  // --- Perception and calibration errors.
  const std::array<double, 2> dp = sample2D(perception_rng, error.object_position);
  const double dyaw = sample1D(perception_rng, error.object_yaw);
  const double dtilt = sample1D(perception_rng, error.object_tilt);
  const double tilt_axis_angle = perception_rng.uniform(0.0, 2.0 * M_PI);
  const double dheight = sample1D(perception_rng, error.table_height);
  SessionParams params;
  params.fingers = spec.hand;
  params.seed = deriveSeed(rec.seed, "sensors");
  params.grant_ground_truth = spec.grant_ground_truth;
  // The arm starts in its launch-search configuration before any controller or sensor exists.
  const std::vector<int> arm_links = makeRig(world, robot, spec.scene.rig).arm_links;
  if (start.size() != arm_links.size()) {
    finish("plan_failed", "launch.arm_start_rad has " + std::to_string(start.size()) + " values; the arm has " +
                              std::to_string(arm_links.size()) + " joints");
    rec.failed_step = "launch";
    return rec;
  }
  resetArm(robot, arm_links, start);
  // A placement that puts the object into the robot (a long object whose end reaches the arm's
  // base) cannot be simulated honestly: the solver would throw the two apart. Deeper than the
  // collision margin counts.
  for (const ContactPoint& c : world.penetrations(object.index(), world.settings().collision_margin_m)) {
    if (c.body_b != robot.index()) continue;
    finish("plan_failed", "placement: the object would lie " + oneDecimal(-c.distance_m * 1e3) + " mm inside the robot's '" +
                              robot.model().links[static_cast<std::size_t>(c.link_b)].name + "'");
    rec.failed_step = "placement";
    return rec;
  }
  const std::size_t arm_joints = arm_links.size();
  std::vector<double> bias;
  for (std::size_t j = 0; j < arm_joints; ++j) bias.push_back(sample1D(perception_rng, error.encoder_bias));
  params.arm_encoder_bias_rad = bias;
  rec.samples.insert(rec.samples.end(), {{"error_x_m", dp[0]}, {"error_y_m", dp[1]}, {"error_yaw_rad", dyaw},
                                         {"error_tilt_rad", dtilt}, {"error_table_height_m", dheight}});

  RobotSession session(world, robot, params, spec.scene.rig);
  session.setObject(&object);
  const btTransform true_object = object.rootPose();
  const btVector3 sx = surface.getBasis().getColumn(0), sy = surface.getBasis().getColumn(1);
  const btVector3 tilt_axis = sx * std::cos(tilt_axis_angle) + sy * std::sin(tilt_axis_angle);
  const btQuaternion error_rotation = btQuaternion(normal, dyaw) * btQuaternion(tilt_axis, dtilt);
  // Turned about the centre of mass (or the link origin, PerceptionErrorSpec::TurnAbout), then
  // moved. Written as the origin's displacement by the turn, which is exactly zero for no turn
  // (or a turn about the origin), so those perceived poses are the true pose moved, bit for bit.
  const btVector3 pivot_to_origin = error.turn_about == PerceptionErrorSpec::TurnAbout::link_origin
                                        ? btVector3(0, 0, 0)
                                        : true_object.getBasis() * -object_model.compositeInertial().principal_frame.getOrigin();
  const btVector3 turned_by = btMatrix3x3(error_rotation) * pivot_to_origin - pivot_to_origin;
  btTransform perceived_object(error_rotation * true_object.getRotation(),
                               true_object.getOrigin() + turned_by + sx * dp[0] + sy * dp[1]);
  Perception perception;
  perception.object_pose = perceived_object;
  perception.surface_point = surface.getOrigin() + normal * dheight;
  perception.surface_normal = normal;
  session.setPerception(perception);
  // Where the launch will centre the grasp against where it should, in the object's grasp frame
  // (ground truth, for the record: which way an error hurts; no primitive sees it).
  const btTransform site_in_link = graspSiteInLink(object_model);
  const GraspFrameError missed_by = graspFrameError(true_object * site_in_link, perceived_object * site_in_link, normal);
  rec.samples.insert(rec.samples.end(), {{"grasp_error_along_m", missed_by.along_m},
                                         {"grasp_error_across_m", missed_by.across_m},
                                         {"grasp_error_yaw_rad", missed_by.yaw_rad}});
  if (static_cast<std::size_t>(condition.object) < study.planners.size()) {
    // The planner sees the perceived scene only.
    std::shared_ptr<const GeometricGraspPlanner> planner = study.planners[static_cast<std::size_t>(condition.object)];
    session.setGraspPlanner([planner, perception](const GraspPlannerParams& p) {
      return planner->plan(perception.object_pose, perception.surface_point, perception.surface_normal, p);
    });
  }
  session.setPreshape(HandPreshape{preshape.spread_rad, preshape.inner_rad});

  // --- Launch: above the perceived grasp frame, fingertip plane parallel to the perceived table.
  const double launch_tilt = launch_rng.uniform(spec.launch.tilt_rad[0], spec.launch.tilt_rad[1]);
  const double launch_axis_angle = launch_rng.uniform(0.0, 2.0 * M_PI);
  double launch_rise = 0.0;
  const btTransform palm = trialLaunchPalm(study, static_cast<std::size_t>(condition.object), preshape, fingertipsInPalm(session.rig()),
                                           perception, surface, launch_tilt, launch_axis_angle, &launch_rise);
  rec.samples.insert(rec.samples.end(),
                     {{"launch_tilt_rad", launch_tilt}, {"launch_tilt_axis_rad", launch_axis_angle}, {"launch_rise_m", launch_rise}});
  std::string why;
  if (!session.placePalm(palm, &why)) {
    finish("plan_failed", "launch pose: " + why);
    rec.failed_step = "launch";
    return rec;
  }

  // --- Settle at the launch pose, then run the steps.
  grasplab_command hold{};
  hold.struct_size = sizeof hold;
  hold.flags = GRASPLAB_COMMAND_HAND_TWIST;
  hold.twist_frame = 1;
  auto holdStill = [&](double seconds, const std::function<void()>& after_each_cycle = {}) {
    const int cycles = static_cast<int>(std::lround(seconds / params.control_period_s));
    for (int i = 0; i < cycles; ++i) {
      session.actuate(hold);
      session.advance();
      if (session.simulationFailed()) return false;
      if (after_each_cycle) after_each_cycle();
    }
    return true;
  };
  if (!holdStill(spec.launch.settle_s)) {
    finish("sim_error", "the simulation blew up while settling at the launch pose");
    return rec;
  }
  (void)session.sense(0.0);
  const btVector3 wrist_at_launch = session.lastWrench().force;
  // Positions are judged at the object's centre of mass (all its links', for an articulated one),
  // not its frame origin, which can lie at one end and swing far when the object turns in the grasp.
  auto comOf = [&] { return object.centreOfMass(); };
  const btVector3 object_start = comOf();
  const btVector3 long_axis = longAxisInLink(object_model);
  const double elevation_start = elevation(object.rootPose().getBasis() * long_axis, normal);
  sim_start = world.time();
  double trace_t0 = sim_start;

  auto overloads = [&] {
    int total = 0;
    for (int e : session.strainGauges().overloadEvents()) total += e;
    return total;
  };
  auto riseOf = [&] { return (comOf() - object_start).dot(normal); };
  // The object's orientation in the palm frame, to tell how far it turns in the grip.
  auto objectInPalm = [&] { return session.truePalmPose().getRotation().inverse() * object.rootPose().getRotation(); };

  for (const CompiledStudy::Step& step : steps) {
    PrimitiveInstance instance(step.plugin, step.parameter_values);
    const std::string& name = step.plugin->description().name;
    const btVector3 palm_before = session.truePalmPose().getOrigin();
    const btVector3 object_before = comOf();
    const btQuaternion object_in_palm_before = objectInPalm();
    double max_rise = riseOf();
    // The scene has no floor: an object pushed off the table's edge would fall until the blow-up
    // check calls it a sim_error. The judge ends the primitive once it is below the table instead.
    auto fellOffTheTable = [&] { return riseOf() < -kFallenOffTheTableM; };
    const auto step_wall_start = std::chrono::steady_clock::now();
    const SolverWork solver_work_start = world.solverWork();
    SolverWork solver_work_at_row = solver_work_start;  // for the trace: the solver's work since its last row
    std::int64_t steps_at_row = world.stepCount();
    TraceContactsOnDemand trace_contacts(world);
    const PrimitiveOutcome o = runPrimitive(session, instance, step.spec.time_budget_s, [&](const grasplab_sensor_frame& f, const PrimitiveStep& s) {
      const GroundTruthContacts c = measureContactForces(world.bullet(), session.rig(), &object.multibody());
      rec.peak_fingertip_force_n = std::max(rec.peak_fingertip_force_n, c.peak_finger_force_n);
      rec.peak_outer_link_force_n = std::max(rec.peak_outer_link_force_n, c.peak_outer_link_force_n);
      rec.peak_wrist_force_n = std::max(rec.peak_wrist_force_n, (session.lastWrench().force - wrist_at_launch).length());
      max_rise = std::max(max_rise, riseOf());
      if (!trace) return;
      // A hand with fewer than three fingers leaves the rest of a row's three columns at 0.
      auto fingerValue = [](const std::vector<double>& per_finger, int i) {
        return i < static_cast<int>(per_finger.size()) ? per_finger[static_cast<std::size_t>(i)] : 0.0;
      };
      TraceRow row;
      row.t = world.time() - trace_t0;
      row.primitive = name.c_str();
      row.palm_force = c.palm_normal_force_n;
      for (int i = 0; i < 3; ++i) {
        row.wrist_force[i] = f.wrist_force_n[i];
        row.strain[i] = f.strain_counts[i];
        row.finger_force[i] = fingerValue(c.finger_normal_force_n, i);
        row.finger_object_force[i] = fingerValue(c.finger_object_force_n, i);
        row.finger_outer_force[i] = fingerValue(c.finger_outer_force_n, i);
        row.contact[i] = row.finger_force[i] > kTouchingForceN;
        if (s.command.flags & GRASPLAB_COMMAND_HAND_TWIST) {
          row.hand_v[i] = s.command.twist_linear_mps[i];
          row.hand_w[i] = s.command.twist_angular_radps[i];
        }
        row.finger_q[i] = f.finger_inner_rad[i];
        row.finger_target[i] = session.fingers().target(i);
        row.finger_motor[i] = f.finger_motor_rad[i];
        row.finger_reached[i] = f.finger_reached[i];
        row.finger_stuck[i] = f.finger_stuck[i];
        row.finger_broken_away[i] = f.finger_broken_away[i];
      }
      const btTransform palm = session.truePalmPose();
      row.palm_height = (palm.getOrigin() - surface.getOrigin()).dot(normal);
      for (int i = 0; i < 3; ++i) row.palm_position[i] = palm.getOrigin()[i];
      const btQuaternion palm_q = palm.getRotation();
      row.palm_q[0] = palm_q.x(), row.palm_q[1] = palm_q.y(), row.palm_q[2] = palm_q.z(), row.palm_q[3] = palm_q.w();
      row.palm_tilt_deg = std::acos(std::clamp(-palm.getBasis().getColumn(2).dot(normal), btScalar(-1), btScalar(1))) * 180.0 / M_PI;
      const btVector3 com = comOf();
      row.object_x = com.x(), row.object_y = com.y(), row.object_z = com.z();
      const btQuaternion q = object.rootPose().getRotation();
      row.object_q[0] = q.x(), row.object_q[1] = q.y(), row.object_q[2] = q.z(), row.object_q[3] = q.w();
      row.object_elevation_deg = elevation(object.rootPose().getBasis() * long_axis, normal) * 180.0 / M_PI;
      const SolverWork work_now = world.solverWork();
      const std::int64_t steps_now = world.stepCount();
      if (steps_now > steps_at_row) {
        const SolverWork since_row = work_now - solver_work_at_row;
        const double steps_since_row = static_cast<double>(steps_now - steps_at_row);
        row.solver_iterations = static_cast<double>(since_row.iterations) / steps_since_row;
        row.solver_rows = static_cast<double>(since_row.rows()) / steps_since_row;
      }
      solver_work_at_row = work_now;
      steps_at_row = steps_now;
      trace_contacts.reset();
      row.contacts = std::ref(trace_contacts);
      trace(row);
    }, fellOffTheTable);
    rec.durations_s.emplace_back(name, o.duration_s);
    rec.step_costs.push_back({name, std::chrono::duration<double>(std::chrono::steady_clock::now() - step_wall_start).count(),
                              world.solverWork() - solver_work_start});
    for (const auto& [k, v] : o.metrics) rec.metrics.emplace_back(name + "." + k, v);
    rec.state_hashes.emplace_back(world.time(), world.stateHash());
    if (step.spec.role == "landing") {
      std::string order;
      for (const auto& [k, v] : o.metrics)
        if (k.rfind("touch_order_", 0) == 0 && v > 0) order += (order.empty() ? "" : ",") + std::to_string(static_cast<int>(v));
      rec.touch_order = order;
    }
    if (o.outcome == "stopped") {
      rec.failed_step = name;
      rec.object_rise_m = riseOf();
      finish(max_rise < kLeftTheTableM ? "missed" : "dropped", name + ": the object fell off the table");
      return rec;
    }
    if (o.outcome != "succeeded") {
      std::string reason;
      const std::string cls = failureClass(o, reason);
      rec.failed_step = name;
      rec.object_rise_m = riseOf();
      finish(cls, name + ": " + reason);
      return rec;
    }
    if (spec.success.finger_overload_fails && overloads() > 0) {
      rec.failed_step = name;
      finish("finger_overload", name + ": a finger's strain gauge saturated (overload)");
      return rec;
    }
    if (step.spec.role == "lift") {
      // Held clear of the table: an object that still rests on it at one end while its centre of
      // mass rose (a long object pivoting about its far end, dragged through the carry) was not lifted.
      double table_force_while_held_n = 0.0;
      const bool held = holdStill(spec.success.hold_s, [&] {
        table_force_while_held_n = std::max(table_force_while_held_n, contactForceBetween(world.bullet(), object.multibody(), table.multibody()));
      });
      if (!held) {
        finish("sim_error", "the simulation blew up while holding after the lift");
        return rec;
      }
      rec.object_rise_m = riseOf();
      rec.in_hand_rotation_rad = rotationAngle(object_in_palm_before.inverse() * objectInPalm());
      const btVector3 palm_moved = session.truePalmPose().getOrigin() - palm_before;
      const btVector3 object_moved = comOf() - object_before;
      btVector3 lag = object_moved - palm_moved;
      lag -= normal * lag.dot(normal);
      rec.transport_error_m = lag.length();
      if (rec.object_rise_m < spec.success.lift_height_m) {
        rec.failed_step = name;
        const bool never_left = max_rise < kLeftTheTableM;
        finish(never_left ? "missed" : "dropped",
               never_left ? "the object never left the table (rose " + oneDecimal(max_rise * 1e3) + " mm)"
                          : "the object rose " + oneDecimal(max_rise * 1e3) + " mm, then fell to " + oneDecimal(rec.object_rise_m * 1e3) + " mm");
        return rec;
      }
      if (table_force_while_held_n > kTouchingForceN) {
        rec.failed_step = name;
        finish("missed", "the object was not lifted clear of the table: its centre of mass rose " + oneDecimal(rec.object_rise_m * 1e3) +
                             " mm but it still rested on the table (up to " + oneDecimal(table_force_while_held_n) + " N) while held");
        return rec;
      }
      if (rec.transport_error_m > spec.success.transport_tolerance_m) {
        rec.failed_step = name;
        finish("dropped", "the object slid " + oneDecimal(rec.transport_error_m * 1e3) + " mm in the hand during the carry");
        return rec;
      }
    }
    if (step.spec.role == "release") {
      const btVector3 carried = object_before;
      if (!holdStill(0.5)) {
        finish("sim_error", "the simulation blew up after the release");
        return rec;
      }
      const btVector3 placed = comOf();
      btVector3 moved = placed - carried;
      moved -= normal * moved.dot(normal);
      rec.placement_error_m = moved.length();
      rec.placement_tilt_rad = std::fabs(elevation(object.rootPose().getBasis() * long_axis, normal) - elevation_start);
      const bool resting = std::fabs(riseOf()) < 0.01;
      std::string problem;
      if (!resting)
        problem = fellOffTheTable() ? "the object fell off the table"
                                   : "the object is not resting on the table (" + oneDecimal(riseOf() * 1e3) + " mm above its start)";
      else if (rec.placement_error_m > spec.success.release_tolerance_m)
        problem = "placed " + oneDecimal(rec.placement_error_m * 1e3) + " mm from where it was carried";
      else if (rec.placement_tilt_rad > spec.success.release_tilt_tolerance_rad)
        problem = "its long axis turned " + oneDecimal(rec.placement_tilt_rad * 180.0 / M_PI) + " deg out of the pose it was in";
      if (!problem.empty()) {
        rec.failed_step = name;
        finish("release_failed", problem);
        return rec;
      }
    }
  }
  finish("success", "");
  return rec;
}

}  // namespace

TrialRecord runTrial(const CompiledStudy& study, const Condition& condition, int trial_index, const TraceSink& trace) {
  try {
    return runTrialOrThrow(study, condition, trial_index, trace);
  } catch (const std::exception& e) {
    TrialRecord rec;
    rec.condition_id = condition.id;
    rec.trial_index = trial_index;
    rec.seed = trialSeed(study, condition, trial_index);
    const bool plugin = dynamic_cast<const PluginError*>(&e) != nullptr;
    rec.outcome = plugin ? "plugin_error" : "sim_error";
    rec.reason = plugin ? e.what() : std::string("the trial could not be simulated: ") + e.what();
    return rec;
  }
}

}  // namespace grasplab

// A GraspLab world: one btMultiBodyDynamicsWorld holding instances (bodies) of compiled models.
// A world belongs to one trial and one thread; it owns every Bullet object it creates and
// touches no process-wide state, so worlds run in parallel and rebuild identically.
//
// Frames: "world" is the inertial frame, z up. Poses are of URDF link frames unless a name says
// otherwise. Units SI.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <LinearMath/btAlignedObjectArray.h>
#include <LinearMath/btQuaternion.h>

#include "grasplab/materials.hpp"
#include "grasplab/model.hpp"
#include "grasplab/physics_settings.hpp"
#include "grasplab/solver_work.hpp"

class btMultiBody;
class btMultiBodyConstraint;
class btMultiBodyDynamicsWorld;

namespace grasplab {

struct BodyOptions {
  std::string name;             // unique in the world; defaults to the model's name
  bool fixed_base = false;      // robots and tables: true; free objects: false
  bool self_collision = true;   // links of this body collide with each other (parent-child pairs
                                // and the model's disabled pairs excepted)
};

// A contact point between two bodies, after the last step. Ground truth: for evaluation and
// tests, never for primitives.
struct ContactPoint {
  int body_a = -1, link_a = -1;  // body index in the world, model link index
  int body_b = -1, link_b = -1;
  btVector3 position_on_b{0, 0, 0};  // m, world
  btVector3 normal_on_b{0, 0, 0};    // unit, world, from b toward a
  double distance_m = 0.0;           // m; negative when penetrating
  double normal_force_n = 0.0;       // N, from the last step's normal impulse
};

class World;

// One instance of a RobotModel in a world.
class Body {
 public:
  const RobotModel& model() const { return *model_; }
  const std::string& name() const { return name_; }
  int index() const { return index_; }
  btMultiBody& multibody() { return *multibody_; }
  const btMultiBody& multibody() const { return *multibody_; }
  bool fixedBase() const { return fixed_base_; }

  // Bullet link index of a model link (-1 for the root, which is Bullet's base).
  static int bulletLink(int model_link) { return model_link - 1; }
  // Pose of a link's URDF frame, or of a folded frame, in the world; throws std::out_of_range
  // for an unknown name.
  btTransform linkPose(int model_link) const;
  btTransform framePose(const std::string& link_or_frame) const;
  btTransform rootPose() const { return linkPose(0); }
  // The whole body's centre of mass (m, world): the mass-weighted mean of its links' (the root's
  // own, exactly, for a body of one link).
  btVector3 centreOfMass() const;
  btVector3 rootLinearVelocity() const;   // m/s, world, of the root's COM
  btVector3 rootAngularVelocity() const;  // rad/s, world

  double jointPosition(int model_joint) const;  // rad or m
  double jointVelocity(int model_joint) const;  // rad/s or m/s
  // Sets a joint's position (and its mimic followers') with zero velocity. For building the
  // initial state of a scene only: calling it during a trial would teleport the robot.
  void resetJointPosition(int model_joint, double q);
  void resetJointPosition(const std::string& joint, double q);

  // Makes cached link transforms and collider poses match joint positions written directly to
  // the btMultiBody (set-up code that bypasses resetJointPosition).
  void syncKinematics() { updateColliders(); }

  // The constraint that realises a joint's <mimic> coupling (nullptr when it has none). A
  // controller may switch it off (setMaxAppliedImpulse(0)) and on, as the BH8-280's TorqueSwitch
  // decouples a finger's outer link.
  btMultiBodyConstraint* mimicConstraint(int model_joint) const;

 private:
  friend class World;
  Body() = default;
  // Bullet caches link transforms only when asked; poses are refreshed lazily, at most once per
  // world step, so the step loop pays nothing for bodies nobody queries.
  void ensureKinematics() const;
  void updateColliders();
  std::shared_ptr<const RobotModel> model_;
  const std::int64_t* world_steps_ = nullptr;   // the owning world's step counter
  mutable std::int64_t kinematics_at_step_ = -1;  // step at which the cached transforms were made
  std::string name_;
  int index_ = -1;
  bool fixed_base_ = false;
  btMultiBody* multibody_ = nullptr;
  std::vector<std::pair<int, int>> disabled_pairs_;  // Bullet link indices, sorted, first < second
  std::vector<btMultiBodyConstraint*> mimic_constraints_;  // per model joint, owned by the world
  mutable btAlignedObjectArray<btQuaternion> scratch_q_;  // forward-kinematics work space
  mutable btAlignedObjectArray<btVector3> scratch_m_;
};

class World {
 public:
  // `materials` supplies the pair entries for contacts between the models' materials (each
  // link's own coefficients come from its model).
  explicit World(const PhysicsSettings& settings = {}, const MaterialTable& materials = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Instantiates a model with its root link frame at `root_pose` (world) and all joints at 0
  // (mimic offsets applied). Throws InputError if the model cannot be simulated that way (a
  // floating root without mass).
  Body& addBody(std::shared_ptr<const RobotModel> model, const btTransform& root_pose,
                const BodyOptions& options = {});
  int bodyCount() const { return static_cast<int>(bodies_.size()); }
  Body& body(int index) { return *bodies_.at(static_cast<std::size_t>(index)); }
  const Body& body(int index) const { return *bodies_.at(static_cast<std::size_t>(index)); }
  Body* findBody(const std::string& name);

  // Advances the simulation by one time step (settings().time_step_s).
  void step();
  void step(int steps);
  double time() const { return static_cast<double>(steps_) * settings_.time_step_s; }  // s
  std::int64_t stepCount() const { return steps_; }
  // Wall-clock seconds spent inside Bullet's stepSimulation so far (for benchmarks: the rest of a
  // trial's time is GraspLab's sensors, controllers and plugins).
  double physicsWallSeconds() const { return physics_wall_s_; }
  // The constraint solver's rows and sweeps summed over every step so far (read it before and
  // after a span of steps and subtract for that span's work).
  const SolverWork& solverWork() const;

  // 64-bit FNV-1a hash of the bit patterns of every body's base pose and velocity and joint
  // positions and velocities: equal hashes mean bit-identical states.
  std::uint64_t stateHash() const;

  // Contact points between bodies (and between links of one body) after the last step.
  std::vector<ContactPoint> contacts() const;

  // Where body `body_index`'s colliders penetrate another body's deeper than `min_depth_m` (m)
  // in the current poses, found by direct pair tests that leave the world's contact caches alone
  // (a set-up check: a launch pose that puts the robot inside the object). body_a is `body_index`;
  // distance_m is negative.
  std::vector<ContactPoint> penetrations(int body_index, double min_depth_m) const;

  const PhysicsSettings& settings() const { return settings_; }
  btMultiBodyDynamicsWorld& bullet();

 private:
  struct Impl;
  PhysicsSettings settings_;
  std::unique_ptr<Impl> impl_;
  std::vector<std::unique_ptr<Body>> bodies_;
  std::int64_t steps_ = 0;
  double physics_wall_s_ = 0.0;
};

}  // namespace grasplab

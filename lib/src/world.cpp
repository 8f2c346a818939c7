#include "grasplab/world.hpp"

#include <chrono>

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btConvexConvexAlgorithm.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btEmptyShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <utility>

#include "grasplab/error.hpp"

namespace grasplab {

namespace {

// A link collider that also honours a body's list of link pairs that must not collide.
class LinkCollider : public btMultiBodyLinkCollider {
 public:
  LinkCollider(btMultiBody* mb, int link, const std::vector<std::pair<int, int>>* disabled)
      : btMultiBodyLinkCollider(mb, link), disabled_(disabled) {}
  bool checkCollideWithOverride(const btCollisionObject* co) const override {
    if (!btMultiBodyLinkCollider::checkCollideWithOverride(co)) return false;
    const btMultiBodyLinkCollider* other = btMultiBodyLinkCollider::upcast(co);
    if (!other || other->m_multiBody != m_multiBody || disabled_->empty()) return true;
    const std::pair<int, int> key(std::min(m_link, other->m_link), std::max(m_link, other->m_link));
    return !std::binary_search(disabled_->begin(), disabled_->end(), key);
  }

 private:
  const std::vector<std::pair<int, int>>* disabled_;
};

// A joint's viscous damping (URDF <dynamics damping>) as an implicit constraint row: a velocity
// target of zero softened so that the impulse it converges to is that of tau = -d qdot' at the
// end of the step, lambda = -qdot_free / (a + 1 / (d dt)) with a the joint's velocity change per
// unit impulse. Unlike an explicit torque it cannot overshoot or grow, whatever d and the link's
// inertia (an explicit -d qdot is unstable once d dt a > 2).
class JointDamper : public btMultiBodyJointMotor {
 public:
  JointDamper(btMultiBody* body, int link, double damping)
      : btMultiBodyJointMotor(body, link, 0.0, BT_LARGE_FLOAT), damping_(damping) {}

  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override {
    const int first = rows.size();
    btMultiBodyJointMotor::createConstraintRows(rows, data, info);
    const btScalar compliance = btScalar(1) / (damping_ * info.m_timeStep);  // rad/s per N m s
    for (int r = first; r < rows.size(); ++r) {
      btMultiBodySolverConstraint& c = rows[r];
      if (!(c.m_jacDiagABInv > 0)) continue;
      // The motor row holds rhs = (0 - qdot) / a and jacDiagABInv = 1 / a (relaxation 1).
      const btScalar inverse_inertia = btScalar(1) / c.m_jacDiagABInv;
      const btScalar velocity_error = c.m_rhs * inverse_inertia;
      c.m_jacDiagABInv = btScalar(1) / (inverse_inertia + compliance);
      c.m_rhs = velocity_error * c.m_jacDiagABInv;
      c.m_cfm = compliance * c.m_jacDiagABInv;
      c.m_lowerLimit = -BT_LARGE_FLOAT;
      c.m_upperLimit = BT_LARGE_FLOAT;
    }
  }

 private:
  double damping_;  // N m s/rad (N s/m)
};

// Collider user data: which body and model link it belongs to and its contact coefficients.
struct ColliderInfo {
  int body = -1;
  int model_link = -1;
  std::string material;
  ContactOverrides overrides;
  ContactCoefficients coefficients;
};

// The contact coefficients of each collider pair, combined once (the two colliders' own
// coefficients, a [[pair]] entry for their materials, the links' explicit overrides): the
// combination looks up material names, too slow to repeat for every manifold at every step.
// Shared by the solver's material pass and the per-pair contact algorithm, so that both agree on
// which pairs are soft.
class PairCoefficients {
 public:
  PairCoefficients(const MaterialTable* materials, const std::vector<ColliderInfo>* infos) : materials_(materials), infos_(infos) {}

  // Colliders by their user index (ColliderInfo position).
  const ContactCoefficients& of(std::size_t a, std::size_t b) {
    const auto key = std::make_pair(std::min(a, b), std::max(a, b));
    auto it = cache_.find(key);
    if (it == cache_.end()) it = cache_.emplace(key, combine(a, b)).first;
    return it->second;
  }

 private:
  ContactCoefficients combine(std::size_t a, std::size_t b) const {
    const ColliderInfo& x = (*infos_)[a];
    const ColliderInfo& y = (*infos_)[b];
    ContactCoefficients c = MaterialTable::combine(x.coefficients, y.coefficients);
    if (materials_->hasPair(x.material, y.material)) {
      const ContactCoefficients pair = materials_->combine(x.material, y.material);
      // A pair entry applies to each coefficient neither link overrides explicitly.
      if (!x.overrides.lateral_friction && !y.overrides.lateral_friction) c.lateral_friction = pair.lateral_friction;
      if (!x.overrides.spinning_friction && !y.overrides.spinning_friction) c.spinning_friction = pair.spinning_friction;
      if (!x.overrides.rolling_friction && !y.overrides.rolling_friction) c.rolling_friction = pair.rolling_friction;
      if (!x.overrides.restitution && !y.overrides.restitution) c.restitution = pair.restitution;
      c.contact_stiffness_npm = pair.contact_stiffness_npm;
      c.contact_damping_nspm = pair.contact_damping_nspm;
    }
    return c;
  }

  const MaterialTable* materials_;
  const std::vector<ColliderInfo>* infos_;
  std::map<std::pair<std::size_t, std::size_t>, ContactCoefficients> cache_;
};

// The multibody world with per-pair contact coefficients applied before each solve, instead of
// Bullet's product rule, without touching Bullet's process-wide callbacks.
class ContactMaterialWorld : public btMultiBodyDynamicsWorld {
 public:
  using btMultiBodyDynamicsWorld::btMultiBodyDynamicsWorld;
  PairCoefficients* pairs = nullptr;

  void solveConstraints(btContactSolverInfo& solver_info) override {
    btDispatcher* dispatcher = getDispatcher();
    const int n = dispatcher->getNumManifolds();
    for (int i = 0; i < n; ++i) {
      btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
      if (m->getNumContacts() == 0) continue;
      const int ia = m->getBody0()->getUserIndex();
      const int ib = m->getBody1()->getUserIndex();
      if (ia < 0 || ib < 0) continue;
      const ContactCoefficients& c = pairs->of(static_cast<std::size_t>(ia), static_cast<std::size_t>(ib));
      for (int k = 0; k < m->getNumContacts(); ++k) {
        btManifoldPoint& p = m->getContactPoint(k);
        p.m_combinedFriction = c.lateral_friction;
        p.m_combinedSpinningFriction = c.spinning_friction;
        p.m_combinedRollingFriction = c.rolling_friction;
        p.m_combinedRestitution = c.restitution;
        if (c.contact_stiffness_npm > 0.0) {
          p.m_combinedContactStiffness1 = c.contact_stiffness_npm;
          p.m_combinedContactDamping1 = c.contact_damping_nspm;
          p.m_contactPointFlags |= BT_CONTACT_FLAG_CONTACT_STIFFNESS_DAMPING;
        }
      }
    }
    btMultiBodyDynamicsWorld::solveConstraints(solver_info);
  }
};

btVector3 toVector(const std::array<double, 3>& a) { return btVector3(a[0], a[1], a[2]); }

// A manifold point between the colliders described by `a` and `b`, without its force.
ContactPoint contactPointOf(const ColliderInfo& a, const ColliderInfo& b, const btManifoldPoint& p) {
  ContactPoint c;
  c.body_a = a.body;
  c.link_a = a.model_link;
  c.body_b = b.body;
  c.link_b = b.model_link;
  c.position_on_b = p.getPositionWorldOnB();
  c.normal_on_b = p.m_normalWorldOnB;
  c.distance_m = p.getDistance();
  return c;
}

// Convex-convex contact with Bullet's multi-point perturbation chosen per collider pair: a pair in
// which either collider has a contact stiffness (a soft pad) gets `soft_iterations`, every other
// pair the world's setting (PhysicsSettings::soft_contact_multipoint_iterations says why).
class PerPairConvexCreateFunc : public btConvexConvexAlgorithm::CreateFunc {
 public:
  PerPairConvexCreateFunc(btConvexPenetrationDepthSolver* solver, PairCoefficients* pairs, int iterations, int min_points,
                          int soft_iterations)
      : btConvexConvexAlgorithm::CreateFunc(solver), pairs_(pairs), soft_iterations_(soft_iterations) {
    m_numPerturbationIterations = iterations;
    m_minimumPointsPerturbationThreshold = min_points;
  }
  btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* a,
                                                 const btCollisionObjectWrapper* b) override {
    const int iterations = soft(a, b) ? soft_iterations_ : m_numPerturbationIterations;
    void* memory = ci.m_dispatcher1->allocateCollisionAlgorithm(sizeof(btConvexConvexAlgorithm));
    return new (memory) btConvexConvexAlgorithm(ci.m_manifold, ci, a, b, m_pdSolver, iterations, m_minimumPointsPerturbationThreshold);
  }

 private:
  // Soft: the pair's combined coefficients (the ones the solver applies) have a stiffness.
  bool soft(const btCollisionObjectWrapper* a, const btCollisionObjectWrapper* b) const {
    const int ia = a->getCollisionObject()->getUserIndex();
    const int ib = b->getCollisionObject()->getUserIndex();
    if (ia < 0 || ib < 0) return false;
    return pairs_->of(static_cast<std::size_t>(ia), static_cast<std::size_t>(ib)).contact_stiffness_npm > 0.0;
  }
  PairCoefficients* pairs_;
  int soft_iterations_;
};

// Bullet's multibody solver, counting its rows and sweeps (SolverWork). Counting only: every solve
// is Bullet's own, bit for bit.
class CountingSolver : public btMultiBodyConstraintSolver {
 public:
  btScalar solveGroupCacheFriendlySetup(btCollisionObject** bodies, int num_bodies, btPersistentManifold** manifolds,
                                        int num_manifolds, btTypedConstraint** constraints, int num_constraints,
                                        const btContactSolverInfo& info, btIDebugDraw* debug) override {
    const btScalar r = btMultiBodyConstraintSolver::solveGroupCacheFriendlySetup(
        bodies, num_bodies, manifolds, num_manifolds, constraints, num_constraints, info, debug);
    ++work.solves;
    work.joint_rows += m_multiBodyNonContactConstraints.size() + m_tmpSolverNonContactConstraintPool.size();
    work.contact_rows += m_multiBodyNormalContactConstraints.size() + m_tmpSolverContactConstraintPool.size();
    work.friction_rows += m_multiBodyFrictionContactConstraints.size() + m_tmpSolverContactFrictionConstraintPool.size();
    work.friction_torque_rows += m_multiBodyTorsionalFrictionContactConstraints.size() +
                                 m_multiBodySpinningFrictionContactConstraints.size() +
                                 m_tmpSolverContactRollingFrictionConstraintPool.size();
    return r;
  }
  btScalar solveSingleIteration(int iteration, btCollisionObject** bodies, int num_bodies, btPersistentManifold** manifolds,
                                int num_manifolds, btTypedConstraint** constraints, int num_constraints,
                                const btContactSolverInfo& info, btIDebugDraw* debug) override {
    ++work.iterations;
    return btMultiBodyConstraintSolver::solveSingleIteration(iteration, bodies, num_bodies, manifolds, num_manifolds,
                                                             constraints, num_constraints, info, debug);
  }
  SolverWork work;
};

}  // namespace

struct World::Impl {
  std::unique_ptr<btDefaultCollisionConfiguration> configuration;
  // Convex pairs' contact algorithms: the cylinder-box pair with its own threshold (see
  // PhysicsSettings::cylinder_box_multipoint_min_points), the others with the world's; both share
  // one (stateless) penetration depth solver.
  // Per collider pair (over collider_infos and materials, below); read by the contact algorithms
  // and the solver's material pass.
  std::unique_ptr<PairCoefficients> pair_coefficients;
  std::unique_ptr<btGjkEpaPenetrationDepthSolver> convex_depth;
  std::unique_ptr<PerPairConvexCreateFunc> cylinder_box;
  std::unique_ptr<PerPairConvexCreateFunc> convex;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<CountingSolver> solver;
  std::unique_ptr<ContactMaterialWorld> world;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBody>> multibodies;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  std::vector<ColliderInfo> collider_infos;
  MaterialTable materials;  // pair entries for contacts between the models' materials
  std::unique_ptr<btEmptyShape> no_shape;  // the shape of colliders of links without geometry

  btCollisionShape* own(std::unique_ptr<btCollisionShape> s) {
    shapes.push_back(std::move(s));
    return shapes.back().get();
  }
  btCollisionShape* primitive(const CollisionShape& c);
  btCollisionShape* linkShape(const Link& link, bool fuse_capsules);
};

namespace {

// A cylinder of `link` whose two end faces each carry a sphere of the cylinder's radius, centred
// on the face (URDF's way to write a capsule): the indices of the two spheres, or nothing.
// Tolerances: 1 um on the radius and the centres (URDF files print about ten digits).
std::optional<std::pair<std::size_t, std::size_t>> capsuleEnds(const Link& link, std::size_t cylinder,
                                                                const std::vector<bool>& used) {
  constexpr double kTolM = 1e-6;
  const CollisionShape& c = link.collisions[cylinder];
  const btVector3 axis = c.origin_in_link.getBasis().getColumn(2);
  const btVector3 ends[2] = {c.origin_in_link.getOrigin() + axis * (0.5 * c.length_m),
                             c.origin_in_link.getOrigin() - axis * (0.5 * c.length_m)};
  std::optional<std::size_t> found[2];
  for (std::size_t k = 0; k < link.collisions.size(); ++k) {
    const CollisionShape& s = link.collisions[k];
    if (used[k] || s.kind != ShapeKind::Sphere || std::fabs(s.radius_m - c.radius_m) > kTolM) continue;
    for (int e = 0; e < 2; ++e)
      if (!found[e] && (s.origin_in_link.getOrigin() - ends[e]).length() <= kTolM) {
        found[e] = k;
        break;
      }
  }
  if (!found[0] || !found[1]) return std::nullopt;
  return std::make_pair(*found[0], *found[1]);
}

}  // namespace

btCollisionShape* World::Impl::primitive(const CollisionShape& c) {
  std::unique_ptr<btConvexInternalShape> s;
  switch (c.kind) {
    case ShapeKind::Box:
      s = std::make_unique<btBoxShape>(c.box_size * 0.5);
      break;
    case ShapeKind::Cylinder:
      s = std::make_unique<btCylinderShapeZ>(btVector3(c.radius_m, c.radius_m, 0.5 * c.length_m));
      break;
    case ShapeKind::Sphere:
      return own(std::make_unique<btSphereShape>(c.radius_m));
    case ShapeKind::ConvexHull: {
      auto hull = std::make_unique<btConvexHullShape>();
      for (const btVector3& p : c.hull_points) hull->addPoint(p, false);
      hull->recalcLocalAabb();
      hull->optimizeConvexHull();
      s = std::move(hull);
      break;
    }
  }
  // Boxes and cylinders keep their outer size when the margin changes; hulls were shrunk by it.
  s->setMargin(c.margin_m);
  return own(std::move(s));
}

btCollisionShape* World::Impl::linkShape(const Link& link, bool fuse_capsules) {
  if (link.collisions.empty()) return nullptr;
  const btTransform to_principal = link.inertial.principal_frame.inverse();
  // The link's parts in its URDF frame: each primitive, or a capsule fused from three.
  std::vector<std::pair<btTransform, btCollisionShape*>> parts;
  std::vector<bool> used(link.collisions.size(), false);
  if (fuse_capsules)
    for (std::size_t k = 0; k < link.collisions.size(); ++k) {
      const CollisionShape& c = link.collisions[k];
      if (c.kind != ShapeKind::Cylinder || used[k]) continue;
      if (const auto ends = capsuleEnds(link, k, used)) {
        used[k] = used[ends->first] = used[ends->second] = true;
        // A capsule is its segment swept by the radius, all of it Bullet's margin (its own
        // setMargin does nothing), so its outer surface is the three primitives' exactly.
        parts.emplace_back(c.origin_in_link, own(std::make_unique<btCapsuleShapeZ>(c.radius_m, c.length_m)));
      }
    }
  for (std::size_t k = 0; k < link.collisions.size(); ++k)
    if (!used[k]) parts.emplace_back(link.collisions[k].origin_in_link, primitive(link.collisions[k]));
  if (parts.size() == 1) {
    const btTransform local = to_principal * parts[0].first;
    const bool identity = local.getOrigin().length2() < 1e-24 &&
                          std::fabs(std::fabs(local.getRotation().getW()) - 1.0) < 1e-15;
    if (identity) return parts[0].second;
  }
  auto compound = std::make_unique<btCompoundShape>(true, static_cast<int>(parts.size()));
  for (const auto& [origin, shape] : parts) compound->addChildShape(to_principal * origin, shape);
  return own(std::move(compound));
}

World::World(const PhysicsSettings& settings, const MaterialTable& materials)
    : settings_(settings), impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.materials = materials;
  w.pair_coefficients = std::make_unique<PairCoefficients>(&w.materials, &w.collider_infos);
  w.configuration = std::make_unique<btDefaultCollisionConfiguration>();
  // Multi-point contact for convex pairs (a cylinder on a face gets several points, not one);
  // must be set before the dispatcher is created.
  w.configuration->setConvexConvexMultipointIterations(settings.convex_multipoint_iterations,
                                                       settings.convex_multipoint_min_points);
  w.configuration->setPlaneConvexMultipointIterations(settings.convex_multipoint_iterations,
                                                      settings.convex_multipoint_min_points);
  w.dispatcher = std::make_unique<btCollisionDispatcher>(w.configuration.get());
  // Every convex pair goes through the per-pair rule; sphere-sphere and box-box keep Bullet's
  // dedicated algorithms.
  const int soft_iterations = settings.soft_contact_multipoint_iterations;
  w.convex_depth = std::make_unique<btGjkEpaPenetrationDepthSolver>();
  w.cylinder_box = std::make_unique<PerPairConvexCreateFunc>(w.convex_depth.get(), w.pair_coefficients.get(),
                                                             settings.convex_multipoint_iterations,
                                                             settings.cylinder_box_multipoint_min_points, soft_iterations);
  w.convex = std::make_unique<PerPairConvexCreateFunc>(w.convex_depth.get(), w.pair_coefficients.get(),
                                                       settings.convex_multipoint_iterations,
                                                       settings.convex_multipoint_min_points, soft_iterations);
  const int convex_types[] = {SPHERE_SHAPE_PROXYTYPE, CYLINDER_SHAPE_PROXYTYPE, CONVEX_HULL_SHAPE_PROXYTYPE, BOX_SHAPE_PROXYTYPE,
                              CAPSULE_SHAPE_PROXYTYPE};
  for (int t0 : convex_types)
    for (int t1 : convex_types) {
      if (t0 == t1 && (t0 == SPHERE_SHAPE_PROXYTYPE || t0 == BOX_SHAPE_PROXYTYPE)) continue;
      // A capsule's side on a face is a cylinder's: the same rule (PhysicsSettings).
      const bool round = t0 == CYLINDER_SHAPE_PROXYTYPE || t0 == CAPSULE_SHAPE_PROXYTYPE;
      const bool round_other = t1 == CYLINDER_SHAPE_PROXYTYPE || t1 == CAPSULE_SHAPE_PROXYTYPE;
      const bool cylinder_box = (round && t1 == BOX_SHAPE_PROXYTYPE) || (t0 == BOX_SHAPE_PROXYTYPE && round_other);
      w.dispatcher->registerCollisionCreateFunc(t0, t1, cylinder_box ? w.cylinder_box.get() : w.convex.get());
    }
  w.broadphase = std::make_unique<btDbvtBroadphase>();
  w.solver = std::make_unique<CountingSolver>();
  w.world = std::make_unique<ContactMaterialWorld>(w.dispatcher.get(), w.broadphase.get(), w.solver.get(),
                                                   w.configuration.get());
  w.world->pairs = w.pair_coefficients.get();
  w.world->setGravity(toVector(settings.gravity_mps2));
  btContactSolverInfo& info = w.world->getSolverInfo();
  info.m_numIterations = settings.solver_iterations;
  info.m_leastSquaresResidualThreshold = settings.solver_residual_threshold;
  info.m_sor = settings.solver_relaxation;
  info.m_erp = settings.joint_erp;
  info.m_erp2 = settings.contact_erp;
  info.m_frictionERP = settings.friction_erp;
  info.m_linearSlop = settings.linear_slop_m;
  info.m_warmstartingFactor = settings.warmstarting_factor;
  info.m_articulatedWarmstartingFactor = settings.warmstarting_factor;
  info.m_timeStep = settings.time_step_s;
  // Two friction directions per contact: with one, Bullet picks the direction from rigid-body
  // velocities only, which multibodies do not have, so a multibody would get a fixed arbitrary
  // direction and slide freely along the other. No friction anchors (they spin round objects up).
  // Multibody contacts are warm-started only with SOLVER_USE_ARTICULATED_WARMSTARTING.
  info.m_solverMode = SOLVER_USE_WARMSTARTING | SOLVER_SIMD | SOLVER_USE_2_FRICTION_DIRECTIONS;
  if (settings.warmstarting_factor > 0.0) info.m_solverMode |= SOLVER_USE_ARTICULATED_WARMSTARTING;
}

World::~World() {
  Impl& w = *impl_;
  for (auto& c : w.constraints) w.world->removeMultiBodyConstraint(c.get());
  for (auto& c : w.colliders) w.world->removeCollisionObject(c.get());
  for (auto& mb : w.multibodies) w.world->removeMultiBody(mb.get());
  w.constraints.clear();
  w.colliders.clear();
  w.multibodies.clear();
  w.world.reset();
}

btMultiBodyDynamicsWorld& World::bullet() { return *impl_->world; }

Body* World::findBody(const std::string& name) {
  for (auto& b : bodies_)
    if (b->name() == name) return b.get();
  return nullptr;
}

Body& World::addBody(std::shared_ptr<const RobotModel> model_ptr, const btTransform& root_pose, const BodyOptions& options) {
  GRASPLAB_CHECK(model_ptr != nullptr, "addBody needs a model");
  Impl& w = *impl_;
  const RobotModel& model = *model_ptr;
  const Link& root = model.links.at(0);
  if (!options.fixed_base)
    if (const std::optional<Diagnostic> not_free = freeBodyProblem(model)) throw InputError({*not_free});
  auto body = std::unique_ptr<Body>(new Body());
  body->model_ = model_ptr;
  body->name_ = options.name.empty() ? model.name : options.name;
  body->index_ = static_cast<int>(bodies_.size());
  body->fixed_base_ = options.fixed_base;
  body->world_steps_ = &steps_;
  for (auto [a, b] : model.disabled_collisions) body->disabled_pairs_.emplace_back(Body::bulletLink(a), Body::bulletLink(b));
  std::sort(body->disabled_pairs_.begin(), body->disabled_pairs_.end());

  const int num_links = static_cast<int>(model.links.size()) - 1;
  auto mb = std::make_unique<btMultiBody>(num_links, root.inertial.mass_kg, root.inertial.principal_moments,
                                          options.fixed_base, settings_.allow_sleeping);
  mb->setBaseWorldTransform(root_pose * root.inertial.principal_frame);
  for (int i = 1; i <= num_links; ++i) {
    const Link& link = model.links[static_cast<std::size_t>(i)];
    const Joint& joint = model.joints[static_cast<std::size_t>(link.parent_joint)];
    const Link& parent = model.links[static_cast<std::size_t>(joint.parent_link)];
    // parent principal frame -> joint frame, and child principal frame -> child link (joint) frame
    const btTransform parent_to_joint = parent.inertial.principal_frame.inverse() * joint.origin;
    const btTransform child_offset = link.inertial.principal_frame.inverse();
    const btQuaternion rot_parent_to_this = child_offset.getRotation() * parent_to_joint.getRotation().inverse();
    const btVector3 axis = quatRotate(child_offset.getRotation(), joint.axis);
    const int bl = Body::bulletLink(i);
    const int bp = Body::bulletLink(joint.parent_link);
    const double mass = link.inertial.mass_kg;
    const btVector3& inertia = link.inertial.principal_moments;
    switch (joint.type) {
      case JointType::Revolute:
      case JointType::Continuous:
        mb->setupRevolute(bl, mass, inertia, bp, rot_parent_to_this, axis, parent_to_joint.getOrigin(),
                          -child_offset.getOrigin(), true);
        break;
      case JointType::Prismatic:
        mb->setupPrismatic(bl, mass, inertia, bp, rot_parent_to_this, axis, parent_to_joint.getOrigin(),
                           -child_offset.getOrigin(), true);
        break;
      case JointType::Fixed:
        mb->setupFixed(bl, mass, inertia, bp, rot_parent_to_this, parent_to_joint.getOrigin(), -child_offset.getOrigin());
        break;
    }
  }
  mb->finalizeMultiDof();
  mb->setLinearDamping(settings_.linear_damping);
  mb->setAngularDamping(settings_.angular_damping);
  mb->setMaxCoordinateVelocity(settings_.max_joint_velocity_radps);
  mb->setHasSelfCollision(options.self_collision);
  mb->setUseGyroTerm(true);
  btMultiBody* raw = mb.get();
  w.world->addMultiBody(raw);
  w.multibodies.push_back(std::move(mb));
  body->multibody_ = raw;

  // Colliders.
  for (int i = 0; i <= num_links; ++i) {
    const Link& link = model.links[static_cast<std::size_t>(i)];
    const bool fuse = settings_.capsule_colliders == PhysicsSettings::CapsuleColliders::Fused ||
                      (settings_.capsule_colliders == PhysicsSettings::CapsuleColliders::FusedOnRigidLinks &&
                       link.contact.contact_stiffness_npm <= 0.0);
    btCollisionShape* shape = w.linkShape(link, fuse);
    const int bl = Body::bulletLink(i);
    // A link without collision geometry still gets a collider, one with an empty shape that is
    // in no broadphase pair: Bullet solves a joint's constraints (its limit, mimic coupling,
    // motors, URDF dynamics) only inside the simulation island of a collider of its multibody,
    // and skips them silently when there is none.
    if (!shape && !w.no_shape) w.no_shape = std::make_unique<btEmptyShape>();
    auto col = std::make_unique<LinkCollider>(raw, bl, &body->disabled_pairs_);
    col->setCollisionShape(shape ? shape : w.no_shape.get());
    const bool is_static = options.fixed_base && i == 0;
    if (is_static) col->setCollisionFlags(col->getCollisionFlags() | btCollisionObject::CF_STATIC_OBJECT);
    int group = 0, mask = 0;  // no pairs (a link without geometry)
    if (shape) {
      // Friction anchors per collider, by the link's own material (PhysicsSettings): Bullet
      // gives a new contact point the anchor when either collider has the flag.
      const bool anchored = settings_.soft_contact_friction_anchors && link.contact.contact_stiffness_npm > 0.0;
      if (anchored) col->setCollisionFlags(col->getCollisionFlags() | btCollisionObject::CF_HAS_FRICTION_ANCHOR);
      col->setFriction(link.contact.lateral_friction);
      col->setRollingFriction(link.contact.rolling_friction);
      col->setSpinningFriction(link.contact.spinning_friction);
      col->setRestitution(link.contact.restitution);
      col->setUserIndex(static_cast<int>(w.collider_infos.size()));
      w.collider_infos.push_back(ColliderInfo{body->index_, i, link.contact_material, link.contact_overrides, link.contact});
      group = is_static ? int(btBroadphaseProxy::StaticFilter) : int(btBroadphaseProxy::DefaultFilter);
      mask = is_static ? int(btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter) : int(btBroadphaseProxy::AllFilter);
    } else {
      col->setUserIndex(-1);  // no ColliderInfo: never in a contact
    }
    col->setWorldTransform(i == 0 ? raw->getBaseWorldTransform() : btTransform::getIdentity());
    w.world->addCollisionObject(col.get(), group, mask);
    if (i == 0) raw->setBaseCollider(col.get());
    else raw->getLink(bl).m_collider = col.get();
    w.colliders.push_back(std::move(col));
  }

  // Joint limits and mimic couplings.
  body->mimic_constraints_.assign(model.joints.size(), nullptr);
  for (std::size_t j = 0; j < model.joints.size(); ++j) {
    const Joint& joint = model.joints[j];
    const int bl = Body::bulletLink(joint.child_link);
    if (joint.has_limits) {
      auto limit = std::make_unique<btMultiBodyJointLimitConstraint>(raw, bl, joint.lower, joint.upper);
      limit->setMaxAppliedImpulse(settings_.joint_limit_max_torque_nm * settings_.time_step_s);
      limit->finalizeMultiDof();
      w.world->addMultiBodyConstraint(limit.get());
      w.constraints.push_back(std::move(limit));
    }
    if (joint.mimic) {
      const int leader = Body::bulletLink(model.joints[static_cast<std::size_t>(joint.mimic->leader_joint)].child_link);
      // Row: qdot_follower + ratio * qdot_leader = 0 with position feedback on
      // q_follower + ratio * q_leader - target; ratio = -multiplier, target = offset.
      auto gear = std::make_unique<btMultiBodyGearConstraint>(raw, bl, raw, leader, btVector3(0, 0, 0),
                                                              btVector3(0, 0, 0), btMatrix3x3::getIdentity(),
                                                              btMatrix3x3::getIdentity());
      gear->setGearRatio(-joint.mimic->multiplier);
      gear->setRelativePositionTarget(joint.mimic->offset);
      gear->setErp(settings_.joint_erp);
      gear->setMaxAppliedImpulse(settings_.mimic_max_torque_nm * settings_.time_step_s);
      gear->finalizeMultiDof();
      w.world->addMultiBodyConstraint(gear.get());
      body->mimic_constraints_[j] = gear.get();
      w.constraints.push_back(std::move(gear));
    }
    // URDF <dynamics>: Coulomb friction as a velocity motor toward rest whose torque is bounded
    // by the friction (Bullet reads both values into btMultibodyLink and applies neither).
    if (joint.movable() && joint.friction > 0.0) {
      auto friction = std::make_unique<btMultiBodyJointMotor>(raw, bl, 0.0, joint.friction * settings_.time_step_s);
      friction->finalizeMultiDof();
      w.world->addMultiBodyConstraint(friction.get());
      w.constraints.push_back(std::move(friction));
    }
    if (joint.movable() && joint.damping > 0.0) {
      auto damper = std::make_unique<JointDamper>(raw, bl, joint.damping);
      damper->finalizeMultiDof();
      w.world->addMultiBodyConstraint(damper.get());
      w.constraints.push_back(std::move(damper));
    }
  }

  Body& ref = *body;
  bodies_.push_back(std::move(body));
  // All joints at zero, mimic followers at their offsets.
  for (std::size_t j = 0; j < model.joints.size(); ++j)
    if (model.joints[j].movable() && !model.joints[j].mimic) ref.resetJointPosition(static_cast<int>(j), 0.0);
  ref.updateColliders();
  return ref;
}

void World::step() {
  const auto start = std::chrono::steady_clock::now();
  impl_->world->stepSimulation(settings_.time_step_s, 0, settings_.time_step_s);
  physics_wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ++steps_;
}

const SolverWork& World::solverWork() const { return impl_->solver->work; }

void World::step(int steps) {
  for (int i = 0; i < steps; ++i) step();
}

namespace {
void hashBytes(std::uint64_t& h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
}
void hashScalar(std::uint64_t& h, double v) { hashBytes(h, &v, sizeof v); }
void hashVector(std::uint64_t& h, const btVector3& v) {
  hashScalar(h, v.x());
  hashScalar(h, v.y());
  hashScalar(h, v.z());
}
}  // namespace

std::uint64_t World::stateHash() const {
  std::uint64_t h = 14695981039346656037ull;
  for (const auto& b : bodies_) {
    const btMultiBody& mb = b->multibody();
    hashVector(h, mb.getBasePos());
    const btQuaternion q = mb.getWorldToBaseRot();
    hashScalar(h, q.x());
    hashScalar(h, q.y());
    hashScalar(h, q.z());
    hashScalar(h, q.w());
    hashVector(h, mb.getBaseVel());
    hashVector(h, mb.getBaseOmega());
    for (int i = 0; i < mb.getNumLinks(); ++i) {
      if (mb.getLink(i).m_dofCount == 0) continue;
      hashScalar(h, mb.getJointPos(i));
      hashScalar(h, mb.getJointVel(i));
    }
  }
  return h;
}

std::vector<ContactPoint> World::contacts() const {
  std::vector<ContactPoint> out;
  btDispatcher* dispatcher = impl_->world->getDispatcher();
  for (int i = 0; i < dispatcher->getNumManifolds(); ++i) {
    const btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
    const int ia = m->getBody0()->getUserIndex();
    const int ib = m->getBody1()->getUserIndex();
    if (ia < 0 || ib < 0) continue;
    const ColliderInfo& a = impl_->collider_infos[static_cast<std::size_t>(ia)];
    const ColliderInfo& b = impl_->collider_infos[static_cast<std::size_t>(ib)];
    for (int k = 0; k < m->getNumContacts(); ++k) {
      const btManifoldPoint& p = m->getContactPoint(k);
      ContactPoint c = contactPointOf(a, b, p);
      c.normal_force_n = p.getAppliedImpulse() / settings_.time_step_s;
      out.push_back(c);
    }
  }
  return out;
}

std::vector<ContactPoint> World::penetrations(int body_index, double min_depth_m) const {
  // Collects the points of one collider pair that lie deeper than the threshold.
  struct DeepPoints : btCollisionWorld::ContactResultCallback {
    double min_depth = 0.0;
    std::vector<btManifoldPoint> points;
    btScalar addSingleResult(btManifoldPoint& p, const btCollisionObjectWrapper*, int, int, const btCollisionObjectWrapper*,
                             int, int) override {
      if (p.getDistance() < -min_depth) points.push_back(p);
      return 0;
    }
  };
  std::vector<ContactPoint> out;
  btCollisionWorld& cw = *impl_->world;
  std::vector<btCollisionObject*> own, others;
  for (const auto& col : impl_->colliders) {
    const int info = col->getUserIndex();
    if (info < 0) continue;
    (impl_->collider_infos[static_cast<std::size_t>(info)].body == body_index ? own : others).push_back(col.get());
  }
  for (btCollisionObject* a : own) {
    for (btCollisionObject* b : others) {
      DeepPoints deep;
      deep.min_depth = min_depth_m;
      cw.contactPairTest(a, b, deep);
      const ColliderInfo& ia = impl_->collider_infos[static_cast<std::size_t>(a->getUserIndex())];
      const ColliderInfo& ib = impl_->collider_infos[static_cast<std::size_t>(b->getUserIndex())];
      for (const btManifoldPoint& p : deep.points) out.push_back(contactPointOf(ia, ib, p));
    }
  }
  return out;
}

// ------------------------------------------------------------------------------------------ Body

void Body::ensureKinematics() const {
  if (kinematics_at_step_ == *world_steps_) return;
  multibody_->forwardKinematics(scratch_q_, scratch_m_);
  kinematics_at_step_ = *world_steps_;
}

void Body::updateColliders() {
  kinematics_at_step_ = -1;
  ensureKinematics();
  multibody_->updateCollisionObjectWorldTransforms(scratch_q_, scratch_m_);
}

btTransform Body::linkPose(int model_link) const {
  const Link& link = model_->links.at(static_cast<std::size_t>(model_link));
  if (model_link != 0) ensureKinematics();
  const btTransform principal = model_link == 0 ? multibody_->getBaseWorldTransform()
                                                : multibody_->getLink(bulletLink(model_link)).m_cachedWorldTransform;
  return principal * link.inertial.principal_frame.inverse();
}

btTransform Body::framePose(const std::string& name) const {
  const int l = model_->findLink(name);
  if (l >= 0) return linkPose(l);
  const int f = model_->findFrame(name);
  if (f < 0) throw std::out_of_range("body '" + name_ + "' has no link or frame '" + name + "'");
  const Frame& frame = model_->frames[static_cast<std::size_t>(f)];
  return linkPose(frame.link) * frame.in_link;
}

btVector3 Body::centreOfMass() const {
  const int links = multibody_->getNumLinks();
  if (links == 0) return multibody_->getBasePos();
  ensureKinematics();
  double total = model_->links[0].inertial.mass_kg;
  btVector3 weighted = multibody_->getBasePos() * total;
  for (int i = 0; i < links; ++i) {
    const double m = model_->links.at(static_cast<std::size_t>(i + 1)).inertial.mass_kg;
    weighted += multibody_->getLink(i).m_cachedWorldTransform.getOrigin() * m;
    total += m;
  }
  return total > 0.0 ? weighted / total : multibody_->getBasePos();
}

btVector3 Body::rootLinearVelocity() const { return multibody_->getBaseVel(); }
btVector3 Body::rootAngularVelocity() const { return multibody_->getBaseOmega(); }

double Body::jointPosition(int model_joint) const {
  const Joint& j = model_->joints.at(static_cast<std::size_t>(model_joint));
  return j.movable() ? multibody_->getJointPos(bulletLink(j.child_link)) : 0.0;
}

double Body::jointVelocity(int model_joint) const {
  const Joint& j = model_->joints.at(static_cast<std::size_t>(model_joint));
  return j.movable() ? multibody_->getJointVel(bulletLink(j.child_link)) : 0.0;
}

void Body::resetJointPosition(int model_joint, double q) {
  const Joint& j = model_->joints.at(static_cast<std::size_t>(model_joint));
  if (!j.movable()) return;
  multibody_->setJointPos(bulletLink(j.child_link), q);
  multibody_->setJointVel(bulletLink(j.child_link), 0.0);
  for (std::size_t k = 0; k < model_->joints.size(); ++k) {
    const Joint& f = model_->joints[k];
    if (f.mimic && f.mimic->leader_joint == model_joint) {
      multibody_->setJointPos(bulletLink(f.child_link), f.mimic->multiplier * q + f.mimic->offset);
      multibody_->setJointVel(bulletLink(f.child_link), 0.0);
    }
  }
  updateColliders();
}

btMultiBodyConstraint* Body::mimicConstraint(int model_joint) const {
  if (model_joint < 0 || model_joint >= static_cast<int>(mimic_constraints_.size())) return nullptr;
  return mimic_constraints_[static_cast<std::size_t>(model_joint)];
}

void Body::resetJointPosition(const std::string& joint, double q) {
  const int j = model_->findJoint(joint);
  if (j < 0) throw std::out_of_range("body '" + name_ + "' has no joint '" + joint + "'");
  resetJointPosition(j, q);
}

}  // namespace grasplab

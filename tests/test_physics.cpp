// Physical validation: resting, friction on an incline, drops, determinism, mimic coupling.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionShapes/btCollisionShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include "grasplab/ground_truth.hpp"
#include "grasplab/scene.hpp"
#include "grasplab/world.hpp"
#include "test_support.hpp"

namespace grasplab {
namespace {

const char* kObjects[] = {"pen", "marker", "screwdriver", "hammer", "maglite", "cellphone", "pipe", "shovel"};

double angleBetween(const btTransform& a, const btTransform& b) {
  return (a.getRotation().inverse() * b.getRotation()).getAngle();
}

double wrapAngle(double a) { return std::fabs(std::remainder(a, 2.0 * M_PI)); }

struct TableScene {
  std::unique_ptr<World> world;
  Body* table = nullptr;
  Body* object = nullptr;
  btTransform rest;
};

TableScene objectOnTable(const std::string& name, double lift_m = 0.0, double yaw_rad = 0.0) {
  TableScene s;
  s.world = std::make_unique<World>(PhysicsSettings{}, test::options().materials);
  s.table = &s.world->addBody(test::load("scenes/table.urdf"), btTransform::getIdentity(), BodyOptions{"table", true, false});
  auto object = test::load("objects/" + name + ".urdf");
  btTransform surface = supportSurfaceFrame(*s.table, 0);
  surface.setBasis(surface.getBasis() * btMatrix3x3(btQuaternion(btVector3(0, 0, 1), yaw_rad)));
  s.rest = restingPose(*object, 0, surface);
  btTransform start = s.rest;
  start.getOrigin() += btVector3(0, 0, lift_m);
  s.object = &s.world->addBody(object, start, BodyOptions{name, false, true});
  return s;
}

double maxPenetration(const World& w) {
  double p = 0.0;
  for (const ContactPoint& c : w.contacts()) p = std::max(p, -c.distance_m);
  return p;
}

class ObjectPhysics : public ::testing::TestWithParam<const char*> {};

// At rest whatever its yaw on the table: contact generation must not drive a resting object (with
// Bullet's multipoint perturbation on cylinder rims, a Maglite turned 0.3 rad against the table's
// edges rolled 0.27 m in 3 s by itself).
TEST_P(ObjectPhysics, RestsInItsNaturalPose) {
  for (double yaw : {0.0, 0.3, 0.8, 1.4}) {
  SCOPED_TRACE("yaw " + std::to_string(yaw) + " rad");
  TableScene s = objectOnTable(GetParam(), 0.0, yaw);
  double worst_penetration = 0.0;
  const int steps = static_cast<int>(5.0 / s.world->settings().time_step_s);
  for (int i = 0; i < steps; ++i) {
    s.world->step();
    if (i % 50 == 0) worst_penetration = std::max(worst_penetration, maxPenetration(*s.world));
  }
  const btTransform end = s.object->rootPose();
  const double moved = (end.getOrigin() - s.rest.getOrigin()).length();
  const double turned = angleBetween(end, s.rest);
  EXPECT_LT(moved, 0.5e-3) << GetParam() << " moved " << moved * 1e3 << " mm in 5 s";
  // 1 deg: the Maglite's generated natural pose settles by 0.75 deg about its axis at some yaws.
  EXPECT_LT(wrapAngle(turned), 1.0 * M_PI / 180.0) << GetParam() << " turned " << turned * 180.0 / M_PI << " deg";
  EXPECT_LT(worst_penetration, 1e-3) << GetParam() << " penetrated " << worst_penetration * 1e3 << " mm";
  }
}

TEST_P(ObjectPhysics, DropFromTenCentimetresSettlesOnTheTable) {
  TableScene s = objectOnTable(GetParam(), 0.10);
  double worst_penetration = 0.0;
  const int steps = static_cast<int>(3.0 / s.world->settings().time_step_s);
  for (int i = 0; i < steps; ++i) {
    s.world->step();
    worst_penetration = std::max(worst_penetration, maxPenetration(*s.world));
  }
  const btTransform end = s.object->rootPose();
  // Above the table top, resting (no tunnelling), and at rest.
  const double lowest_allowed = s.rest.getOrigin().z() - 0.03;
  EXPECT_GT(end.getOrigin().z(), lowest_allowed) << GetParam() << " fell through or off the table";
  EXPECT_LT(end.getOrigin().z(), s.rest.getOrigin().z() + 0.05) << GetParam() << " did not come down";
  EXPECT_LT(s.object->rootLinearVelocity().length(), 0.01) << GetParam() << " still moving";
  EXPECT_LT(s.object->rootAngularVelocity().length(), 0.1) << GetParam() << " still turning";
  // 3.5 mm: with the cylinder-box pair perturbed only on first touch (PhysicsSettings), a 10 cm drop of
  // the pipe or the marker reaches 3.1 mm on impact (3.0 before); it rests afterwards.
  EXPECT_LT(worst_penetration, 3.5e-3) << GetParam() << " penetrated " << worst_penetration * 1e3 << " mm on impact";
}

// The judge's "lifted clear of the table" check (trial.cpp) reads the normal force between the
// object and the table: an object resting there carries its weight on it, one in the air none.
TEST_P(ObjectPhysics, ContactForceWithTheTableIsItsWeightAtRestAndNoneInTheAir) {
  TableScene s = objectOnTable(GetParam(), 0.05);
  double mass_kg = 0.0;
  for (const auto& link : s.object->model().links) mass_kg += link.inertial.mass_kg;
  const double weight_n = mass_kg * 9.81;
  s.world->step(20);  // 20 ms of a 5 cm fall: still 3.7 cm up
  EXPECT_EQ(contactForceBetween(s.world->bullet(), s.object->multibody(), s.table->multibody()), 0.0) << GetParam() << " in the air";
  s.world->step(static_cast<int>(2.0 / s.world->settings().time_step_s));
  double mean_n = 0.0;
  const int samples = 200;
  for (int i = 0; i < samples; ++i) {
    s.world->step();
    mean_n += contactForceBetween(s.world->bullet(), s.object->multibody(), s.table->multibody()) / samples;
  }
  EXPECT_NEAR(mean_n, weight_n, 0.05 * weight_n) << GetParam() << " at rest";
}

// The solver's counts (World::solverWork, for benchmarks) follow the contacts: no contact rows
// while a dropped cellphone (a box) falls, then a normal row per contact point with two friction
// rows each once it rests, at least one sweep per solve, and the totals only ever grow.
TEST(SolverWork, CountsRowsAndSweepsOnlyWhereThereIsSomethingToSolve) {
  TableScene s = objectOnTable("cellphone", 0.05);
  const SolverWork start = s.world->solverWork();
  s.world->step(20);  // still in the air
  const SolverWork falling = s.world->solverWork() - start;
  EXPECT_EQ(falling.contact_rows, 0);
  EXPECT_EQ(falling.friction_rows, 0);
  s.world->step(2000);  // landed and at rest
  const SolverWork before_rest = s.world->solverWork();
  const int rest_steps = 100;
  s.world->step(rest_steps);
  const SolverWork resting = s.world->solverWork() - before_rest;
  EXPECT_GE(resting.solves, rest_steps);
  EXPECT_GE(resting.iterations, resting.solves);
  EXPECT_LE(resting.iterations, resting.solves * s.world->settings().solver_iterations);
  EXPECT_GE(resting.contact_rows, 3 * rest_steps);  // a box face on the table: three or four points
  EXPECT_LE(resting.contact_rows, 4 * rest_steps);
  EXPECT_EQ(resting.friction_rows, 2 * resting.contact_rows);
  EXPECT_EQ(resting.rows(), resting.joint_rows + resting.contact_rows + resting.friction_rows + resting.friction_torque_rows);
  EXPECT_GT(s.world->solverWork().iterations, before_rest.iterations);
}

INSTANTIATE_TEST_SUITE_P(AllObjects, ObjectPhysics, ::testing::ValuesIn(kObjects),
                         [](const ::testing::TestParamInfo<const char*>& info) { return std::string(info.param); });

// A box on a plane tilted by theta: stays when tan(theta) < mu - 0.05, slides when > mu + 0.05.
double slideOnIncline(double theta, double* mu_out) {
  const std::string plane = R"(<robot name="plane"><link name="plane"><collision><origin xyz="0 0 -0.05"/>
    <geometry><box size="2 2 0.1"/></geometry></collision><contact><material name="wood"/></contact></link></robot>)";
  const std::string box = R"(<robot name="box"><link name="box"><inertial><mass value="0.5"/>
    <inertia ixx="2.6e-4" ixy="0" ixz="0" iyy="2.6e-4" iyz="0" izz="2.6e-4"/></inertial>
    <collision><geometry><box size="0.05 0.05 0.05"/></geometry></collision>
    <contact><material name="plastic"/></contact></link></robot>)";
  const auto& opt = test::options();
  *mu_out = opt.materials.combine("wood", "plastic").lateral_friction;
  World world(PhysicsSettings{}, opt.materials);
  btTransform tilt(btQuaternion(btVector3(0, 1, 0), theta), btVector3(0, 0, 0));
  world.addBody(loadUrdfString(plane, "plane", ".", opt), tilt, BodyOptions{"plane", true, false});
  btTransform start = tilt * btTransform(btQuaternion::getIdentity(), btVector3(0, 0, 0.025));
  Body& b = world.addBody(loadUrdfString(box, "box", ".", opt), start, BodyOptions{"box", false, true});
  world.step(2000);
  return (b.rootPose().getOrigin() - start.getOrigin()).length();
}

TEST(Friction, BoxOnInclineHoldsBelowAndSlidesAboveTheFrictionAngle) {
  double mu = 0.0;
  slideOnIncline(0.0, &mu);
  const double hold = std::atan(mu - 0.05);
  const double slide = std::atan(mu + 0.05);
  const double held = slideOnIncline(hold, &mu);
  const double slid = slideOnIncline(slide, &mu);
  EXPECT_LT(held, 1e-3) << "mu " << mu << ": the box crept " << held * 1e3 << " mm at tan(theta) = mu - 0.05";
  EXPECT_GT(slid, 0.05) << "mu " << mu << ": the box moved only " << slid * 1e3 << " mm at tan(theta) = mu + 0.05";
}

// PhysicsSettings::soft_contact_multipoint_iterations: a pair with a soft (compliant) collider gets
// its own perturbation count, every other pair the world's. Bullet applies a contact stiffness at
// every manifold point, so this is what decides how stiff a pad contact is. A cylinder of rubber
// (soft: assets/materials.toml gives it a stiffness) or of wood lies on a disc (a cylinder-cylinder
// pair: the cylinder-box pair has its own threshold).
// A rod of `material` lying on a fixed wooden plate, 0.5 mm into it, so that the first step
// finds the contact.
void addRodOnPlate(World& world, const char* material) {
  const std::string plate = R"(<robot name="plate"><link name="plate"><collision><origin xyz="0 0 -0.02"/>
    <geometry><cylinder radius="0.2" length="0.04"/></geometry></collision><contact><material name="wood"/></contact></link></robot>)";
  const std::string cylinder = std::string(R"(<robot name="rod"><link name="rod"><inertial><mass value="0.2"/>
    <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
    <collision><origin rpy="0 1.5707963 0"/><geometry><cylinder radius="0.01" length="0.1"/></geometry></collision>
    <contact><material name=")") + material + R"("/></contact></link></robot>)";
  const auto& opt = test::options();
  world.addBody(loadUrdfString(plate, "plate", ".", opt), btTransform::getIdentity(), BodyOptions{"plate", true, false});
  world.addBody(loadUrdfString(cylinder, "rod", ".", opt), btTransform(btQuaternion::getIdentity(), btVector3(0, 0, 0.0095)),
                BodyOptions{"rod", false, true});
}

int firstContactPoints(int soft_iterations, const char* material) {
  PhysicsSettings settings;
  settings.soft_contact_multipoint_iterations = soft_iterations;
  World world(settings, test::options().materials);
  addRodOnPlate(world, material);
  world.step();
  return static_cast<int>(world.contacts().size());
}

TEST(SoftContact, APadContactKeepsOnePointUnlessSoftPairsArePerturbed) {
  ASSERT_GT(test::options().materials.material("rubber").contact_stiffness_npm, 0.0);
  ASSERT_EQ(test::options().materials.material("wood").contact_stiffness_npm, 0.0);
  const int rigid = firstContactPoints(0, "wood");
  const int soft_single = firstContactPoints(0, "rubber");
  const int soft_perturbed = firstContactPoints(3, "rubber");
  EXPECT_GE(rigid, 2) << "a rigid cylinder on a face is perturbed for several points whatever the soft setting";
  EXPECT_EQ(soft_single, 1) << "a soft pair with 0 perturbation iterations keeps one point";
  EXPECT_EQ(soft_perturbed, rigid) << "with the world's iterations a soft pair is perturbed like any other";
}

// PhysicsSettings::soft_contact_friction_anchors: the contacts of a soft (rubber) collider are
// friction anchors, a rigid pair's are not, and without the setting none is.
struct AnchorCount {
  int points = 0, anchored = 0;
};
AnchorCount anchoredPoints(bool anchors, const char* material) {
  PhysicsSettings settings;
  settings.soft_contact_friction_anchors = anchors;
  World world(settings, test::options().materials);
  addRodOnPlate(world, material);
  world.step(5);
  AnchorCount n;
  btDispatcher* dispatcher = world.bullet().getDispatcher();
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    for (int k = 0; k < manifold->getNumContacts(); ++k) {
      ++n.points;
      if (manifold->getContactPoint(k).m_contactPointFlags & BT_CONTACT_FLAG_FRICTION_ANCHOR) ++n.anchored;
    }
  }
  return n;
}

TEST(SoftContact, FrictionAnchorsOnlyOnSoftContactsAndOnlyWhenAsked) {
  const AnchorCount soft_on = anchoredPoints(true, "rubber");
  const AnchorCount rigid_on = anchoredPoints(true, "wood");
  const AnchorCount soft_off = anchoredPoints(false, "rubber");
  ASSERT_GT(soft_on.points, 0);
  ASSERT_GT(rigid_on.points, 0);
  ASSERT_GT(soft_off.points, 0);
  EXPECT_EQ(soft_on.anchored, soft_on.points) << "every point of a rubber-on-wood contact is an anchor";
  EXPECT_EQ(rigid_on.anchored, 0) << "a wood-on-wood contact is never one";
  EXPECT_EQ(soft_off.anchored, 0) << "without the setting no contact is one";
}

// PhysicsSettings::capsule_colliders: URDF's way to write a capsule (a cylinder with a sphere of its
// radius centred on each end face) collides as one capsule, whose contact normals all point away
// from its segment. As three shapes the cylinder's flat end face lies inside the end sphere, and a
// small ball pressed into the cap meets it: a contact along the axis, the inner face that caught a
// screwdriver's 3 mm shaft in a finger joint (docs/findings.md, "Session 33").
struct CapsuleProbe {
  int shape_type = -1;
  std::vector<ContactPoint> ball_contacts;  // normals on the ball's side, world
};
CapsuleProbe ballInCapsuleEnd(bool fuse, double sphere_offset_m = 0.0, const char* material = "aluminium") {
  PhysicsSettings settings;
  settings.capsule_colliders = fuse ? PhysicsSettings::CapsuleColliders::FusedOnRigidLinks : PhysicsSettings::CapsuleColliders::Parts;
  World world(settings, test::options().materials);
  char z_end[32];
  std::snprintf(z_end, sizeof z_end, "%.9f", 0.025 + sphere_offset_m);
  const std::string capsule = std::string(R"(<robot name="link"><link name="link">
    <collision><geometry><cylinder radius="0.01" length="0.05"/></geometry></collision>
    <collision><origin xyz="0 0 )") + z_end + R"("/><geometry><sphere radius="0.01"/></geometry></collision>
    <collision><origin xyz="0 0 -0.025"/><geometry><sphere radius="0.01"/></geometry></collision>
    <contact><material name=")" + std::string(material) + R"("/></contact></link></robot>)";
  const std::string ball = R"(<robot name="ball"><link name="ball"><inertial><mass value="0.01"/>
    <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
    <collision><geometry><sphere radius="0.003"/></geometry></collision><contact><material name="plastic"/></contact></link></robot>)";
  const auto& opt = test::options();
  Body& link = world.addBody(loadUrdfString(capsule, "capsule", ".", opt), btTransform::getIdentity(), BodyOptions{"capsule", true, false});
  // The ball's centre on the end face's plane, 5 mm off the axis: 8 mm into the end sphere.
  Body& b = world.addBody(loadUrdfString(ball, "ball", ".", opt), btTransform(btQuaternion::getIdentity(), btVector3(0.005, 0, 0.025)),
                          BodyOptions{"ball", false, true});
  CapsuleProbe probe;
  probe.shape_type = link.multibody().getBaseCollider()->getCollisionShape()->getShapeType();
  probe.ball_contacts = world.penetrations(b.index(), 0.0);
  return probe;
}

TEST(Capsules, ACylinderWithSpheresOnItsEndFacesCollidesAsOneCapsule) {
  const CapsuleProbe fused = ballInCapsuleEnd(true);
  EXPECT_EQ(fused.shape_type, CAPSULE_SHAPE_PROXYTYPE);
  ASSERT_FALSE(fused.ball_contacts.empty());
  for (const ContactPoint& c : fused.ball_contacts) {
    EXPECT_LT(std::fabs(c.normal_on_b.z()), 0.05) << "the capsule's normal at its end sphere's equator is radial";
    EXPECT_NEAR(c.distance_m, -0.008, 2e-4) << "8 mm into the cap";
  }
  const CapsuleProbe three = ballInCapsuleEnd(false);
  EXPECT_EQ(three.shape_type, COMPOUND_SHAPE_PROXYTYPE);
  bool axial = false;
  for (const ContactPoint& c : three.ball_contacts) axial = axial || std::fabs(c.normal_on_b.z()) > 0.9;
  EXPECT_TRUE(axial) << "as three shapes the cylinder's end face, inside the sphere, gives an axial contact";
  // A sphere 0.1 mm off the end face's centre is not a capsule's end: the three stay three.
  EXPECT_EQ(ballInCapsuleEnd(true, 1e-4).shape_type, COMPOUND_SHAPE_PROXYTYPE);
  // fused_on_rigid_links leaves a soft (rubber) link's capsule in its three parts.
  EXPECT_EQ(ballInCapsuleEnd(true, 0.0, "rubber").shape_type, COMPOUND_SHAPE_PROXYTYPE);
}

TEST(Determinism, SameSceneTwiceGivesBitIdenticalStates) {
  auto run = []() {
    TableScene s = objectOnTable("hammer", 0.05);
    Body& pen_body = s.world->addBody(test::load("objects/pen.urdf"),
                                      btTransform(btQuaternion(btVector3(0, 0, 1), 0.3), btVector3(0.2, 0.1, 0.08)),
                                      BodyOptions{"pen", false, true});
    (void)pen_body;
    std::vector<std::uint64_t> hashes;
    for (int i = 0; i < 4; ++i) {
      s.world->step(500);
      hashes.push_back(s.world->stateHash());
    }
    return hashes;
  };
  const auto a = run();
  const auto b = run();
  EXPECT_EQ(a, b);
  EXPECT_NE(a.front(), a.back()) << "the scene should move between the samples";
}

// The whole-body centre of mass a trial judges lift and placement by: a one-link body's is its
// root's, bit for bit; a hand's follows its fingers as the mass-weighted mean of its links'.
TEST(Body, CentreOfMassIsTheMassWeightedMeanOfItsLinks) {
  World world(PhysicsSettings{}, test::options().materials);
  Body& pen = world.addBody(test::load("objects/pen.urdf"), btTransform(btQuaternion(btVector3(0, 0, 1), 0.3), btVector3(0.2, 0.1, 0.08)),
                            BodyOptions{"pen", false, true});
  EXPECT_EQ(pen.centreOfMass(), pen.multibody().getBasePos());
  const auto hand = test::load("robots/bh280.urdf");
  Body& b = world.addBody(hand, btTransform(btQuaternion::getIdentity(), btVector3(0, 0, 0.5)), BodyOptions{"hand", true, true});
  auto byHand = [&] {
    btVector3 weighted(0, 0, 0);
    double total = 0.0;
    for (std::size_t i = 0; i < hand->links.size(); ++i) {
      const double m = hand->links[i].inertial.mass_kg;
      weighted += (b.linkPose(static_cast<int>(i)) * hand->links[i].inertial.principal_frame.getOrigin()) * m;
      total += m;
    }
    return weighted / total;
  };
  const btVector3 open = b.centreOfMass();
  EXPECT_LT((open - byHand()).length(), 1e-12);
  b.resetJointPosition(hand->findJoint("bh_finger1_inner_joint"), 1.5);
  const btVector3 closed = b.centreOfMass();
  EXPECT_LT((closed - byHand()).length(), 1e-12);
  EXPECT_GT((closed - open).length(), 1e-4) << "closing a finger moves the hand's centre of mass";
}

TEST(Mimic, HandCouplingHoldsWhileTheFingersMove) {
  const auto hand = test::load("robots/bh280.urdf");
  PhysicsSettings settings;
  settings.gravity_mps2 = {0, 0, -9.81};
  World world(settings, test::options().materials);
  Body& b = world.addBody(hand, btTransform::getIdentity(), BodyOptions{"hand", true, true});
  const int inner = hand->findJoint("bh_finger1_inner_joint");
  const int outer = hand->findJoint("bh_finger1_outer_joint");
  const int spread = hand->findJoint("bh_finger1_spread_joint");
  const int spread2 = hand->findJoint("bh_finger2_spread_joint");
  ASSERT_GE(inner, 0);
  b.resetJointPosition(inner, 0.6);
  b.resetJointPosition(spread, 0.4);
  EXPECT_NEAR(b.jointPosition(outer), 0.2, 1e-9);  // the URDF spells 1/3 with 10 digits
  EXPECT_NEAR(b.jointPosition(spread2), 0.4, 1e-12);
  // Drive the leader with a torque for a while; the follower must track multiplier * leader.
  for (int i = 0; i < 1000; ++i) {
    b.multibody().addJointTorque(Body::bulletLink(hand->joints[static_cast<std::size_t>(inner)].child_link), 0.05);
    world.step();
  }
  const double q_inner = b.jointPosition(inner);
  EXPECT_GT(std::fabs(q_inner - 0.6), 0.05) << "the inner joint should have moved";
  EXPECT_NEAR(b.jointPosition(outer), q_inner / 3.0, 2e-3);
  EXPECT_NEAR(b.jointPosition(spread2), b.jointPosition(spread), 2e-3);
}

}  // namespace
}  // namespace grasplab

namespace grasplab {
namespace {

TEST(JointLimits, ATorqueAgainstALimitIsHeldThere) {
  const auto arm = test::load("robots/wam7.urdf");
  PhysicsSettings settings;
  settings.gravity_mps2 = {0, 0, 0};
  World world(settings, test::options().materials);
  Body& b = world.addBody(arm, btTransform::getIdentity(), BodyOptions{"arm", true, false});
  const int j1 = arm->findJoint("wam_j1");
  const Joint& joint = arm->joints[static_cast<std::size_t>(j1)];
  for (int i = 0; i < 3000; ++i) {
    b.multibody().addJointTorque(Body::bulletLink(joint.child_link), 20.0);
    world.step();
  }
  EXPECT_NEAR(b.jointPosition(j1), joint.upper, 0.01) << "wam_j1 should rest on its upper limit";
  EXPECT_LT(b.jointPosition(j1), joint.upper + 0.01);
  // Link poses follow the simulation (not only resets): link 1 is the base turned by q1 about z.
  const btTransform link1 = b.framePose("wam_link1");
  const btQuaternion expected(btVector3(0, 0, 1), b.jointPosition(j1));
  EXPECT_LT((link1.getBasis()[0] - btMatrix3x3(expected)[0]).length(), 1e-9);
  EXPECT_NEAR(link1.getOrigin().z(), 0.346, 1e-9);
}

// URDF <dynamics>: a 0.2 kg pendulum, centre of mass 0.1 m out along x from a revolute joint
// about y (or a slider along z), on a fixed base.
// Neither link has collision geometry unless `with_collision` (the sphere at the arm's centre of
// mass): both must behave the same.
std::string jointDynamicsUrdf(const std::string& joint_type, double damping, double friction, bool with_collision = false,
                              double limit = 10.0) {
  const std::string axis = joint_type == "prismatic" ? "0 0 1" : "0 1 0";
  const std::string collision =
      with_collision ? R"(<collision><origin xyz="0.1 0 0"/><geometry><sphere radius="0.01"/></geometry></collision>)" : "";
  return R"(<robot name="pendulum"><link name="base"/>
    <link name="arm"><inertial><origin xyz="0.1 0 0"/><mass value="0.2"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>)" + collision + R"(</link>
    <joint name="j" type=")" + joint_type + R"("><parent link="base"/><child link="arm"/><axis xyz=")" + axis +
         R"("/><limit lower=")" + std::to_string(-limit) + R"(" upper=")" + std::to_string(limit) +
         R"(" effort="10" velocity="100"/>
      <dynamics damping=")" + std::to_string(damping) + R"(" friction=")" + std::to_string(friction) +
         R"("/></joint></robot>)";
}

struct JointDynamicsScene {
  std::unique_ptr<World> world;
  Body* body = nullptr;
  int joint = -1;
  int link = -1;  // Bullet link
};

JointDynamicsScene jointDynamicsScene(const std::string& type, double damping, double friction, bool gravity,
                                      bool with_collision = false, double limit = 10.0) {
  JointDynamicsScene s;
  PhysicsSettings settings;
  if (!gravity) settings.gravity_mps2 = {0, 0, 0};
  s.world = std::make_unique<World>(settings, test::options().materials);
  auto model = loadUrdfString(jointDynamicsUrdf(type, damping, friction, with_collision, limit), "pendulum.urdf", ".",
                              test::options());
  s.body = &s.world->addBody(model, btTransform::getIdentity(), BodyOptions{"pendulum", true, false});
  s.joint = model->findJoint("j");
  s.link = Body::bulletLink(model->joints[static_cast<std::size_t>(s.joint)].child_link);
  return s;
}

TEST(JointDynamics, TheUrdfValuesReachTheModel) {
  auto model = loadUrdfString(jointDynamicsUrdf("revolute", 0.03, 0.02), "pendulum.urdf", ".", test::options());
  const Joint& j = model->joints[static_cast<std::size_t>(model->findJoint("j"))];
  EXPECT_DOUBLE_EQ(j.damping, 0.03);
  EXPECT_DOUBLE_EQ(j.friction, 0.02);
}

// Coulomb friction: gravity's 0.196 N m on the horizontal pendulum is held by 0.25 N m of joint
// friction and not by 0.15 N m, with and without collision geometry on the links.
TEST(JointDynamics, FrictionHoldsATorqueBelowItAndYieldsToOneAbove) {
  const double gravity_torque = 0.2 * 9.81 * 0.1;
  for (bool with_collision : {false, true})
    for (double friction : {0.25, 0.15}) {
      JointDynamicsScene s = jointDynamicsScene("revolute", 0.0, friction, true, with_collision);
      s.world->step(1000);
      const double fall = std::fabs(s.body->jointPosition(s.joint));
      if (friction > gravity_torque) EXPECT_LT(fall, 1e-3) << "friction " << friction << " N m let it turn";
      else EXPECT_GT(fall, 0.5) << "friction " << friction << " N m held it";
    }
}

// Bullet solves joint constraints only in the simulation island of a collider; a link without
// collision geometry (the pendulum here) still keeps its joint limit.
TEST(JointLimits, ALinkWithoutCollisionGeometryKeepsItsLimit) {
  for (bool with_collision : {false, true}) {
    JointDynamicsScene s = jointDynamicsScene("revolute", 0.0, 0.0, true, with_collision, 0.1);
    s.world->step(1000);
    EXPECT_NEAR(std::fabs(s.body->jointPosition(s.joint)), 0.1, 0.005) << "collision geometry " << with_collision;
  }
}

// The same on a slider along z: 0.2 kg weighs 1.96 N; 2.5 N of friction holds it, 1.5 N does not.
TEST(JointDynamics, PrismaticFrictionHoldsItsLoadBelowTheFrictionForce) {
  for (double friction : {2.5, 1.5}) {
    JointDynamicsScene s = jointDynamicsScene("prismatic", 0.0, friction, true);
    s.world->step(1000);
    const double fall = std::fabs(s.body->jointPosition(s.joint));
    if (friction > 0.2 * 9.81) EXPECT_LT(fall, 1e-4) << "friction " << friction << " N let it slide";
    else EXPECT_GT(fall, 0.1) << "friction " << friction << " N held it";
  }
}

// Viscous damping: a constant 0.05 N m against 0.1 N m s/rad settles at 0.5 rad/s; a free swing
// from 1 rad/s decays as exp(-d t / I), I = 0.2 * 0.1^2 + 1e-4 = 2.1e-3 kg m^2 about the joint.
TEST(JointDynamics, DampingGivesTheTerminalVelocityAndTheExponentialDecay) {
  {
    JointDynamicsScene s = jointDynamicsScene("revolute", 0.1, 0.0, false);
    for (int i = 0; i < 2000; ++i) {
      s.body->multibody().addJointTorque(s.link, 0.05);
      s.world->step();
    }
    EXPECT_NEAR(s.body->jointVelocity(s.joint), 0.5, 0.005);
  }
  {
    const double damping = 0.01, inertia = 2.1e-3;
    JointDynamicsScene s = jointDynamicsScene("revolute", damping, 0.0, false);
    s.body->multibody().setJointVel(s.link, 1.0);
    s.world->step(200);
    EXPECT_NEAR(s.body->jointVelocity(s.joint), std::exp(-damping * 0.2 / inertia), 0.01);
  }
}

// Damping far past what an explicit torque could integrate at this step (d dt / I = 4.8) brings
// the joint to rest without overshoot or growth, and under a torque it creeps at tau / d.
TEST(JointDynamics, DampingTooStiffForAnExplicitTorqueStaysStable) {
  JointDynamicsScene s = jointDynamicsScene("revolute", 10.0, 0.0, false);
  s.body->multibody().setJointVel(s.link, 1.0);
  double previous = 1.0;
  for (int i = 0; i < 100; ++i) {
    s.world->step();
    const double v = s.body->jointVelocity(s.joint);
    ASSERT_TRUE(std::isfinite(v));
    EXPECT_GE(v, -1e-9) << "overshoot at step " << i;
    EXPECT_LE(v, previous + 1e-12) << "grew at step " << i;
    previous = v;
  }
  EXPECT_LT(previous, 1e-6);
  for (int i = 0; i < 500; ++i) {
    s.body->multibody().addJointTorque(s.link, 0.5);
    s.world->step();
  }
  EXPECT_NEAR(s.body->jointVelocity(s.joint), 0.05, 0.005);
}

// Models without <dynamics> get no resistance: the pendulum swings freely.
TEST(JointDynamics, WithoutDynamicsTheJointIsFree) {
  JointDynamicsScene s = jointDynamicsScene("revolute", 0.0, 0.0, false);
  s.body->multibody().setJointVel(s.link, 1.0);
  s.world->step(200);
  EXPECT_NEAR(s.body->jointVelocity(s.joint), 1.0, 1e-9);
}

}  // namespace
}  // namespace grasplab

namespace grasplab {
namespace {

TEST(SelfCollision, RobotsAtRestTouchThemselvesNowhere) {
  const std::vector<double> palm_down{0, 0.85, 0, 2.05, 0, 0.241593, 0};
  for (const char* file : {"robots/wam7.urdf", "robots/bh280.urdf", "robots/wam7_bh280.urdf"}) {
    for (int config = 0; config < 2; ++config) {
      const auto model = test::load(file);
      World world(PhysicsSettings{}, test::options().materials);
      Body& b = world.addBody(model, btTransform::getIdentity(), BodyOptions{"robot", true, true});
      if (config == 1 && model->findJoint("wam_j1") >= 0)
        for (std::size_t k = 0; k < palm_down.size(); ++k) b.resetJointPosition("wam_j" + std::to_string(k + 1), palm_down[k]);
      world.step();
      for (const ContactPoint& c : world.contacts())
        ADD_FAILURE() << file << " config " << config << ": " << model->links[static_cast<std::size_t>(c.link_a)].name << " touches "
                      << model->links[static_cast<std::size_t>(c.link_b)].name << " (" << c.distance_m * 1e3 << " mm)";
    }
  }
}

}  // namespace
}  // namespace grasplab

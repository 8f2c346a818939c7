// URDF loading: our assets, a third-party-style description, and malformed input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include "grasplab/error.hpp"
#include "grasplab/world.hpp"
#include "test_support.hpp"

namespace grasplab {
namespace {

TEST(Assets, EveryAssetLoadsWithTheSpecifiedMassAndDof) {
  struct Expect {
    const char* file;
    double mass_kg;
    double tolerance_kg;
    int dof;
  };
  const double arm = 19.4595 + 9.97;  // moving links (reference) + base (EST)
  const double hand = 0.714 + 2 * 0.179 + 0.129;
  const Expect cases[] = {
      {"robots/wam7.urdf", arm, 1e-6, 7},
      {"robots/bh280.urdf", hand, 1e-6, 8},
      {"robots/wam7_bh280.urdf", arm + 0.136 + hand, 1e-6, 15},
      {"scenes/table.urdf", 20.0, 1e-9, 0},
      {"objects/pen.urdf", 0.012, 1e-12, 0},
      {"objects/marker.urdf", 0.016, 1e-12, 0},
      {"objects/screwdriver.urdf", 0.10, 1e-12, 0},
      {"objects/hammer.urdf", 0.665, 1e-12, 0},
      {"objects/maglite.urdf", 0.57, 1e-12, 0},
      {"objects/cellphone.urdf", 0.140, 1e-12, 0},
      {"objects/pipe.urdf", 0.50, 1e-12, 0},
      {"objects/shovel.urdf", 1.65, 1e-12, 0},
  };
  for (const Expect& e : cases) {
    const auto m = test::load(e.file);
    EXPECT_NEAR(m->totalMass(), e.mass_kg, e.tolerance_kg) << e.file;
    EXPECT_EQ(m->dof(), e.dof) << e.file;
    if (std::string(e.file).rfind("objects/", 0) == 0) {
      EXPECT_FALSE(m->natural_poses.empty()) << e.file;
    }
  }
  // The hand weighs about 1.2 kg (reference).
  EXPECT_NEAR(hand, 1.2, 0.01);
}

TEST(Assets, WamHandHasTheWristSensorAndCoupledFingers) {
  const auto m = test::load("robots/wam7_bh280.urdf");
  const int ft = m->findJoint("wrist_ft");
  ASSERT_GE(ft, 0);
  EXPECT_EQ(m->joints[static_cast<std::size_t>(ft)].type, JointType::Fixed);
  // The sensor body (136 g) hangs from the flange; wrist_ft joins it to the hand.
  EXPECT_EQ(m->links[static_cast<std::size_t>(m->joints[static_cast<std::size_t>(ft)].child_link)].name, "bh_base");
  EXPECT_NEAR(m->links[static_cast<std::size_t>(m->findLink("wam_ft_sensor"))].inertial.mass_kg, 0.136, 1e-12);
  EXPECT_EQ(m->independentDof(), 7 + 4);  // arm + spread + three inner joints
  for (int f = 1; f <= 3; ++f) {
    const Joint& outer = m->joints[static_cast<std::size_t>(m->findJoint("bh_finger" + std::to_string(f) + "_outer_joint"))];
    ASSERT_TRUE(outer.mimic.has_value());
    EXPECT_NEAR(outer.mimic->multiplier, 1.0 / 3.0, 1e-9);
  }
  EXPECT_GE(m->findFrame("wam_flange"), 0);
  EXPECT_GE(m->findFrame("bh_palm_surface"), 0);
}

TEST(Loader, InertiaIsDiagonalizedIntoAPrincipalFrame) {
  const std::string xml = R"(<robot name="r"><link name="a"><inertial><origin xyz="0.1 0 0" rpy="0 0 0.3"/>
    <mass value="2"/><inertia ixx="0.02" ixy="0.005" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial></link></robot>)";
  const auto m = loadUrdfString(xml, "inline", ".", test::options());
  const Inertial& in = m->links[0].inertial;
  EXPECT_NEAR(in.mass_kg, 2.0, 1e-15);
  EXPECT_NEAR(in.principal_frame.getOrigin().x(), 0.1, 1e-15);
  // The trace and determinant are invariant.
  const btVector3& p = in.principal_moments;
  EXPECT_NEAR(p.x() + p.y() + p.z(), 0.09, 1e-12);
  EXPECT_NEAR(p.x() * p.y() * p.z(), 0.04 * (0.02 * 0.03 - 0.005 * 0.005), 1e-12);
  EXPECT_GT(in.principal_frame.getBasis().determinant(), 0.0);
}

// ROS's convention: a massless `base_link` frame without geometry, the body welded to it. The root
// becomes the body (its mass, inertia, geometry and material at the joint's origin), the body's
// name a frame; the model and its fall equal those of the body alone placed at that origin.
TEST(Loader, AMasslessRootFrameWeldedToTheBodyIsTheBody) {
  const std::string body = R"(<link name="body"><contact><material name="rubber"/></contact>
      <inertial><origin xyz="0.01 0 0" rpy="0 0 0.2"/><mass value="0.2"/><inertia ixx="2e-5" iyy="3e-4" izz="3.1e-4" ixy="1e-6" ixz="0" iyz="0"/></inertial>
      <collision><origin xyz="0 0.003 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.014" length="0.17"/></geometry></collision></link>)";
  const auto alone = loadUrdfString("<robot name=\"alone\">" + body + "</robot>", "alone", ".", test::options());
  const auto welded = loadUrdfString(R"(<robot name="welded"><link name="base_link"/>
      <joint name="base_to_body" type="fixed"><parent link="base_link"/><child link="body"/><origin xyz="0.02 -0.01 0.03" rpy="0.1 0 0.3"/></joint>)" +
                                         body + "</robot>",
                                     "welded", ".", test::options());
  ASSERT_EQ(welded->links.size(), 1u);
  EXPECT_EQ(welded->links[0].name, "base_link");
  btMatrix3x3 rpy;
  rpy.setEulerZYX(0.1, 0.0, 0.3);  // URDF rpy: Rz(yaw) Ry(pitch) Rx(roll)
  const btTransform joint(rpy, btVector3(0.02, -0.01, 0.03));
  const int frame = welded->findFrame("body");
  ASSERT_GE(frame, 0);
  auto expectSame = [](const btTransform& a, const btTransform& b) {
    EXPECT_NEAR((a.getOrigin() - b.getOrigin()).length(), 0.0, 1e-12);
    EXPECT_NEAR(std::fabs(a.getRotation().dot(b.getRotation())), 1.0, 1e-12);
  };
  expectSame(welded->frames[static_cast<std::size_t>(frame)].in_link, joint);
  const Link& root = welded->links[0];
  const Link& one = alone->links[0];
  EXPECT_DOUBLE_EQ(root.inertial.mass_kg, one.inertial.mass_kg);
  EXPECT_NEAR((root.inertial.principal_moments - one.inertial.principal_moments).length(), 0.0, 1e-15);
  expectSame(root.inertial.principal_frame, joint * one.inertial.principal_frame);
  ASSERT_EQ(root.collisions.size(), 1u);
  expectSame(root.collisions[0].origin_in_link, joint * one.collisions[0].origin_in_link);
  EXPECT_EQ(root.contact_material, "rubber");
  EXPECT_DOUBLE_EQ(root.contact.lateral_friction, one.contact.lateral_friction);

  // Free bodies, 1 m apart: the welded one's `body` frame falls as the lone body does.
  World world(PhysicsSettings{}, test::options().materials);
  const btTransform place(btQuaternion(0.4, 0.2, 0.1), btVector3(0, 0, 1));
  const btTransform aside(btQuaternion::getIdentity(), btVector3(1, 0, 0));
  Body& a = world.addBody(alone, place, BodyOptions{"alone", false, false});
  Body& w = world.addBody(welded, aside * place * joint.inverse(), BodyOptions{"welded", false, false});
  world.step(500);
  expectSame(w.framePose("body"), aside * a.rootPose());
  EXPECT_LT(a.rootPose().getOrigin().z(), 0.0);  // it fell (1.2 m in 0.5 s)
}

TEST(Loader, ThirdPartyStyleDescriptionWithPackageUrisAndMillimetreMeshes) {
  UrdfLoadOptions opt = test::options();
  opt.packages.addDirectories({test::dataPath("data/packages")});
  const auto m = loadUrdfFile(test::dataPath("data/packages/acme_gripper_pkg/urdf/acme_gripper.urdf"), opt);
  EXPECT_EQ(m->name, "acme_gripper");
  EXPECT_NEAR(m->totalMass(), 0.5 + 0.1 + 0.1 + 0.05, 1e-12);
  EXPECT_EQ(m->dof(), 2);  // two prismatic fingers; the fixed sensor and tool frame add none
  EXPECT_EQ(m->independentDof(), 1);
  const Joint& right = m->joints[static_cast<std::size_t>(m->findJoint("right_finger_joint"))];
  ASSERT_TRUE(right.mimic.has_value());
  EXPECT_DOUBLE_EQ(right.mimic->multiplier, -1.0);
  EXPECT_DOUBLE_EQ(right.mimic->offset, 0.001);
  // Meshes in mm with scale 0.001: the STL palm block is 80 x 40 x 20 mm, the OBJ fingers 10 x 10
  // x 60 mm, and the DAE (Z_UP, <unit> millimetre, no scale) sensor a 30 mm cube raised 5 mm.
  auto extent = [](const CollisionShape& s) {
    btVector3 lo(1e9, 1e9, 1e9), hi(-1e9, -1e9, -1e9);
    for (const btVector3& p : s.hull_points) lo.setMin(p), hi.setMax(p);
    return std::make_pair(lo, hi);
  };
  const Link& palm = m->links[static_cast<std::size_t>(m->findLink("palm"))];
  ASSERT_EQ(palm.collisions.size(), 1u);
  EXPECT_EQ(palm.collisions[0].kind, ShapeKind::ConvexHull);
  const double margin = palm.collisions[0].margin_m;
  // btConvexHullComputer shrinks on an integer grid: sizes hold to about 0.01 mm.
  const double tol = 2e-5;
  auto [lo, hi] = extent(palm.collisions[0]);
  EXPECT_NEAR(hi.x() - lo.x() + 2 * margin, 0.080, tol);
  EXPECT_NEAR(hi.y() - lo.y() + 2 * margin, 0.040, tol);
  EXPECT_NEAR(hi.z() - lo.z() + 2 * margin, 0.020, tol);
  const Link& finger = m->links[static_cast<std::size_t>(m->findLink("left_finger"))];
  auto [flo, fhi] = extent(finger.collisions.at(0));
  EXPECT_NEAR(fhi.z() - flo.z() + 2 * finger.collisions[0].margin_m, 0.060, tol);
  const Link& sensor = m->links[static_cast<std::size_t>(m->findLink("sensor"))];
  auto [slo, shi] = extent(sensor.collisions.at(0));
  EXPECT_NEAR(shi.z() - slo.z() + 2 * sensor.collisions[0].margin_m, 0.030, tol);
  EXPECT_NEAR(slo.z() - sensor.collisions[0].margin_m, 0.005, tol) << "Collada Z_UP must stay z up";
  // Frames: the fingers sit 30 mm either side of the palm centre, 20 mm up; at zero the mimic
  // offset moves the right finger 1 mm in.
  World world(PhysicsSettings{}, opt.materials);
  Body& b = world.addBody(m, btTransform::getIdentity(), BodyOptions{"gripper", true, true});
  EXPECT_NEAR(b.framePose("left_finger").getOrigin().y(), 0.03, 1e-12);
  EXPECT_NEAR(b.framePose("right_finger").getOrigin().y(), -0.029, 1e-12);
  EXPECT_NEAR(b.framePose("tool_frame").getOrigin().z(), 0.1, 1e-12);
  // The mimic coupling: right = -left + 0.001.
  b.resetJointPosition("left_finger_joint", 0.01);
  EXPECT_NEAR(b.jointPosition(m->findJoint("right_finger_joint")), -0.009, 1e-12);
}

// A scanned-style mesh (a 2.2 x 2.2 x 3.5 cm-semi-axis egg, 20,200 vertices, every one on the
// hull) keeps a collision hull of at most max_hull_vertices that still reaches the surface.
TEST(Loader, ADenseMeshKeepsABoundedHullThatReachesItsSurface) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / "grasplab_dense_mesh";
  fs::create_directories(dir);
  const double a = 0.035, b = 0.022;
  {
    test::writeEggObj((dir / "egg.obj").string(), a, b);
    std::ofstream urdf(dir / "egg.urdf");
    urdf << R"(<robot name="egg"><link name="egg"><inertial><mass value="0.06"/>
<inertia ixx="1.16e-5" ixy="0" ixz="0" iyy="2.05e-5" iyz="0" izz="2.05e-5"/></inertial>
<collision><geometry><mesh filename="egg.obj"/></geometry></collision></link></robot>)";
  }
  const auto m = loadUrdfFile((dir / "egg.urdf").string(), test::options());
  const CollisionShape& hull = m->links.front().collisions.at(0);
  EXPECT_LE(hull.hull_points.size(), test::options().max_hull_vertices);
  EXPECT_GE(hull.hull_points.size(), test::options().max_hull_vertices / 2);
  // The surface (shrunk hull + margin) along the axes and 24 directions between: inside the
  // ellipsoid, and within 0.5 mm of it.
  for (int k = 0; k < 27; ++k) {
    const btVector3 d = k < 3 ? btVector3(k == 0, k == 1, k == 2)
                              : btVector3(std::cos(0.7 * k), std::sin(0.7 * k) * std::cos(1.3 * k), std::sin(0.7 * k) * std::sin(1.3 * k)).normalized();
    double reach = -1.0;
    for (const btVector3& p : hull.hull_points) reach = std::max<double>(reach, p.dot(d));
    reach += hull.margin_m;
    const double exact = std::sqrt(a * a * d.x() * d.x() + b * b * (d.y() * d.y() + d.z() * d.z()));  // the support of the ellipsoid
    EXPECT_LT(reach, exact + 2e-5) << k;
    EXPECT_GT(reach, exact - 0.5e-3) << k;
  }
  fs::remove_all(dir);
}

// Every file under tests/bad_inputs/ states the element its error must name on its first line:
// <!-- expect: TEXT -->. Loading must throw InputError naming the file, a line, and TEXT.
TEST(BadInputs, EachIsAnInputErrorNamingFileAndElement) {
  namespace fs = std::filesystem;
  int count = 0;
  for (const auto& entry : fs::directory_iterator(test::dataPath("bad_inputs"))) {
    if (entry.path().extension() != ".urdf") continue;
    std::ifstream in(entry.path());
    std::string first;
    std::getline(in, first);
    std::smatch match;
    ASSERT_TRUE(std::regex_search(first, match, std::regex("<!-- expect: (.*) -->"))) << entry.path();
    const std::string expected = match[1];
    ++count;
    try {
      loadUrdfFile(entry.path().string(), test::options());
      ADD_FAILURE() << entry.path() << " loaded without error";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(entry.path().string()), std::string::npos) << what;
      EXPECT_NE(what.find(expected), std::string::npos) << entry.path().filename() << ": expected '" << expected << "' in: " << what;
    } catch (const std::exception& e) {
      ADD_FAILURE() << entry.path() << " threw a non-input error: " << e.what();
    }
  }
  EXPECT_GE(count, 10);
}

TEST(Materials, PairEntriesAndCombinationRule) {
  const MaterialTable& t = test::options().materials;
  EXPECT_DOUBLE_EQ(t.combine("rubber", "plastic").lateral_friction, 1.0);
  EXPECT_NEAR(t.combine("steel", "plastic").lateral_friction, std::sqrt(0.5 * 0.4), 1e-12);
  // A rubber pad's torsional friction holds against any material, with or without a pair entry.
  const double pad = t.material("rubber").spinning_friction;
  EXPECT_GT(pad, 0.0);
  EXPECT_DOUBLE_EQ(t.combine("rubber", "default").spinning_friction, pad);
  EXPECT_DOUBLE_EQ(t.combine("rubber", "plastic").spinning_friction, pad);
  EXPECT_LT(t.combine("rubber", "steel").spinning_friction, pad);  // the pair scales it by mu 0.75
  EXPECT_DOUBLE_EQ(t.combine("steel", "plastic").spinning_friction, 0.0);
  EXPECT_THROW(MaterialTable::load(test::dataPath("bad_inputs/materials_unknown_key.toml")), InputError);
}

// The text a resumed study compares: every material and pair, exact, and any change shows.
TEST(Materials, CanonicalTextListsEveryCoefficientExactly) {
  const MaterialTable& t = test::options().materials;
  const std::string text = t.canonicalText();
  for (const auto& [name, c] : t.materials()) EXPECT_NE(text.find("material " + name + ": "), std::string::npos) << name;
  EXPECT_NE(text.find("pair plastic rubber: lateral_friction=1 "), std::string::npos) << text;
  EXPECT_EQ(MaterialTable::load(test::assetPath("materials.toml")).canonicalText(), text);  // the same file, the same text
  MaterialTable nudged = t;
  ContactCoefficients rubber = nudged.material("rubber");
  rubber.contact_damping_nspm = std::nextafter(rubber.contact_damping_nspm, 1e9);  // one ulp
  nudged.setMaterial("rubber", rubber);
  EXPECT_NE(nudged.canonicalText(), text);
}

}  // namespace
}  // namespace grasplab

namespace grasplab {
namespace {

TEST(Materials, ExplicitContactValuesOverrideTheMaterial) {
  const std::string xml = R"(<robot name="r"><link name="a"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <contact><material name="rubber"/><lateral_friction value="0.9"/><rolling_friction value="0.002"/></contact>
    </link></robot>)";
  const auto m = loadUrdfString(xml, "inline", ".", test::options());
  EXPECT_EQ(m->links[0].contact_material, "rubber");
  EXPECT_DOUBLE_EQ(m->links[0].contact.lateral_friction, 0.9);
  EXPECT_DOUBLE_EQ(m->links[0].contact.rolling_friction, 0.002);
  EXPECT_DOUBLE_EQ(m->links[0].contact.spinning_friction, test::options().materials.material("rubber").spinning_friction);
}

}  // namespace
}  // namespace grasplab

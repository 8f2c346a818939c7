// Resting poses computed from collision geometry (resting_poses.hpp): against closed forms for
// a box, a cylinder and a sphere, against the natural poses the shipped objects declare, and in
// Bullet (an object put down in a computed pose stays there); the default grasp site of an
// object without one, and the computed top of a table that declares no support surface (scene.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>

#include "grasplab/resting_poses.hpp"
#include "grasplab/scene.hpp"
#include "grasplab/world.hpp"
#include "test_support.hpp"

namespace grasplab {
namespace {

std::shared_ptr<const RobotModel> fromXml(const std::string& name, const std::string& inertia, const std::string& collisions) {
  const std::string xml = "<robot name=\"" + name + "\"><link name=\"" + name + "\"><inertial>" + inertia +
                          "</inertial>" + collisions + "</link></robot>";
  return loadUrdfString(xml, name + ".urdf", ".", test::options());
}

std::shared_ptr<const RobotModel> box() {  // an eraser: 6 x 2.5 x 1.5 cm
  return fromXml("eraser", "<mass value=\"0.08\"/><inertia ixx=\"6e-6\" ixy=\"0\" ixz=\"0\" iyy=\"2.5e-5\" iyz=\"0\" izz=\"2.8e-5\"/>",
                 "<collision><geometry><box size=\"0.06 0.025 0.015\"/></geometry></collision>");
}

// The link z axis in the surface frame: which way the object's modelled "up" points at rest.
btVector3 linkUp(const NaturalPose& p) { return p.on_surface.getBasis().getColumn(2); }

TEST(RestingPoses, ABoxRestsOnEachPairOfFacesTheLargestMostLikely) {
  const std::vector<RestingPose> poses = computeRestingPoses(*box());
  ASSERT_EQ(poses.size(), 6u);
  double total = 0.0;
  for (const RestingPose& p : poses) total += p.probability;
  EXPECT_NEAR(total, 1.0, 1e-9);  // every direction ends on some face of a box
  // Largest faces first (height 7.5 mm), then the 6 x 1.5 sides (12.5 mm), then the ends (30 mm).
  const double heights[] = {0.0075, 0.0075, 0.0125, 0.0125, 0.030, 0.030};
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_NEAR(poses[k].com_height_m, heights[k], 1e-9) << k;
    EXPECT_NEAR(poses[k].pose.on_surface.getOrigin().z(), heights[k], 1e-9) << k;  // the link origin is the centre
    EXPECT_EQ(poses[k].pose.name, "rest_" + std::to_string(k));
  }
  EXPECT_NEAR(poses[0].probability, poses[1].probability, 1e-9);
  EXPECT_GT(poses[1].probability, poses[2].probability);
  EXPECT_GT(poses[3].probability, poses[4].probability);
  // The pose as modelled (z up) before its upside-down twin.
  EXPECT_NEAR(linkUp(poses[0].pose).z(), 1.0, 1e-12);
  EXPECT_NEAR(linkUp(poses[1].pose).z(), -1.0, 1e-12);
  EXPECT_NEAR(poses[0].tipping_margin_m, 0.0125, 1e-9);  // to the nearer long edge
}

TEST(RestingPoses, ALyingCylinderIsOnePoseOnItsSideAtItsRadius) {
  // A 15 cm rod along x, radius 1 cm: every roll is the same rest; the ends are unlikely.
  const auto rod = fromXml("rod", "<mass value=\"0.1\"/><inertia ixx=\"5e-6\" ixy=\"0\" ixz=\"0\" iyy=\"1.9e-4\" iyz=\"0\" izz=\"1.9e-4\"/>",
                           "<collision><origin rpy=\"0 1.5707963267948966 0\"/><geometry><cylinder radius=\"0.01\" length=\"0.15\"/></geometry></collision>");
  const std::vector<RestingPose> poses = computeRestingPoses(*rod);
  ASSERT_GE(poses.size(), 1u);
  EXPECT_NEAR(poses[0].com_height_m, 0.01, 1e-9);
  EXPECT_GT(poses[0].probability, 0.9);
  EXPECT_LT(poses[0].pose.on_surface.getBasis().getColumn(0).z(), 1e-9);  // the axis horizontal
  EXPECT_NEAR(linkUp(poses[0].pose).z(), 1.0, 1e-9);                      // the roll as modelled
  for (std::size_t k = 1; k < poses.size(); ++k) EXPECT_NEAR(poses[k].com_height_m, 0.075, 1e-9) << "standing on an end";
}

TEST(RestingPoses, ASphereHasOneRestAtItsRadius) {
  const auto ball = fromXml("ball", "<mass value=\"0.06\"/><inertia ixx=\"1.5e-5\" ixy=\"0\" ixz=\"0\" iyy=\"1.5e-5\" iyz=\"0\" izz=\"1.5e-5\"/>",
                            "<collision><geometry><sphere radius=\"0.025\"/></geometry></collision>");
  const std::vector<RestingPose> poses = computeRestingPoses(*ball);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_NEAR(poses[0].probability, 1.0, 1e-9);
  EXPECT_NEAR(poses[0].com_height_m, 0.025, 1e-12);
  EXPECT_NEAR(linkUp(poses[0].pose).z(), 1.0, 1e-12);
}

TEST(RestingPoses, AnOffsetCentreOfMassFavoursTheFaceNearestIt) {
  // A 4 cm cube whose centre of mass sits 1 cm below its centre. From there the bottom face
  // subtends 3.71 sr of 4 pi (the closed form for a rectangle seen from above its centre), the
  // top 1.25 sr, each side the rest's quarter; the four sides, alike by symmetry and adjacent at
  // the same height, are one pose.
  const auto cube = fromXml("cube", "<origin xyz=\"0 0 -0.01\"/><mass value=\"0.1\"/><inertia ixx=\"2.7e-5\" ixy=\"0\" ixz=\"0\" iyy=\"2.7e-5\" iyz=\"0\" izz=\"2.7e-5\"/>",
                            "<collision><geometry><box size=\"0.04 0.04 0.04\"/></geometry></collision>");
  const std::vector<RestingPose> poses = computeRestingPoses(*cube);
  ASSERT_EQ(poses.size(), 3u);
  auto rectangle = [](double a, double b, double d) { return 4.0 * std::atan(a * b / (d * std::sqrt(a * a + b * b + d * d))); };
  const double bottom = rectangle(0.02, 0.02, 0.01) / (4.0 * M_PI), top = rectangle(0.02, 0.02, 0.03) / (4.0 * M_PI);
  EXPECT_NEAR(poses[0].com_height_m, 0.02, 1e-9);  // the sides
  EXPECT_NEAR(poses[0].probability, 1.0 - bottom - top, 1e-9);
  EXPECT_NEAR(poses[1].com_height_m, 0.01, 1e-9);  // the bottom
  EXPECT_NEAR(linkUp(poses[1].pose).z(), 1.0, 1e-12);
  EXPECT_NEAR(poses[1].probability, bottom, 1e-9);
  EXPECT_NEAR(poses[2].com_height_m, 0.03, 1e-9);  // the top
  EXPECT_NEAR(poses[2].probability, top, 1e-9);
}

TEST(RestingPoses, TheShippedObjectsDeclaredPosesAreAmongTheComputedOnes) {
  // scripts/gen_assets.py derives each declared pose from the object's exact geometry; the
  // computed ones come from sampled rims (48 per circle) and the meshes' hulls.
  for (const char* name : {"pen", "marker", "screwdriver", "hammer", "maglite", "cellphone", "pipe", "shovel"}) {
    SCOPED_TRACE(name);
    const auto model = test::load(std::string("objects/") + name + ".urdf");
    const std::vector<RestingPose> computed = computeRestingPoses(*model);
    ASSERT_FALSE(computed.empty());
    const NaturalPose& declared = model->natural_poses.front();
    double best_angle = M_PI, best_height = 1.0;
    for (const RestingPose& r : computed) {
      // Compare what yaw about the surface normal leaves alone: the link's axes' tilts and its height.
      double angle = 0.0;
      for (int axis = 0; axis < 3; ++axis)
        angle = std::max(angle, std::fabs(std::asin(std::clamp(r.pose.on_surface.getBasis().getColumn(axis).z(), -1.0, 1.0)) -
                                          std::asin(std::clamp(declared.on_surface.getBasis().getColumn(axis).z(), -1.0, 1.0))));
      if (angle < best_angle) best_angle = angle, best_height = std::fabs(r.pose.on_surface.getOrigin().z() - declared.on_surface.getOrigin().z());
    }
    EXPECT_LT(best_angle, 0.5e-3) << "rad";
    EXPECT_LT(best_height, 0.1e-3) << "m";
    EXPECT_GT(computed.front().probability, 0.4);
  }
}

TEST(RestingPoses, EveryComputedPoseIsAtRestOnTheTable) {
  // Put down in each computed pose (yaw 0.3 rad), an object stays put for 2 s in Bullet.
  std::vector<std::shared_ptr<const RobotModel>> objects = {box()};
  objects.push_back(fromXml("step", "<origin xyz=\"0 0 0.01\"/><mass value=\"0.1\"/><inertia ixx=\"2e-5\" ixy=\"0\" ixz=\"0\" iyy=\"6e-5\" iyz=\"0\" izz=\"6e-5\"/>",
                            "<collision><geometry><box size=\"0.08 0.04 0.01\"/></geometry></collision>"
                            "<collision><origin xyz=\"0 0 0.015\"/><geometry><box size=\"0.02 0.02 0.02\"/></geometry></collision>"));
  for (const char* name : {"hammer", "maglite", "cellphone", "screwdriver"}) objects.push_back(test::load(std::string("objects/") + name + ".urdf"));
  for (const auto& declared : objects) {
    auto model = std::make_shared<RobotModel>(*declared);
    model->natural_poses.clear();
    for (const RestingPose& r : computeRestingPoses(*declared)) model->natural_poses.push_back(r.pose);
    for (std::size_t k = 0; k < model->natural_poses.size(); ++k) {
      SCOPED_TRACE(model->name + " " + model->natural_poses[k].name);
      World world(PhysicsSettings{}, test::options().materials);
      Body& table = world.addBody(test::load("scenes/table.urdf"), btTransform::getIdentity(), BodyOptions{"table", true, false});
      btTransform surface = supportSurfaceFrame(table, 0);
      surface.setBasis(surface.getBasis() * btMatrix3x3(btQuaternion(btVector3(0, 0, 1), 0.3)));
      const btTransform rest = restingPose(*model, static_cast<int>(k), surface);
      Body& object = world.addBody(model, rest, BodyOptions{model->name, false, true});
      for (int i = 0; i < static_cast<int>(2.0 / world.settings().time_step_s); ++i) world.step();
      const btTransform end = object.rootPose();
      EXPECT_LT((end.getOrigin() - rest.getOrigin()).length(), 1e-3) << "m";
      EXPECT_LT((rest.getRotation().inverse() * end.getRotation()).getAngle(), 1.0 * M_PI / 180.0) << "rad";
    }
  }
}

TEST(DefaultGraspSite, IsAtTheCentreOfMassAlongTheLongAxis) {
  // The shipped objects without a <grasp_site> are modelled along x: their site keeps the link
  // frame's orientation exactly (so their trials are what they were before the rule).
  for (const char* name : {"pen", "marker", "screwdriver", "maglite", "cellphone", "pipe"}) {
    const auto model = test::load(std::string("objects/") + name + ".urdf");
    if (!model->grasp_sites.empty()) continue;
    const btTransform site = graspSiteInLink(*model);
    EXPECT_EQ(site.getRotation(), btQuaternion::getIdentity()) << name;
    EXPECT_EQ(site.getOrigin(), model->links.front().inertial.principal_frame.getOrigin()) << name;
  }
  // A bar modelled along y: grasped across its length, x along +-y.
  const auto bar = fromXml("bar", "<origin xyz=\"0 0.01 0\"/><mass value=\"0.1\"/><inertia ixx=\"1.9e-4\" ixy=\"0\" ixz=\"0\" iyy=\"5e-6\" iyz=\"0\" izz=\"1.9e-4\"/>",
                           "<collision><origin rpy=\"1.5707963267948966 0 0\"/><geometry><cylinder radius=\"0.01\" length=\"0.15\"/></geometry></collision>");
  const btTransform site = graspSiteInLink(*bar);
  EXPECT_NEAR(std::fabs(site.getBasis().getColumn(0).y()), 1.0, 1e-9);
  EXPECT_NEAR(site.getOrigin().y(), 0.01, 1e-12);
  // Two welded halves of a 10 x 2 x 2 cm, 0.2 kg bar, modelled along y from the first half's
  // centre: the composite inertia is the whole bar's (m (b^2 + c^2) / 12 about its axis, m (a^2 +
  // c^2) / 12 across), its centre of mass between the halves, and the site's x along the bar.
  const std::string half_inertia = "<mass value=\"0.1\"/><inertia ixx=\"2.4166666666666667e-5\" ixy=\"0\" ixz=\"0\" iyy=\"6.666666666666667e-6\" iyz=\"0\" izz=\"2.4166666666666667e-5\"/>";
  const auto halves = loadUrdfString(
      "<robot name=\"halves\"><link name=\"a\"><inertial>" + half_inertia + "</inertial><collision><geometry><box size=\"0.02 0.05 0.02\"/></geometry></collision></link>"
      "<link name=\"b\"><inertial>" + half_inertia + "</inertial><collision><geometry><box size=\"0.02 0.05 0.02\"/></geometry></collision></link>"
      "<joint name=\"weld\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/><origin xyz=\"0 0.05 0\"/></joint></robot>",
      "halves.urdf", ".", test::options());
  ASSERT_EQ(halves->links.size(), 2u);
  const Inertial whole = halves->compositeInertial();
  EXPECT_NEAR(whole.mass_kg, 0.2, 1e-12);
  EXPECT_NEAR(whole.principal_frame.getOrigin().y(), 0.025, 1e-12);
  btVector3 sorted = whole.principal_moments;
  std::array<double, 3> m{sorted.x(), sorted.y(), sorted.z()};
  std::sort(m.begin(), m.end());
  EXPECT_NEAR(m[0], 0.2 * (0.02 * 0.02 + 0.02 * 0.02) / 12.0, 1e-12);
  EXPECT_NEAR(m[1], 0.2 * (0.1 * 0.1 + 0.02 * 0.02) / 12.0, 1e-12);
  EXPECT_NEAR(m[2], m[1], 1e-12);
  const btTransform bar_site = graspSiteInLink(*halves);
  EXPECT_NEAR(bar_site.getOrigin().y(), 0.025, 1e-12);
  EXPECT_NEAR(std::fabs(bar_site.getBasis().getColumn(0).y()), 1.0, 1e-9);
  // No long axis (a sphere): the link frame.
  const auto ball = fromXml("ball", "<mass value=\"0.06\"/><inertia ixx=\"1.5e-5\" ixy=\"0\" ixz=\"0\" iyy=\"1.5e-5\" iyz=\"0\" izz=\"1.5e-5\"/>",
                            "<collision><geometry><sphere radius=\"0.025\"/></geometry></collision>");
  EXPECT_EQ(graspSiteInLink(*ball).getRotation(), btQuaternion::getIdentity());
}

// tests/data/tables/ros_table.urdf: a table as ROS packages describe one (a frame on the floor, a
// 1.2 x 0.8 x 0.04 m top 0.70 m up and 0.1 m along x, four legs, no GraspLab extensions), with
// its top's <geometry> replaced by `top_geometry` when given.
std::shared_ptr<const RobotModel> rosTable(const std::string& top_geometry = "") {
  std::ifstream file(test::dataPath("data/tables/ros_table.urdf"));
  std::string xml((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const std::string box = "<box size=\"1.2 0.8 0.04\"/></geometry></collision>";
  if (!top_geometry.empty()) xml.replace(xml.find(box), box.size(), top_geometry + "</geometry></collision>");
  return loadUrdfString(xml, "ros_table.urdf", ".", test::options());
}

TEST(TableTop, ATableWithoutASupportSurfaceHasTheTopOfItsGeometry) {
  const auto rectangular = rosTable();
  ASSERT_TRUE(rectangular->support_surfaces.empty());
  std::array<double, 2> extent{};
  const std::optional<SupportSurface> top = topSupportSurface(*rectangular, &extent);
  ASSERT_TRUE(top);
  EXPECT_EQ(top->link, rectangular->root_link);
  // The box's top face: 0.70 + 0.02 m up, centred over the top link's origin (0.1, 0), 1.2 x 0.8 m.
  EXPECT_NEAR(top->point.x(), 0.1, 1e-9);
  EXPECT_NEAR(top->point.y(), 0.0, 1e-9);
  EXPECT_NEAR(top->point.z(), 0.72, 1e-9);
  EXPECT_NEAR(top->normal.z(), 1.0, 1e-12);
  EXPECT_NEAR(extent[0], 1.2, 1e-9);
  EXPECT_NEAR(extent[1], 0.8, 1e-9);
  // A round top: its rim's points (48 around) span the diameter to within cos(3.75 deg).
  const auto round = rosTable("<cylinder radius=\"0.45\" length=\"0.04\"/>");
  const std::optional<SupportSurface> round_top = topSupportSurface(*round, &extent);
  ASSERT_TRUE(round_top);
  EXPECT_NEAR(round_top->point.z(), 0.72, 1e-9);
  EXPECT_NEAR(round_top->point.x(), 0.1, 1e-9);
  EXPECT_NEAR(extent[0], 0.9, 0.003);
  EXPECT_NEAR(extent[1], 0.9, 0.003);
  // The shipped table's computed top is the surface it declares.
  const auto shipped = test::load("scenes/table.urdf");
  ASSERT_EQ(shipped->support_surfaces.size(), 1u);
  const std::optional<SupportSurface> shipped_top = topSupportSurface(*shipped);
  ASSERT_TRUE(shipped_top);
  EXPECT_EQ(shipped_top->link, shipped->support_surfaces[0].link);
  EXPECT_NEAR((shipped_top->point - shipped->support_surfaces[0].point).length(), 0.0, 1e-9);
  EXPECT_NEAR(shipped_top->normal.dot(shipped->support_surfaces[0].normal), 1.0, 1e-12);
  // Nothing to stand on: no top.
  const auto bare = loadUrdfString("<robot name=\"bare\"><link name=\"a\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link></robot>",
                                   "bare.urdf", ".", test::options());
  EXPECT_FALSE(topSupportSurface(*bare));
}

}  // namespace
}  // namespace grasplab

// Mass properties of collision geometry (mass_properties.hpp): closed forms for boxes, cylinders,
// spheres and meshes, shapes combined, the checks of a declared inertia against the geometry
// (every shipped URDF passes them; an offset centre of mass, one at the body's edge, a
// placeholder inertia and a turned axis are each named), and the geometry's inertia in place of the declared one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "grasplab/mass_properties.hpp"
#include "test_support.hpp"

namespace grasplab {
namespace {

std::shared_ptr<const RobotModel> fromXml(const std::string& inertial, const std::string& collisions) {
  const std::string xml = "<robot name=\"probe\"><link name=\"body\"><inertial>" + inertial + "</inertial>" + collisions + "</link></robot>";
  return loadUrdfString(xml, "probe.urdf", ".", test::options());
}

// The principal moments in ascending order.
std::array<double, 3> sorted(const Inertial& in) {
  std::array<double, 3> m{in.principal_moments.x(), in.principal_moments.y(), in.principal_moments.z()};
  std::sort(m.begin(), m.end());
  return m;
}

const char* kBarInertial = "<mass value=\"0.08\"/><inertia ixx=\"6e-6\" ixy=\"0\" ixz=\"0\" iyy=\"2.5e-5\" iyz=\"0\" izz=\"2.8e-5\"/>";

TEST(MassProperties, PrimitivesMatchTheirClosedForms) {
  // A 6 x 2.5 x 1.5 cm box turned about z and moved: I = m (b^2 + c^2) / 12, ... about its centre.
  const auto box = fromXml(kBarInertial, "<collision><origin xyz=\"0.01 -0.02 0.03\" rpy=\"0 0 0.4\"/><geometry><box size=\"0.06 0.025 0.015\"/></geometry></collision>");
  const VolumeProperties v = linkVolume(box->links[0]);
  EXPECT_NEAR(v.volume_m3, 0.06 * 0.025 * 0.015, 1e-15);
  EXPECT_NEAR((v.centroid - btVector3(0.01, -0.02, 0.03)).length(), 0.0, 1e-15);
  const std::optional<Inertial> in = inertialFromGeometry(box->links[0], 0.08);
  ASSERT_TRUE(in);
  const double m = 0.08, a = 0.06, b = 0.025, c = 0.015;
  const std::array<double, 3> box_moments = sorted(*in);
  EXPECT_NEAR(box_moments[0], m * (b * b + c * c) / 12.0, 1e-12);
  EXPECT_NEAR(box_moments[1], m * (a * a + c * c) / 12.0, 1e-12);
  EXPECT_NEAR(box_moments[2], m * (a * a + b * b) / 12.0, 1e-12);
  // The long axis is the box's x turned by 0.4 rad about z.
  const btVector3 axis = in->principal_frame.getBasis().getColumn(in->leastMomentAxis());
  EXPECT_NEAR(std::fabs(axis.dot(btVector3(std::cos(0.4), std::sin(0.4), 0))), 1.0, 1e-12);

  // A cylinder, radius 1 cm, 15 cm long: m r^2 / 2 about its axis, m (3 r^2 + L^2) / 12 across.
  const auto rod = fromXml(kBarInertial, "<collision><geometry><cylinder radius=\"0.01\" length=\"0.15\"/></geometry></collision>");
  const std::array<double, 3> rod_moments = sorted(*inertialFromGeometry(rod->links[0], 0.1));
  EXPECT_NEAR(linkVolume(rod->links[0]).volume_m3, M_PI * 1e-4 * 0.15, 1e-15);
  EXPECT_NEAR(rod_moments[0], 0.1 * 1e-4 / 2.0, 1e-13);
  EXPECT_NEAR(rod_moments[1], 0.1 * (3e-4 + 0.0225) / 12.0, 1e-13);
  EXPECT_NEAR(rod_moments[2], rod_moments[1], 1e-13);

  // Two 1 cm spheres 3 cm either side of the origin: 2/5 m r^2 each, plus m d^2 across.
  const auto dumbbell = fromXml(kBarInertial,
                                "<collision><origin xyz=\"0.03 0 0\"/><geometry><sphere radius=\"0.01\"/></geometry></collision>"
                                "<collision><origin xyz=\"-0.03 0 0\"/><geometry><sphere radius=\"0.01\"/></geometry></collision>");
  const std::optional<Inertial> pair = inertialFromGeometry(dumbbell->links[0], 0.2);
  ASSERT_TRUE(pair);
  EXPECT_NEAR(pair->principal_frame.getOrigin().length(), 0.0, 1e-15);
  const std::array<double, 3> pair_moments = sorted(*pair);
  EXPECT_NEAR(pair_moments[0], 0.2 * 0.4 * 1e-4, 1e-13);
  EXPECT_NEAR(pair_moments[1], 0.2 * (0.4 * 1e-4 + 9e-4), 1e-13);
  EXPECT_NEAR(pair_moments[2], pair_moments[1], 1e-13);

  // No geometry: nothing to take the inertia from.
  const auto bare = fromXml(kBarInertial, "");
  EXPECT_FALSE(inertialFromGeometry(bare->links[0], 0.08));
  EXPECT_EQ(linkVolume(bare->links[0]).volume_m3, 0.0);
}

TEST(MassProperties, AMeshIsMeasuredAsTheSurfaceItWasBuiltFromNotItsShrunkHull) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / "grasplab_mesh_mass";
  fs::create_directories(dir);
  const double a = 0.035, b = 0.022;  // an egg: ellipsoid semi-axes (m), scanned as 20,200 vertices
  {
    std::ofstream cube(dir / "cube.obj");  // 4 cm, centred at (0.05, 0, 0.02) of its file's frame
    for (int k = 0; k < 8; ++k) cube << "v " << 0.05 + ((k & 1) ? 0.02 : -0.02) << ' ' << ((k & 2) ? 0.02 : -0.02) << ' ' << 0.02 + ((k & 4) ? 0.02 : -0.02) << '\n';
    cube << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
    test::writeEggObj((dir / "egg.obj").string(), a, b);
    for (const char* name : {"cube", "egg"}) {
      std::ofstream urdf(dir / (std::string(name) + ".urdf"));
      urdf << "<robot name=\"" << name << "\"><link name=\"" << name << "\"><inertial>" << kBarInertial
           << "</inertial><collision><geometry><mesh filename=\"" << name << ".obj\"/></geometry></collision></link></robot>";
    }
  }
  const auto cube = loadUrdfFile((dir / "cube.urdf").string(), test::options());
  const CollisionShape& hull = cube->links[0].collisions.at(0);
  ASSERT_GT(hull.margin_m, 0.0);  // stored shrunk: its points span 4 cm - 2 margins
  // To 0.05% (Bullet's hull computer rounds the shrunk points to its integer grid: microns);
  // the shrunk hull itself is 2 margins (2 mm) shorter on each side, 14% less volume.
  const VolumeProperties v = linkVolume(cube->links[0]);
  EXPECT_NEAR(v.volume_m3 / 6.4e-5, 1.0, 5e-4);
  EXPECT_NEAR((v.centroid - btVector3(0.05, 0, 0.02)).length(), 0.0, 1e-6);
  const std::array<double, 3> cube_moments = sorted(*inertialFromGeometry(cube->links[0], 0.5));
  for (double moment : cube_moments) EXPECT_NEAR(moment / (0.5 * 0.04 * 0.04 / 6.0), 1.0, 5e-4);

  // The egg's 256-vertex resampled hull: within 3% of the ellipsoid (a polyhedron inside it).
  const auto egg = loadUrdfFile((dir / "egg.urdf").string(), test::options());
  const double exact_volume = 4.0 / 3.0 * M_PI * a * b * b;
  const double volume = linkVolume(egg->links[0]).volume_m3;
  EXPECT_LT(volume, exact_volume);
  EXPECT_GT(volume, 0.97 * exact_volume);
  const std::array<double, 3> egg_moments = sorted(*inertialFromGeometry(egg->links[0], 0.06));
  const double about_long = 0.06 * 2.0 * b * b / 5.0, across = 0.06 * (a * a + b * b) / 5.0;
  EXPECT_NEAR(egg_moments[0] / about_long, 1.0, 0.03);
  EXPECT_NEAR(egg_moments[1] / across, 1.0, 0.03);
  EXPECT_NEAR(egg_moments[2] / across, 1.0, 0.03);
  fs::remove_all(dir);
}

TEST(InertiaCheck, EveryShippedUrdfAgreesWithItsCollisionGeometry) {
  namespace fs = std::filesystem;
  int checked = 0;
  for (const char* folder : {"objects", "robots", "scenes"})
    for (const auto& entry : fs::directory_iterator(test::assetPath(folder)))
      if (entry.path().extension() == ".urdf") {
        const auto model = loadUrdfFile(entry.path().string(), test::options());
        const std::vector<std::string> concerns = checkInertia(*model);
        EXPECT_TRUE(concerns.empty()) << entry.path() << ": " << (concerns.empty() ? "" : concerns.front());
        ++checked;
      }
  EXPECT_GE(checked, 12);
}

TEST(InertiaCheck, NamesAnOffsetCentreOfMassOneAtTheEdgeAPlaceholderInertiaAndATurnedAxis) {
  const std::string bar = "<collision><geometry><box size=\"0.14 0.03 0.03\"/></geometry></collision>";
  // m = 0.12 kg: the bar's own moments are 1.8e-5 about x and 2.05e-4 across.
  const auto good = fromXml("<mass value=\"0.12\"/><inertia ixx=\"1.8e-5\" ixy=\"0\" ixz=\"0\" iyy=\"2.05e-4\" iyz=\"0\" izz=\"2.05e-4\"/>", bar);
  EXPECT_TRUE(checkInertia(*good).empty());

  // The centre of mass at the mesh file's origin, 10 cm from the body.
  const auto offset = fromXml("<origin xyz=\"0 0.1 0\"/><mass value=\"0.12\"/><inertia ixx=\"1.8e-5\" ixy=\"0\" ixz=\"0\" iyy=\"2.05e-4\" iyz=\"0\" izz=\"2.05e-4\"/>", bar);
  const std::vector<std::string> outside = checkInertia(*offset);
  ASSERT_EQ(outside.size(), 1u);
  EXPECT_NE(outside[0].find("link 'body'"), std::string::npos) << outside[0];
  EXPECT_NE(outside[0].find("85 mm outside"), std::string::npos) << outside[0];  // 0.1 - 0.015

  // At a corner of the box (a mesh file's origin at a corner of its bounding box): on the hull,
  // not outside it, and all the way out along the long axis.
  const auto cornered = fromXml("<origin xyz=\"0.07 0.015 -0.015\"/><mass value=\"0.12\"/><inertia ixx=\"1.8e-5\" ixy=\"0\" ixz=\"0\" iyy=\"2.05e-4\" iyz=\"0\" izz=\"2.05e-4\"/>", bar);
  const std::vector<std::string> edge = checkInertia(*cornered);
  ASSERT_EQ(edge.size(), 1u);
  EXPECT_NE(edge[0].find("lies 100% of the way from its collision geometry's centroid to its surface"), std::string::npos) << edge[0];
  // The shipped hammer's head puts its centre of mass 56% of the way out: no concern (above).

  // A placeholder: 1e-3 kg m^2 on every axis (50 to 56 times the bar's).
  const auto placeholder = fromXml("<mass value=\"0.12\"/><inertia ixx=\"1e-3\" ixy=\"0\" ixz=\"0\" iyy=\"1e-3\" iyz=\"0\" izz=\"1e-3\"/>", bar);
  const std::vector<std::string> placeholder_concerns = checkInertia(*placeholder);
  ASSERT_EQ(placeholder_concerns.size(), 1u);
  EXPECT_NE(placeholder_concerns[0].find("55.6 times larger"), std::string::npos) << placeholder_concerns[0];

  // The long axis declared along y for a bar along x.
  const auto turned = fromXml("<mass value=\"0.12\"/><inertia ixx=\"2.05e-4\" ixy=\"0\" ixz=\"0\" iyy=\"1.8e-5\" iyz=\"0\" izz=\"2.05e-4\"/>", bar);
  const std::vector<std::string> axis = checkInertia(*turned);
  ASSERT_EQ(axis.size(), 1u);
  EXPECT_NE(axis[0].find("lies 90 deg from"), std::string::npos) << axis[0];
}

TEST(InertiaCheck, FromGeometryKeepsTheMassAndTakesTheGeometrysCentreAndMoments) {
  const auto offset = fromXml("<origin xyz=\"0 0.1 0\"/><mass value=\"0.12\"/><inertia ixx=\"1e-3\" ixy=\"0\" ixz=\"0\" iyy=\"1e-3\" iyz=\"0\" izz=\"1e-3\"/>",
                              "<collision><origin xyz=\"0.02 0 0\"/><geometry><box size=\"0.14 0.03 0.03\"/></geometry></collision>");
  ASSERT_EQ(checkInertia(*offset).size(), 2u);
  const auto fixed = withInertiaFromGeometry(offset);
  ASSERT_NE(fixed, offset);
  const Inertial& in = fixed->links[0].inertial;
  EXPECT_EQ(in.mass_kg, 0.12);
  EXPECT_NEAR((in.principal_frame.getOrigin() - btVector3(0.02, 0, 0)).length(), 0.0, 1e-15);
  const std::array<double, 3> moments = sorted(in);
  EXPECT_NEAR(moments[0], 0.12 * 1.8e-3 / 12.0, 1e-12);
  EXPECT_NEAR(moments[2], 0.12 * (0.0196 + 9e-4) / 12.0, 1e-12);
  EXPECT_TRUE(checkInertia(*fixed).empty());
  // The model it came from is untouched (compiled models are shared).
  EXPECT_EQ(offset->links[0].inertial.principal_frame.getOrigin().y(), 0.1);
}

}  // namespace
}  // namespace grasplab

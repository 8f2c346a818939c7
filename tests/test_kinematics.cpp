// WAM forward kinematics of the loaded multibody against an independent Spong-DH computation;
// the launch's geometry on the support surface.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "grasplab/launch.hpp"
#include "grasplab/world.hpp"
#include "test_support.hpp"

namespace grasplab {
namespace {

struct Dh {
  double a, alpha, d, lower, upper;
};
// Barrett WAM User Manual, Table 5 (Spong DH) and Table 6 (limits).
const Dh kWam[7] = {{0, -M_PI / 2, 0, -2.6, 2.6},   {0, M_PI / 2, 0, -2.0, 2.0},     {0.045, -M_PI / 2, 0.55, -2.8, 2.8},
                    {-0.045, M_PI / 2, 0, -0.9, 3.1}, {0, -M_PI / 2, 0.3, -4.76, 1.24}, {0, M_PI / 2, 0, -1.6, 1.6},
                    {0, 0, 0.06, -3.0, 3.0}};
const double kShoulderHeight = 0.346;

btTransform dhOffset(const Dh& p) {
  // Tz(d) Tx(a) Rx(alpha)
  return btTransform(btQuaternion(btVector3(1, 0, 0), p.alpha), btVector3(p.a, 0, p.d));
}

// DH frame i (1..7) in the base frame for joint angles q.
btTransform dhFrame(const double* q, int i) {
  btTransform t(btQuaternion::getIdentity(), btVector3(0, 0, kShoulderHeight));
  for (int k = 0; k < i; ++k)
    t = t * btTransform(btQuaternion(btVector3(0, 0, 1), q[k]), btVector3(0, 0, 0)) * dhOffset(kWam[k]);
  return t;
}

// Deterministic uniform samples in [0, 1) (SplitMix64).
double uniform(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}

TEST(WamKinematics, MultibodyFramesMatchDhAtRandomConfigurations) {
  for (const char* file : {"robots/wam7.urdf", "robots/wam7_bh280.urdf"}) {
    const auto model = test::load(file);
    World world(PhysicsSettings{}, test::options().materials);
    const btTransform base(btQuaternion(btVector3(0, 0, 1), 0.7), btVector3(0.3, -0.2, 0.1));
    Body& arm = world.addBody(model, base, BodyOptions{"arm", true, false});
    std::uint64_t rng = 12345;
    double worst_pos = 0.0, worst_rot = 0.0;
    for (int sample = 0; sample < 100; ++sample) {
      double q[7];
      for (int k = 0; k < 7; ++k) {
        q[k] = kWam[k].lower + uniform(rng) * (kWam[k].upper - kWam[k].lower);
        arm.resetJointPosition("wam_j" + std::to_string(k + 1), q[k]);
      }
      for (int i = 1; i <= 7; ++i) {
        const btTransform expected = base * dhFrame(q, i);
        const btTransform got = arm.framePose("wam_link" + std::to_string(i)) * dhOffset(kWam[i - 1]);
        worst_pos = std::max(worst_pos, (expected.getOrigin() - got.getOrigin()).length());
        for (int r = 0; r < 3; ++r)
          worst_rot = std::max(worst_rot, (expected.getBasis()[r] - got.getBasis()[r]).length());
      }
      const btTransform flange = arm.framePose("wam_flange");
      const btTransform expected7 = base * dhFrame(q, 7);
      worst_pos = std::max(worst_pos, (expected7.getOrigin() - flange.getOrigin()).length());
    }
    EXPECT_LT(worst_pos, 1e-9) << file << ": worst position error " << worst_pos << " m";
    EXPECT_LT(worst_rot, 1e-9) << file << ": worst rotation-matrix row error " << worst_rot;
  }
}

TEST(HandKinematics, OpenFingersLieFlatAndNinetyDegreesPointAlongThePalmNormal) {
  const auto model = test::load("robots/bh280.urdf");
  World world(PhysicsSettings{}, test::options().materials);
  Body& hand = world.addBody(model, btTransform::getIdentity(), BodyOptions{"hand", true, true});
  // Fully open (all joints 0): fingers flat and radially outward, F3 on +y, F1 and F2 on -y.
  const btVector3 t1 = hand.framePose("bh_finger1_tip").getOrigin();
  const btVector3 t2 = hand.framePose("bh_finger2_tip").getOrigin();
  const btVector3 t3 = hand.framePose("bh_finger3_tip").getOrigin();
  EXPECT_GT(t3.y(), 0.12);
  EXPECT_LT(t1.y(), -0.12);
  EXPECT_NEAR(t1.x(), -t2.x(), 1e-12);
  EXPECT_NEAR(t1.y(), t2.y(), 1e-12);
  EXPECT_LT(t3.z(), 0.08 + 0.04) << "open fingers stay near the palm plane (only the 42 deg tip bend rises)";
  // At 90 deg the inner links point along the palm normal; the tips lean inward past it.
  for (int f = 1; f <= 3; ++f) hand.resetJointPosition("bh_finger" + std::to_string(f) + "_inner_joint", M_PI / 2);
  const btTransform inner3 = hand.framePose("bh_finger3_inner");
  EXPECT_NEAR(inner3.getBasis().getColumn(2).z(), 1.0, 1e-9) << "inner link along +z";
  EXPECT_GT(hand.framePose("bh_finger3_tip").getOrigin().z(), 0.08 + 0.07);
  EXPECT_LT(std::fabs(hand.framePose("bh_finger3_tip").getOrigin().y()), 0.01) << "the tip bends in over the palm centre";
}

// A perceived grasp frame off the true one by a known offset and turn, on a level and on a tilted
// support surface, with the true frame modelled along x, along y and tilted out of the surface:
// the error is the offset in the true frame's launch axes and the turn about the normal.
TEST(LaunchGeometry, TheGraspFrameErrorIsTheOffsetInTheTrueFramesLaunchAxes) {
  const btVector3 offset_in_surface(0.012, -0.007, 0.004);  // along, across, normal (m)
  const double turn = -0.15;                                  // rad about the normal
  for (double surface_tilt : {0.0, 0.3}) {
    const btQuaternion surface(btVector3(1, 1, 0).normalized(), surface_tilt);
    const btMatrix3x3 S(surface);
    const btVector3 n = S * btVector3(0, 0, 1);
    for (double yaw : {0.0, M_PI / 2, 2.5}) {
      for (double out_of_plane : {0.0, 0.4}) {
        // The true site: x turned by `yaw` in the surface, then pitched out of it (an object
        // resting tilted); its launch axes are its x projected on the surface and n x that.
        const btQuaternion in_plane = surface * btQuaternion(btVector3(0, 0, 1), yaw);
        const btTransform true_site(in_plane * btQuaternion(btVector3(0, 1, 0), out_of_plane), btVector3(0.3, -0.1, 0.2));
        const btMatrix3x3 A(in_plane);  // columns: along, across, n
        const btTransform perceived(btQuaternion(n, turn) * true_site.getRotation(), true_site.getOrigin() + A * offset_in_surface);
        const GraspFrameError e = graspFrameError(true_site, perceived, n);
        EXPECT_NEAR(e.along_m, offset_in_surface.x(), 1e-12) << "tilt " << surface_tilt << " yaw " << yaw << " pitch " << out_of_plane;
        EXPECT_NEAR(e.across_m, offset_in_surface.y(), 1e-12) << "tilt " << surface_tilt << " yaw " << yaw << " pitch " << out_of_plane;
        EXPECT_NEAR(e.yaw_rad, turn, 1e-12) << "tilt " << surface_tilt << " yaw " << yaw << " pitch " << out_of_plane;
        // The launch takes the same axis for palm x.
        EXPECT_LT((palmXOnSurface(true_site.getBasis().getColumn(0), n) - A.getColumn(0)).length(), 1e-12);
      }
    }
  }
  // A site whose x is along the normal (an object standing on end) falls back as the launch does.
  const btTransform standing(btQuaternion(btVector3(0, 1, 0), -M_PI / 2), btVector3(0, 0, 0));
  const GraspFrameError up = graspFrameError(standing, btTransform(standing.getRotation(), btVector3(0.01, 0.02, 0)), btVector3(0, 0, 1));
  EXPECT_NEAR(up.along_m, 0.01, 1e-12);
  EXPECT_NEAR(up.across_m, 0.02, 1e-12);
  EXPECT_NEAR(up.yaw_rad, 0.0, 1e-12);
}

}  // namespace
}  // namespace grasplab

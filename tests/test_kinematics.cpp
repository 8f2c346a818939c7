// WAM forward kinematics of the loaded multibody against an independent Spong-DH computation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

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

}  // namespace
}  // namespace grasplab

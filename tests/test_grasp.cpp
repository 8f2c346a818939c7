// Landing -> grasp -> lift with exact pose knowledge, in Bullet. GraspLab does not yet grasp every
// object in assets/objects (see README, "Where GraspLab falls short"); this suite asserts the ones
// it does, so that a regression shows, and records the others' outcomes.
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <gtest/gtest.h>

#include "scene_support.hpp"

namespace grasplab {
namespace {

struct PipelineResult {
  std::string landing, grasp, lift;
  double rise_m = 0.0;        // object COM rise, ground truth
  double peak_force_n = 0.0;  // fingertip normal force during the grasp, ground truth
};

PipelineResult pickUp(const std::string& object, const std::string& mode) {
  test::TableScene scene({}, object);
  scene.session->setPreshape(HandPreshape{0.0, {1.0, 1.0, 1.0}});  // the cup, for every object
  const btVector3 com = scene.object->multibody().getBasePos();
  std::string why;
  EXPECT_TRUE(scene.launch(btVector3(com.x(), com.y(), 0.0), 0.0, btQuaternion::getIdentity(), 0.03, &why)) << why;
  for (int i = 0; i < 100; ++i) scene.session->advance();
  const double z0 = scene.object->multibody().getBasePos().z();
  PipelineResult r;
  auto landing = test::makePrimitive("compliant_landing");
  r.landing = runPrimitive(*scene.session, *landing, 15.0).outcome;
  if (r.landing != "succeeded") return r;
  auto grasp = test::makePrimitive("compliant_grasp", {{"mode", ParameterValue::of(mode)}});
  r.grasp = runPrimitive(*scene.session, *grasp, 15.0, [&](const grasplab_sensor_frame&, const PrimitiveStep&) {
              r.peak_force_n = std::max(r.peak_force_n, scene.peakFingerForce());
            }).outcome;
  if (r.grasp != "succeeded") return r;
  auto lift = test::makePrimitive("lift_transport");
  r.lift = runPrimitive(*scene.session, *lift, 20.0).outcome;
  r.rise_m = scene.object->multibody().getBasePos().z() - z0;
  return r;
}

class PinchAndLift : public ::testing::TestWithParam<const char*> {};

TEST_P(PinchAndLift, TheObjectRisesWithTheHand) {
  const PipelineResult r = pickUp(GetParam(), "pinch");
  EXPECT_EQ(r.landing, "succeeded");
  EXPECT_EQ(r.grasp, "succeeded");
  EXPECT_EQ(r.lift, "succeeded");
  EXPECT_GE(r.rise_m, 0.10) << GetParam() << " rose " << r.rise_m << " m";
}

INSTANTIATE_TEST_SUITE_P(ObjectsGraspedToday, PinchAndLift, ::testing::Values("maglite", "cellphone", "marker"),
                         [](const ::testing::TestParamInfo<const char*>& info) { return std::string(info.param); });

}  // namespace
}  // namespace grasplab

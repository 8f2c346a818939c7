// Loads the installed WAM + hand and a pen, steps a world, and checks the pen rests.
#include <grasplab/assets.hpp>
#include <grasplab/scene.hpp>
#include <grasplab/urdf_loader.hpp>
#include <grasplab/version.hpp>
#include <grasplab/world.hpp>
#include <iostream>

int main(int argc, char** argv) {
  if (argc < 2) return 1;
  const std::string assets = argv[1];
  const grasplab::UrdfLoadOptions options = grasplab::defaultLoadOptions(assets);
  auto robot = grasplab::loadUrdfFile(assets + "/robots/wam7_bh280.urdf", options);
  auto table = grasplab::loadUrdfFile(assets + "/scenes/table.urdf", options);
  auto pen = grasplab::loadUrdfFile(assets + "/objects/pen.urdf", options);
  grasplab::World world({}, options.materials);
  grasplab::Body& t = world.addBody(table, btTransform::getIdentity(), {"table", true, false});
  world.addBody(robot, btTransform(btQuaternion::getIdentity(), btVector3(-0.9, 0, 0)), {"arm", true, false});
  grasplab::Body& p = world.addBody(pen, grasplab::restingPose(*pen, 0, grasplab::supportSurfaceFrame(t, 0)), {"pen", false, true});
  const double z0 = p.rootPose().getOrigin().z();
  world.step(200);
  const double dz = p.rootPose().getOrigin().z() - z0;
  std::cout << "grasplab " << grasplab::kVersion << ": " << robot->dof() << " dof, pen moved " << dz << " m\n";
  return (robot->dof() == 15 && std::abs(dz) < 1e-3) ? 0 : 1;
}

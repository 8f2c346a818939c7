// grasplab smoke: every object in the asset set dropped from 10 cm onto the table; reports how
// each one settles. A quick check that the installation simulates sensibly.
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "grasplab/assets.hpp"
#include "grasplab/resting_poses.hpp"
#include "grasplab/scene.hpp"
#include "grasplab/urdf_loader.hpp"
#include "grasplab/world.hpp"

namespace grasplab::cli {

Action addSmoke(CLI::App& app, const CommonOptions& common) {
  auto seconds = std::make_shared<double>(1.0);
  app.add_option("--seconds", *seconds, "simulated time per drop, s")->check(CLI::Range(0.01, 60.0));
  return [seconds, &common]() {
    namespace fs = std::filesystem;
    const std::string assets = assetDirectory(common);
    const UrdfLoadOptions options = defaultLoadOptions(assets, common.package_path);
    const auto table = loadUrdfFile((fs::path(assets) / "scenes" / "table.urdf").string(), options);
    std::vector<fs::path> objects;
    for (const auto& entry : fs::directory_iterator(fs::path(assets) / "objects"))
      if (entry.path().extension() == ".urdf") objects.push_back(entry.path());
    std::sort(objects.begin(), objects.end());
    std::cout << std::left << std::setw(14) << "object" << std::right << std::setw(12) << "settle z m" << std::setw(14)
              << "max speed m/s" << std::setw(16) << "penetration mm" << '\n';
    int failures = 0;
    for (const fs::path& path : objects) {
      const auto object = withRestingPoses(loadUrdfFile(path.string(), options));
      if (object->natural_poses.empty()) {
        std::cout << std::left << std::setw(14) << object->name << "  skipped: no natural pose and no collision geometry to rest on\n";
        continue;
      }
      World world(PhysicsSettings{}, options.materials);
      world.addBody(table, btTransform::getIdentity(), BodyOptions{"table", true, false});
      const btTransform rest = restingPose(*object, 0, btTransform::getIdentity());
      btTransform start = rest;
      start.getOrigin() += btVector3(0, 0, 0.10);
      Body& body = world.addBody(object, start, BodyOptions{object->name, false, true});
      const int steps = static_cast<int>(*seconds / world.settings().time_step_s);
      world.step(steps);
      double penetration = 0.0;
      for (const ContactPoint& c : world.contacts()) penetration = std::max(penetration, -c.distance_m);
      const double z = body.rootPose().getOrigin().z();
      const double speed = body.rootLinearVelocity().length();
      const bool ok = std::isfinite(z) && z > -0.01 && speed < 0.05 && penetration < 0.002;
      failures += ok ? 0 : 1;
      std::cout << std::left << std::setw(14) << object->name << std::right << std::fixed << std::setprecision(4)
                << std::setw(12) << z << std::setw(14) << speed << std::setw(16) << penetration * 1000.0
                << (ok ? "" : "   NOT SETTLED") << '\n';
    }
    return failures == 0 ? 0 : 1;
  };
}

}  // namespace grasplab::cli

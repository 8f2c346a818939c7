// Shared helpers for GraspLab's tests: asset paths and loaders.
#pragma once

#include <memory>
#include <string>

#include "grasplab/assets.hpp"
#include "grasplab/urdf_loader.hpp"

namespace grasplab::test {

inline std::string assetPath(const std::string& relative) { return std::string(GRASPLAB_TEST_ASSETS) + "/" + relative; }
inline std::string dataPath(const std::string& relative) { return std::string(GRASPLAB_TEST_DATA) + "/" + relative; }

inline const UrdfLoadOptions& options() {
  static const UrdfLoadOptions o = defaultLoadOptions(GRASPLAB_TEST_ASSETS);
  return o;
}

inline std::shared_ptr<const RobotModel> load(const std::string& relative_asset) {
  return loadUrdfFile(assetPath(relative_asset), options());
}

}  // namespace grasplab::test

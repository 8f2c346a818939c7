// Where GraspLab's own assets (robots, scenes, objects, materials.toml) are found.
#pragma once

#include <string>

#include "grasplab/materials.hpp"
#include "grasplab/urdf_loader.hpp"

namespace grasplab {

// The asset directory: $GRASPLAB_ASSETS if set, else PREFIX/share/grasplab/assets beside the
// running program's PREFIX/bin, else the source tree's assets/ (a build tree), else the install
// prefix configured at build time. Returns "" when none exists.
std::string defaultAssetDirectory();

// Load options with the asset directory's materials.toml and a package path made of
// `package_path` followed by $GRASPLAB_PACKAGE_PATH. Throws InputError for a bad materials file.
UrdfLoadOptions defaultLoadOptions(const std::string& asset_dir, const std::vector<std::string>& package_path = {});

}  // namespace grasplab

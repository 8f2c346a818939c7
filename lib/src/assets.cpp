#include "grasplab/assets.hpp"

#include <cstdlib>
#include <filesystem>

namespace grasplab {

std::string defaultAssetDirectory() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (const char* env = std::getenv("GRASPLAB_ASSETS"); env && *env) return env;
  // An installed program finds the assets beside it (PREFIX/bin -> PREFIX/share/grasplab/assets),
  // wherever the prefix was moved; a build tree uses the source tree's.
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "grasplab" / "assets";
    if (fs::is_directory(installed, ec)) return installed.string();
  }
  for (const char* dir : {GRASPLAB_SOURCE_ASSETS_DIR, GRASPLAB_INSTALL_ASSETS_DIR})
    if (fs::is_directory(dir, ec)) return dir;
  return "";
}

UrdfLoadOptions defaultLoadOptions(const std::string& asset_dir, const std::vector<std::string>& package_path) {
  UrdfLoadOptions options;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path materials = fs::path(asset_dir) / "materials.toml";
  if (!asset_dir.empty() && fs::is_regular_file(materials, ec)) options.materials = MaterialTable::load(materials.string());
  options.packages.addDirectories(package_path);
  if (const char* env = std::getenv("GRASPLAB_PACKAGE_PATH"); env && *env)
    options.packages.addDirectories(PackageResolver::splitPath(env));
  return options;
}

}  // namespace grasplab

// URDF -> RobotModel: urdfdom parses, assimp reads meshes, and GraspLab validates everything with
// file and line so that bad input is an InputError, never a crash.
//
// Supported: revolute, continuous, prismatic and fixed joints; box, cylinder, sphere and mesh
// (STL, OBJ, DAE; URDF scale; Collada unit and up axis) geometry; <mimic>; <contact> with a
// GraspLab material or PyBullet-style coefficients; a <grasplab> extension element holding
// <natural_pose>, <support_surface> and <disable_collisions>. Floating and planar joints are
// rejected.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "grasplab/materials.hpp"
#include "grasplab/model.hpp"

namespace grasplab {

// Resolves mesh URIs: relative paths (to the URDF's folder), file:// and package://NAME/...
// Each package-path directory holds package folders: a folder NAME/, or any folder whose
// package.xml names NAME (as ROS_PACKAGE_PATH does).
class PackageResolver {
 public:
  PackageResolver() = default;
  explicit PackageResolver(std::vector<std::string> package_path) : package_path_(std::move(package_path)) {}
  // Splits "DIR:DIR:..." (empty parts ignored).
  static std::vector<std::string> splitPath(const std::string& colon_separated);
  void addDirectories(const std::vector<std::string>& dirs);
  const std::vector<std::string>& directories() const { return package_path_; }
  // Returns the absolute file path, or "" with a reason in *why when it cannot be resolved.
  std::string resolve(const std::string& uri, const std::string& base_dir, std::string* why) const;

 private:
  std::string findPackage(const std::string& name) const;
  std::vector<std::string> package_path_;
};

struct UrdfLoadOptions {
  PackageResolver packages;
  MaterialTable materials;            // contact materials a <contact><material> may name
  double collision_margin_m = 0.001;  // m; hulls are shrunk by it (match PhysicsSettings)
  std::size_t max_mesh_vertices = 2'000'000;  // larger meshes are refused
  std::size_t max_hull_vertices = 256;  // a mesh part's hull keeps at most this many vertices (match PhysicsSettings)
  std::size_t max_file_bytes = 64u << 20;     // larger URDF or mesh files are refused
};

// Loads and validates a URDF file. Throws InputError with every problem found (file, line and
// the link or joint named).
std::shared_ptr<const RobotModel> loadUrdfFile(const std::string& path, const UrdfLoadOptions& options);

// Same, from a string; `source_name` is used in messages and `base_dir` resolves relative URIs.
std::shared_ptr<const RobotModel> loadUrdfString(const std::string& xml, const std::string& source_name,
                                                 const std::string& base_dir, const UrdfLoadOptions& options);

}  // namespace grasplab

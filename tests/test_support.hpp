// Shared helpers for GraspLab's tests: asset paths and loaders.
#pragma once

#include <cmath>
#include <fstream>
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

// Writes a scanned-looking ellipsoid (semi-axes a along x, b across; m) as an OBJ of 20,200
// vertices and 40,000 triangles: a dense mesh, as a scan's.
inline void writeEggObj(const std::string& path, double a, double b) {
  std::ofstream egg(path);
  const int nu = 200, nv = 100;
  for (int i = 0; i <= nv; ++i)
    for (int j = 0; j < nu; ++j) {
      const double th = M_PI * i / nv, ph = 2.0 * M_PI * j / nu;
      egg << "v " << a * std::cos(th) << ' ' << b * std::sin(th) * std::cos(ph) << ' ' << b * std::sin(th) * std::sin(ph) << '\n';
    }
  for (int i = 0; i < nv; ++i)
    for (int j = 0; j < nu; ++j) {
      const int p = i * nu + j + 1, q = i * nu + (j + 1) % nu + 1, r = p + nu, t = q + nu;
      egg << "f " << p << ' ' << r << ' ' << q << "\nf " << q << ' ' << r << ' ' << t << '\n';
    }
}

}  // namespace grasplab::test

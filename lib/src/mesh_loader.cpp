#include "mesh_loader.hpp"

#include <LinearMath/btConvexHullComputer.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <cctype>
#include <cmath>

namespace grasplab::detail {

namespace {

bool endsWithCaseless(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}

void collect(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent, const aiMatrix4x4& fix,
             const btVector3& scale, MeshParts& out) {
  const aiMatrix4x4 transform = parent * node.mTransformation;
  if (node.mNumMeshes > 0) {
    std::vector<btVector3> points;
    for (unsigned m = 0; m < node.mNumMeshes; ++m) {
      const aiMesh* mesh = scene.mMeshes[node.mMeshes[m]];
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D p = fix * (transform * mesh->mVertices[v]);
        points.emplace_back(p.x * scale.x(), p.y * scale.y(), p.z * scale.z());
      }
      out.vertex_count += mesh->mNumVertices;
    }
    if (!points.empty()) out.parts.push_back(std::move(points));
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) collect(scene, *node.mChildren[c], transform, fix, scale, out);
}

}  // namespace

bool loadMeshParts(const std::string& path, const btVector3& scale, std::size_t max_vertices, MeshParts& out,
                   std::string& error) {
  Assimp::Importer importer;
  // Keep only triangles' vertices; points and lines are no collision geometry.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_SortByPType |
                                                     aiProcess_ValidateDataStructure);
  if (!scene || !scene->mRootNode) {
    error = std::string("assimp could not read the mesh: ") + importer.GetErrorString();
    return false;
  }
  if (scene->mNumMeshes == 0) {
    error = "the mesh file holds no triangle meshes";
    return false;
  }
  std::size_t total = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) total += scene->mMeshes[m]->mNumVertices;
  if (total > max_vertices) {
    error = "the mesh has " + std::to_string(total) + " vertices, more than the limit of " +
            std::to_string(max_vertices);
    return false;
  }
  // assimp turns a Collada file's up axis into +y (its own convention); URDF is z up, so map
  // +y back to +z. The unit element arrives as a scale in the root transform.
  aiMatrix4x4 fix;  // identity
  if (endsWithCaseless(path, ".dae")) aiMatrix4x4::RotationX(static_cast<float>(M_PI / 2.0), fix);
  out = MeshParts{};
  collect(*scene, *scene->mRootNode, aiMatrix4x4(), fix, scale, out);
  for (const auto& part : out.parts)
    for (const btVector3& p : part)
      if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
        error = "the mesh has a vertex that is not a finite number";
        return false;
      }
  if (out.parts.empty()) {
    error = "the mesh file holds no vertices";
    return false;
  }
  return true;
}

namespace {

// Up to `count` hull vertices spread over every direction: each point of a Fibonacci sphere of
// directions picks the vertex farthest along it (the hull's extent there), duplicates dropped.
// Deterministic; a sampled hull lies inside the full one and reaches it in every sampled direction.
std::vector<btVector3> supportSubset(const btConvexHullComputer& hull, int count) {
  std::vector<char> taken(static_cast<std::size_t>(hull.vertices.size()), 0);
  std::vector<btVector3> out;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < count; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / count, r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const btVector3 d(r * std::cos(golden * k), r * std::sin(golden * k), z);
    int best = 0;
    for (int i = 1; i < hull.vertices.size(); ++i)
      if (hull.vertices[i].dot(d) > hull.vertices[best].dot(d)) best = i;
    if (!taken[static_cast<std::size_t>(best)]) taken[static_cast<std::size_t>(best)] = 1, out.push_back(hull.vertices[best]);
  }
  return out;
}

}  // namespace

double computeHull(btConvexHullComputer& hull, const std::vector<btVector3>& points, double shrink, double shrink_clamp) {
  std::vector<double> coords;
  coords.reserve(points.size() * 3);
  for (const btVector3& p : points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});
  return hull.compute(coords.data(), 3 * sizeof(double), static_cast<int>(points.size()), shrink, shrink_clamp);
}

std::vector<std::vector<int>> hullFaceEdges(const btConvexHullComputer& hull) {
  std::vector<std::vector<int>> faces(static_cast<std::size_t>(hull.faces.size()));
  for (int f = 0; f < hull.faces.size(); ++f) {
    const btConvexHullComputer::Edge* start = &hull.edges[hull.faces[f]];
    const btConvexHullComputer::Edge* e = start;
    do {
      faces[static_cast<std::size_t>(f)].push_back(static_cast<int>(e - &hull.edges[0]));
      e = e->getNextEdgeOfFace();
    } while (e != start && faces[static_cast<std::size_t>(f)].size() <= static_cast<std::size_t>(hull.vertices.size()));
  }
  return faces;
}

HullPolygons hullPolygons(const btConvexHullComputer& hull, const std::vector<btVector3>& points) {
  HullPolygons out;
  out.vertices.resize(static_cast<std::size_t>(hull.vertices.size()));
  for (int i = 0; i < hull.vertices.size(); ++i)
    out.vertices[static_cast<std::size_t>(i)] = points[static_cast<std::size_t>(hull.original_vertex_index[i])];
  btVector3 centre(0, 0, 0);
  for (const btVector3& v : out.vertices) centre += v;
  if (!out.vertices.empty()) centre /= static_cast<double>(out.vertices.size());
  out.edges = hullFaceEdges(hull);
  out.loops.resize(out.edges.size());
  out.newell.assign(out.edges.size(), btVector3(0, 0, 0));
  out.winding.assign(out.edges.size(), 1.0);
  for (std::size_t f = 0; f < out.edges.size(); ++f) {
    std::vector<int>& loop = out.loops[f];
    for (int e : out.edges[f]) loop.push_back(hull.edges[e].getSourceVertex());
    btVector3 centroid(0, 0, 0);
    for (std::size_t k = 0; k < loop.size(); ++k) {
      out.newell[f] += out.vertices[static_cast<std::size_t>(loop[k])].cross(out.vertices[static_cast<std::size_t>(loop[(k + 1) % loop.size()])]);
      centroid += out.vertices[static_cast<std::size_t>(loop[k])];
    }
    centroid /= static_cast<double>(loop.size());
    if (out.newell[f].dot(centroid - centre) < 0.0) out.newell[f] = -out.newell[f], out.winding[f] = -1.0;
  }
  return out;
}

bool shrunkConvexHull(const std::vector<btVector3>& points, double margin, std::size_t max_vertices,
                      std::vector<btVector3>& hull, double& applied_margin) {
  if (points.size() < 4) return false;
  const int budget = static_cast<int>(std::max<std::size_t>(max_vertices, 16));
  btConvexHullComputer computer;
  // First the plain hull, to see whether the points span a volume.
  computeHull(computer, points);
  if (computer.vertices.size() < 4 || computer.faces.size() < 4) return false;
  // A dense mesh (a scan: tens of thousands of hull vertices) would make every contact query scan
  // them all: its hull is resampled to its extreme points in `budget` directions, before and
  // after the shrink (a 2.2 cm egg scan: within 0.4 mm of it at 256; PhysicsSettings).
  const double shrink =
      computeHull(computer, computer.vertices.size() > budget ? supportSubset(computer, budget) : points, margin, 0.5);
  if (shrink < 0 || computer.vertices.size() < 4) return false;
  if (computer.vertices.size() > budget) {
    computeHull(computer, supportSubset(computer, budget));
    if (computer.vertices.size() < 4) return false;
  }
  applied_margin = shrink;
  hull.assign(computer.vertices.size(), btVector3(0, 0, 0));
  for (int i = 0; i < computer.vertices.size(); ++i) hull[static_cast<std::size_t>(i)] = computer.vertices[i];
  return true;
}

}  // namespace grasplab::detail

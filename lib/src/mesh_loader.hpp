// Private: mesh files -> point sets (one per part) through assimp.
#pragma once

#include <LinearMath/btConvexHullComputer.h>
#include <LinearMath/btVector3.h>

#include <string>
#include <vector>

namespace grasplab::detail {

struct MeshParts {
  std::vector<std::vector<btVector3>> parts;  // m after scale; one point set per node/part
  std::size_t vertex_count = 0;
};

// Reads a mesh (STL, OBJ, DAE, ...). Collada files have their unit applied and their up axis
// mapped to +z. `scale` multiplies every coordinate afterwards. Returns false with a reason.
bool loadMeshParts(const std::string& path, const btVector3& scale, std::size_t max_vertices, MeshParts& out,
                   std::string& error);

// Convex hull of a point set shrunk by up to `margin` (clamped to half the hull's inner radius so
// thin parts keep a body), with at most `max_vertices` vertices: a denser hull is first resampled
// to its extreme points in fewer directions. Returns false for degenerate (flat or too small) point sets.
bool shrunkConvexHull(const std::vector<btVector3>& points, double margin, std::size_t max_vertices,
                      std::vector<btVector3>& hull, double& applied_margin);

// btConvexHullComputer::compute on a point set (shrunk by `shrink`, clamped as in Bullet at
// `shrink_clamp` x the inner radius); returns the applied shrink (negative: empty).
double computeHull(btConvexHullComputer& hull, const std::vector<btVector3>& points, double shrink = 0.0,
                   double shrink_clamp = 0.0);

// Each hull face's edges (indices into hull.edges) in the face's own order, starting at the
// edge hull.faces[f] names; edge k runs from its source vertex to its target, the next edge's source.
std::vector<std::vector<int>> hullFaceEdges(const btConvexHullComputer& hull);

// A computed hull's polygons on the points it was computed from (`points`, as passed to
// computeHull; the hull's own vertices are rounded to its integer grid, which tilts the faces of
// a long object by microradians).
struct HullPolygons {
  std::vector<btVector3> vertices;          // hull vertex i at points[hull.original_vertex_index[i]]
  std::vector<std::vector<int>> edges;      // per face: hullFaceEdges
  std::vector<std::vector<int>> loops;      // per face: the source vertex of each of its edges
  std::vector<btVector3> newell;            // per face: Newell's vector turned outward (length: twice the area)
  std::vector<double> winding;              // per face: 1, or -1 where the loop turns clockwise seen from outside
};
HullPolygons hullPolygons(const btConvexHullComputer& hull, const std::vector<btVector3>& points);

}  // namespace grasplab::detail

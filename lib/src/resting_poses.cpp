#include "grasplab/resting_poses.hpp"

#include <LinearMath/btConvexHullComputer.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "mesh_loader.hpp"
#include "surface_points.hpp"

namespace grasplab {
namespace {

// Solid angle (sr) of the triangle (a, b, c) seen from the origin (Van Oosterom and Strackee 1983).
double solidAngle(const btVector3& a, const btVector3& b, const btVector3& c) {
  const double la = a.length(), lb = b.length(), lc = c.length();
  const double numerator = std::fabs(a.dot(b.cross(c)));
  const double denominator = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
  return 2.0 * std::atan2(numerator, denominator);
}

// A face of the hull as it rests: the hull's coplanar polygons merged (its exact arithmetic
// splits a flat cap of rounded samples into slivers a few microradians apart).
struct Face {
  btVector3 normal{0, 0, 1};   // outward, unit, link frame
  std::vector<int> neighbours; // the face across each boundary edge
  double height_m = 0.0;       // centre of mass above the face's plane
  double margin_m = 0.0;       // smallest signed distance of the centre of mass's projection inside the boundary
  int topples_to = -1;         // the face across the edge it lies furthest beyond (or nearest inside)
  double solid_angle = 0.0;    // sr, seen from the centre of mass
  bool stable = false;
};

int findRoot(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) i = parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
  return i;
}

}  // namespace

std::vector<RestingPose> computeRestingPoses(const RobotModel& object, const RestingPoseOptions& options) {
  const std::vector<btTransform> frames = object.linkFramesAtZero();
  const detail::SurfacePoints surface = detail::samplePoints(object, frames, options.curve_segments);
  if (surface.points.size() < 4) return {};
  btConvexHullComputer hull;
  detail::computeHull(hull, surface.points);
  if (hull.vertices.size() < 4 || hull.faces.size() < 4) return {};  // flat or degenerate: no faces to rest on

  const btVector3 com = object.compositeInertial().principal_frame.getOrigin();

  // The hull's polygons: vertex loops, the face each edge bounds, outward normals.
  const detail::HullPolygons polygons = detail::hullPolygons(hull, surface.points);
  const std::vector<btVector3>& vertex = polygons.vertices;
  const std::vector<std::vector<int>>& loop_edges = polygons.edges;
  const std::vector<std::vector<int>>& loops = polygons.loops;  // loops[f][k]: the source of loop_edges[f][k]
  const std::vector<btVector3>& newell = polygons.newell;
  // Newell's vector follows the loop's turn; `winding` makes the edge test inward-positive.
  const std::vector<double>& winding = polygons.winding;
  const int polygon_count = static_cast<int>(loop_edges.size());
  std::vector<int> polygon_of_edge(static_cast<std::size_t>(hull.edges.size()), -1);
  for (int f = 0; f < polygon_count; ++f)
    for (int e : loop_edges[static_cast<std::size_t>(f)]) polygon_of_edge[static_cast<std::size_t>(e)] = f;
  auto across = [&](int edge) {
    return polygon_of_edge[static_cast<std::size_t>(hull.edges[edge].getReverseEdge() - &hull.edges[0])];
  };

  // Coplanar neighbours (normals within about 1e-5 rad) are one face.
  std::vector<int> group(static_cast<std::size_t>(polygon_count));
  std::iota(group.begin(), group.end(), 0);
  for (int f = 0; f < polygon_count; ++f) {
    const btVector3& nf = newell[static_cast<std::size_t>(f)];
    if (nf.length2() < 1e-30) continue;
    for (int e : loop_edges[static_cast<std::size_t>(f)]) {
      const int g = across(e);
      if (g < 0) continue;
      const btVector3& ng = newell[static_cast<std::size_t>(g)];
      if (ng.length2() >= 1e-30 && nf.normalized().dot(ng.normalized()) > 1.0 - 1e-10)
        group[static_cast<std::size_t>(findRoot(group, f))] = findRoot(group, g);
    }
  }
  std::vector<int> face_of_polygon(static_cast<std::size_t>(polygon_count), -1);
  int face_count = 0;
  for (int f = 0; f < polygon_count; ++f) {
    const int root = findRoot(group, f);
    if (face_of_polygon[static_cast<std::size_t>(root)] < 0) face_of_polygon[static_cast<std::size_t>(root)] = face_count++;
    face_of_polygon[static_cast<std::size_t>(f)] = face_of_polygon[static_cast<std::size_t>(root)];
  }
  std::vector<Face> faces(static_cast<std::size_t>(face_count));
  std::vector<btVector3> summed(faces.size(), btVector3(0, 0, 0));
  for (int f = 0; f < polygon_count; ++f) summed[static_cast<std::size_t>(face_of_polygon[static_cast<std::size_t>(f)])] += newell[static_cast<std::size_t>(f)];
  for (int k = 0; k < face_count; ++k) {
    Face& face = faces[static_cast<std::size_t>(k)];
    face.normal = summed[static_cast<std::size_t>(k)].length2() > 1e-30 ? summed[static_cast<std::size_t>(k)].normalized() : btVector3(0, 0, 1);
    face.height_m = surface.support(face.normal) - com.dot(face.normal);
    face.margin_m = std::numeric_limits<double>::infinity();
  }
  for (int f = 0; f < polygon_count; ++f) {
    const std::size_t fi = static_cast<std::size_t>(f);
    Face& face = faces[static_cast<std::size_t>(face_of_polygon[fi])];
    const std::vector<int>& loop = loops[fi];
    for (std::size_t k = 1; k + 1 < loop.size(); ++k)
      face.solid_angle += solidAngle(vertex[static_cast<std::size_t>(loop[0])] - com, vertex[static_cast<std::size_t>(loop[k])] - com, vertex[static_cast<std::size_t>(loop[k + 1])] - com);
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const int other = across(loop_edges[fi][k]);
      const int other_face = other < 0 ? -1 : face_of_polygon[static_cast<std::size_t>(other)];
      if (other_face == face_of_polygon[fi]) continue;  // inside the merged face
      face.neighbours.push_back(other_face);
      const btVector3& a = vertex[static_cast<std::size_t>(loop[k])];
      const btVector3& b = vertex[static_cast<std::size_t>(loop[(k + 1) % loop.size()])];
      const double length = (b - a).length();
      if (length < 1e-12) continue;
      const double inside = winding[fi] * (b - a).cross(com - a).dot(face.normal) / length;
      if (inside < face.margin_m) face.margin_m = inside, face.topples_to = other_face;
    }
  }
  for (Face& face : faces) face.stable = face.margin_m > 1e-7 && face.height_m > 0.0;

  // The stable face each face's share of directions ends on: an unstable face topples over its
  // worst edge onto the face across it (the centre of mass falls with each step, so no cycle;
  // a numerically stuck walk gives its share to the lowest stable face).
  int lowest_stable = -1;
  for (int f = 0; f < face_count; ++f)
    if (faces[static_cast<std::size_t>(f)].stable &&
        (lowest_stable < 0 || faces[static_cast<std::size_t>(f)].height_m < faces[static_cast<std::size_t>(lowest_stable)].height_m))
      lowest_stable = f;
  if (lowest_stable < 0) return {};
  std::vector<double> share(static_cast<std::size_t>(face_count));
  for (int f = 0; f < face_count; ++f) {
    int at = f;
    for (int step = 0; step <= face_count && !faces[static_cast<std::size_t>(at)].stable; ++step) {
      const int next = faces[static_cast<std::size_t>(at)].topples_to;
      at = next < 0 ? lowest_stable : next;
    }
    if (!faces[static_cast<std::size_t>(at)].stable) at = lowest_stable;
    share[static_cast<std::size_t>(at)] += faces[static_cast<std::size_t>(f)].solid_angle;
  }

  // Stable faces joined by adjacent faces at the same height rest the same way (a curved side's
  // facets, with the slivers between them where the shapes' samples do not line up).
  std::vector<int> parent(static_cast<std::size_t>(face_count));
  std::iota(parent.begin(), parent.end(), 0);
  for (int f = 0; f < face_count; ++f) {
    const Face& face = faces[static_cast<std::size_t>(f)];
    for (int g : face.neighbours) {
      if (g < 0) continue;
      if (std::fabs(faces[static_cast<std::size_t>(g)].height_m - face.height_m) > options.same_height_m) continue;
      parent[static_cast<std::size_t>(findRoot(parent, f))] = findRoot(parent, g);
    }
  }
  struct Family {
    int representative = -1;
    double share = 0.0;
  };
  std::vector<Family> families(static_cast<std::size_t>(face_count));
  const btVector3 down(0, 0, -1);
  double total = 0.0;
  for (int f = 0; f < face_count; ++f) {
    total += share[static_cast<std::size_t>(f)];
    if (!faces[static_cast<std::size_t>(f)].stable) continue;
    Family& family = families[static_cast<std::size_t>(findRoot(parent, f))];
    family.share += share[static_cast<std::size_t>(f)];
    if (family.representative < 0 ||
        faces[static_cast<std::size_t>(f)].normal.dot(down) > faces[static_cast<std::size_t>(family.representative)].normal.dot(down) + 1e-12)
      family.representative = f;
  }
  std::vector<Family> kept;
  for (const Family& family : families)
    if (family.representative >= 0) kept.push_back(family);
  // The most likely first; poses as likely as each other (to rounding: a symmetric object's two
  // sides) by the smaller turn from the link frame as modelled, then the lower centre of mass.
  std::stable_sort(kept.begin(), kept.end(), [&](const Family& a, const Family& b) {
    if (std::fabs(a.share - b.share) > 1e-9 * total) return a.share > b.share;
    const Face& fa = faces[static_cast<std::size_t>(a.representative)];
    const Face& fb = faces[static_cast<std::size_t>(b.representative)];
    if (std::fabs(fa.normal.dot(down) - fb.normal.dot(down)) > 1e-9) return fa.normal.dot(down) > fb.normal.dot(down);
    return fa.height_m < fb.height_m;
  });

  std::vector<RestingPose> out;
  for (const Family& family : kept) {
    const double probability = total > 0.0 ? family.share / total : 0.0;
    if (!out.empty() && (probability < options.min_probability || static_cast<int>(out.size()) >= options.max_poses)) break;
    const Face& face = faces[static_cast<std::size_t>(family.representative)];
    // The rotation taking the face's outward normal to the surface frame's -z by the shortest arc.
    const double c = std::clamp(face.normal.dot(down), -1.0, 1.0);
    btQuaternion rotation = btQuaternion::getIdentity();
    if (c < 1.0 - 1e-12) {
      const btVector3 axis = face.normal.cross(down);
      rotation = axis.length2() > 1e-24 ? btQuaternion(axis.normalized(), std::acos(c)) : btQuaternion(btVector3(1, 0, 0), M_PI);
    }
    const btVector3 com_on_surface = btTransform(rotation) * com;
    RestingPose pose;
    pose.pose.name = "rest_" + std::to_string(out.size());
    pose.pose.on_surface = btTransform(rotation, btVector3(-com_on_surface.x(), -com_on_surface.y(), face.height_m - com_on_surface.z()));
    pose.probability = probability;
    pose.com_height_m = face.height_m;
    pose.tipping_margin_m = face.margin_m;
    out.push_back(pose);
  }
  return out;
}

std::shared_ptr<const RobotModel> withRestingPoses(std::shared_ptr<const RobotModel> object, std::vector<RestingPose>* computed) {
  if (!object || !object->natural_poses.empty()) return object;
  std::vector<RestingPose> poses = computeRestingPoses(*object);
  if (computed) *computed = poses;
  if (poses.empty()) return object;
  auto posed = std::make_shared<RobotModel>(*object);
  for (const RestingPose& r : poses) posed->natural_poses.push_back(r.pose);
  return posed;
}

}  // namespace grasplab

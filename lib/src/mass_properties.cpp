#include "grasplab/mass_properties.hpp"

#include <LinearMath/btConvexHullComputer.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "mesh_loader.hpp"
#include "surface_points.hpp"

namespace grasplab {
namespace {

const btMatrix3x3 kZero(0, 0, 0, 0, 0, 0, 0, 0, 0);

btMatrix3x3 outer(const btVector3& a, const btVector3& b) {
  return btMatrix3x3(a.x() * b.x(), a.x() * b.y(), a.x() * b.z(), a.y() * b.x(), a.y() * b.y(), a.y() * b.z(),
                     a.z() * b.x(), a.z() * b.y(), a.z() * b.z());
}

btMatrix3x3 diagonal(double x, double y, double z) { return btMatrix3x3(x, 0, 0, 0, y, 0, 0, 0, z); }

// The outward unit normals of a hull's faces and each face's vertex loop (counter-clockwise seen
// from outside), on the points as given; faces without area left out.
struct HullFaces {
  std::vector<btVector3> vertices;
  std::vector<std::vector<int>> loops;
  std::vector<btVector3> normals;
};

HullFaces hullFaces(const std::vector<btVector3>& points) {
  HullFaces out;
  btConvexHullComputer hull;
  detail::computeHull(hull, points);
  if (hull.vertices.size() < 4 || hull.faces.size() < 4) return out;
  detail::HullPolygons polygons = detail::hullPolygons(hull, points);
  out.vertices = std::move(polygons.vertices);
  for (std::size_t f = 0; f < polygons.loops.size(); ++f) {
    if (polygons.newell[f].length2() < 1e-36) continue;  // a sliver without area
    std::vector<int>& loop = polygons.loops[f];
    if (polygons.winding[f] < 0.0) std::reverse(loop.begin(), loop.end());
    out.loops.push_back(std::move(loop));
    out.normals.push_back(polygons.newell[f].normalized());
  }
  return out;
}

// A convex hull's volume properties (shape frame) with its faces pushed out by `margin`: each
// vertex moves to where the planes of the faces around it meet again (least squares where more
// than three meet).
VolumeProperties hullVolume(const std::vector<btVector3>& points, double margin) {
  HullFaces hull = hullFaces(points);
  VolumeProperties out;
  if (hull.loops.empty()) return out;
  if (margin > 0.0) {
    std::vector<std::vector<btVector3>> around(hull.vertices.size());
    for (std::size_t f = 0; f < hull.loops.size(); ++f)
      for (int v : hull.loops[f]) {
        std::vector<btVector3>& normals = around[static_cast<std::size_t>(v)];
        // Coplanar faces (a split polygon) count once.
        if (std::none_of(normals.begin(), normals.end(), [&](const btVector3& n) { return n.dot(hull.normals[f]) > 1.0 - 1e-9; }))
          normals.push_back(hull.normals[f]);
      }
    for (std::size_t v = 0; v < hull.vertices.size(); ++v) {
      btMatrix3x3 a = kZero;
      btVector3 b(0, 0, 0);
      for (const btVector3& n : around[v]) a = a + outer(n, n), b += n * margin;
      if (around[v].size() >= 3 && std::fabs(a.determinant()) > 1e-9) {
        hull.vertices[v] += a.inverse() * b;
      } else if (b.length2() > 0.0) {
        hull.vertices[v] += b.normalized() * margin;
      }
    }
  }
  btVector3 apex(0, 0, 0);
  for (const btVector3& v : hull.vertices) apex += v;
  apex /= static_cast<double>(hull.vertices.size());
  // Tetrahedra (apex, a, b, c) over each face's fan, moments about the apex: for a tetrahedron with
  // vertices p_i (relative), its first moment is V s / 4 and its second V (sum p_i p_i^T + s s^T) / 20, s = sum p_i.
  double volume = 0.0;
  btVector3 first(0, 0, 0);
  btMatrix3x3 second = kZero;
  for (const std::vector<int>& loop : hull.loops) {
    const btVector3 a = hull.vertices[static_cast<std::size_t>(loop[0])] - apex;
    for (std::size_t k = 1; k + 1 < loop.size(); ++k) {
      const btVector3 b = hull.vertices[static_cast<std::size_t>(loop[k])] - apex;
      const btVector3 c = hull.vertices[static_cast<std::size_t>(loop[k + 1])] - apex;
      const double v = a.dot(b.cross(c)) / 6.0;
      const btVector3 s = a + b + c;
      volume += v;
      first += s * (v / 4.0);
      second = second + (outer(a, a) + outer(b, b) + outer(c, c) + outer(s, s)) * (v / 20.0);
    }
  }
  if (volume <= 0.0) return out;
  const btVector3 d = first / volume;
  out.volume_m3 = volume;
  out.centroid = apex + d;
  out.second_moment_m5 = second - outer(d, d) * volume;
  return out;
}

// Shapes summed: volumes, the common centroid, second moments moved to it.
VolumeProperties combine(const std::vector<VolumeProperties>& parts) {
  VolumeProperties out;
  btVector3 weighted(0, 0, 0);
  for (const VolumeProperties& p : parts) out.volume_m3 += p.volume_m3, weighted += p.centroid * p.volume_m3;
  if (out.volume_m3 <= 0.0) return VolumeProperties{};
  out.centroid = weighted / out.volume_m3;
  for (const VolumeProperties& p : parts) {
    const btVector3 d = p.centroid - out.centroid;
    out.second_moment_m5 = out.second_moment_m5 + p.second_moment_m5 + outer(d, d) * p.volume_m3;
  }
  return out;
}

// The principal moments in ascending order and the axis of the least.
struct SortedMoments {
  double moment[3];
  btVector3 least_axis;
};

SortedMoments sortedMoments(const Inertial& in) {
  SortedMoments out;
  const btVector3& m = in.principal_moments;
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int a, int b) { return m[a] < m[b]; });
  for (int k = 0; k < 3; ++k) out.moment[k] = m[order[k]];
  out.least_axis = in.principal_frame.getBasis().getColumn(order[0]);
  return out;
}

std::string format(double value, int precision) {
  std::ostringstream s;
  s << std::setprecision(precision) << value;
  return s.str();
}

}  // namespace

btMatrix3x3 VolumeProperties::inertiaTensor(double mass_kg) const {
  if (volume_m3 <= 0.0) return kZero;
  const btMatrix3x3& c = second_moment_m5;
  const double trace = c[0][0] + c[1][1] + c[2][2];
  return (diagonal(trace, trace, trace) - c) * (mass_kg / volume_m3);
}

VolumeProperties shapeVolume(const CollisionShape& shape) {
  VolumeProperties local;
  switch (shape.kind) {
    case ShapeKind::Box: {
      const btVector3& s = shape.box_size;
      local.volume_m3 = s.x() * s.y() * s.z();
      local.second_moment_m5 = diagonal(s.x() * s.x(), s.y() * s.y(), s.z() * s.z()) * (local.volume_m3 / 12.0);
      break;
    }
    case ShapeKind::Cylinder: {
      const double r = shape.radius_m, l = shape.length_m;
      local.volume_m3 = M_PI * r * r * l;
      local.second_moment_m5 = diagonal(r * r / 4.0, r * r / 4.0, l * l / 12.0) * local.volume_m3;
      break;
    }
    case ShapeKind::Sphere: {
      const double r = shape.radius_m;
      local.volume_m3 = 4.0 / 3.0 * M_PI * r * r * r;
      local.second_moment_m5 = diagonal(1, 1, 1) * (local.volume_m3 * r * r / 5.0);
      break;
    }
    case ShapeKind::ConvexHull: local = hullVolume(shape.hull_points, shape.margin_m); break;
  }
  VolumeProperties out = local;
  const btMatrix3x3& r = shape.origin_in_link.getBasis();
  out.centroid = shape.origin_in_link * local.centroid;
  out.second_moment_m5 = r * local.second_moment_m5 * r.transpose();
  return out;
}

VolumeProperties linkVolume(const Link& link) {
  std::vector<VolumeProperties> parts;
  for (const CollisionShape& s : link.collisions) parts.push_back(shapeVolume(s));
  return combine(parts);
}

std::optional<Inertial> inertialFromGeometry(const Link& link, double mass_kg) {
  const VolumeProperties v = linkVolume(link);
  if (v.volume_m3 <= 0.0) return std::nullopt;
  return Inertial::fromTensor(mass_kg, v.centroid, v.inertiaTensor(mass_kg));
}

std::vector<std::string> checkInertia(const RobotModel& model, const InertiaCheckOptions& options) {
  std::vector<std::string> out;
  for (const Link& link : model.links) {
    if (link.inertial.mass_kg <= 0.0 || link.collisions.empty()) continue;
    const std::optional<Inertial> geometric = inertialFromGeometry(link, link.inertial.mass_kg);
    if (!geometric) continue;
    const std::string who = "link '" + link.name + "': ";
    const btVector3 com = link.inertial.principal_frame.getOrigin();

    // Outside the convex hull of the shapes: the largest distance beyond one of its face planes.
    detail::SurfacePoints surface;
    for (const CollisionShape& s : link.collisions) surface.addShape(s, s.origin_in_link, 32);
    const HullFaces hull = hullFaces(surface.points);
    double outside = 0.0;
    for (const btVector3& n : hull.normals) outside = std::max(outside, com.dot(n) - surface.support(n));
    if (outside > options.com_outside_m) {
      out.push_back(who + "its centre of mass lies " + format(1e3 * outside, 3) +
                    " mm outside the convex hull of its collision shapes (is the <inertial> origin, or the mesh, offset?)");
    } else {
      // At the edge of the body instead: how far out from the geometry's centroid toward its
      // surface, along each of the geometry's principal axes (a mesh file's origin at a corner of
      // its bounding box sits on the hull, 100%; the shipped hammer's heavy head puts it at 56%).
      const btVector3 centroid = geometric->principal_frame.getOrigin();
      double worst_share = 0.0;
      for (int k = 0; k < 3; ++k) {
        const btVector3 axis = geometric->principal_frame.getBasis().getColumn(k);
        const double along = (com - centroid).dot(axis);
        const btVector3 toward = along >= 0.0 ? axis : -axis;
        const double reach = surface.support(toward) - centroid.dot(toward);
        if (reach > 0.0) worst_share = std::max(worst_share, std::fabs(along) / reach);
      }
      if (worst_share > options.com_edge_share)
        out.push_back(who + "its centre of mass lies " + format(100.0 * worst_share, 3) +
                      "% of the way from its collision geometry's centroid to its surface (is the <inertial> origin at the mesh file's origin?)");
    }

    const SortedMoments declared = sortedMoments(link.inertial), shaped = sortedMoments(*geometric);
    double worst = 1.0;
    int worst_axis = 0;
    for (int k = 0; k < 3; ++k) {
      const double ratio = declared.moment[k] / shaped.moment[k];
      if (std::max(ratio, 1.0 / ratio) > std::max(worst, 1.0 / worst)) worst = ratio, worst_axis = k;
    }
    if (std::max(worst, 1.0 / worst) > options.moment_ratio) {
      out.push_back(who + "its principal moments (" + format(declared.moment[0], 3) + ", " + format(declared.moment[1], 3) + ", " +
                    format(declared.moment[2], 3) + ") kg m^2 are up to " + format(std::max(worst, 1.0 / worst), 3) + " times " +
                    (worst > 1.0 ? "larger" : "smaller") + " than its collision geometry's at uniform density and its mass (" +
                    format(shaped.moment[0], 3) + ", " + format(shaped.moment[1], 3) + ", " + format(shaped.moment[2], 3) +
                    "; moment " + std::to_string(worst_axis + 1) + " of 3, ascending): a placeholder, other units or another scale?");
    }

    const bool declared_long = declared.moment[0] < options.clear_long_axis * declared.moment[1];
    const bool shaped_long = shaped.moment[0] < options.clear_long_axis * shaped.moment[1];
    if (declared_long && shaped_long) {
      const double angle = std::acos(std::clamp<double>(std::fabs(declared.least_axis.normalized().dot(shaped.least_axis.normalized())), 0.0, 1.0));
      if (angle > options.axis_angle_rad)
        out.push_back(who + "its long axis (least principal moment) lies " + format(angle * 180.0 / M_PI, 3) +
                      " deg from its collision geometry's");
    }
  }
  return out;
}

std::shared_ptr<const RobotModel> withInertiaFromGeometry(std::shared_ptr<const RobotModel> model) {
  if (!model) return model;
  auto changed = std::make_shared<RobotModel>(*model);
  for (Link& link : changed->links) {
    if (link.inertial.mass_kg <= 0.0) continue;
    if (const std::optional<Inertial> geometric = inertialFromGeometry(link, link.inertial.mass_kg)) link.inertial = *geometric;
  }
  return changed;
}

}  // namespace grasplab

#include "surface_points.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace grasplab::detail {

double SurfacePoints::support(const btVector3& n) const {
  double best = -std::numeric_limits<double>::infinity();
  for (const auto& [s, t] : shapes) {
    const btVector3 local = t.getBasis().transpose() * n;  // n in the shape frame
    double reach = 0.0;
    switch (s->kind) {
      case ShapeKind::Box:
        reach = 0.5 * (std::fabs(local.x()) * s->box_size.x() + std::fabs(local.y()) * s->box_size.y() +
                       std::fabs(local.z()) * s->box_size.z());
        break;
      case ShapeKind::Cylinder:
        reach = s->radius_m * std::hypot(local.x(), local.y()) + 0.5 * s->length_m * std::fabs(local.z());
        break;
      case ShapeKind::Sphere: reach = s->radius_m; break;
      case ShapeKind::ConvexHull: {
        reach = -std::numeric_limits<double>::infinity();
        for (const btVector3& p : s->hull_points) reach = std::max<double>(reach, p.dot(local));
        reach += s->margin_m;
        break;
      }
    }
    best = std::max(best, t.getOrigin().dot(n) + reach);
  }
  return best;
}

void SurfacePoints::addShape(const CollisionShape& s, const btTransform& t, int segments) {
  const int n = std::max(8, segments);
  shapes.emplace_back(&s, t);
  switch (s.kind) {
    case ShapeKind::Box: {
      const btVector3 h = s.box_size * 0.5;
      for (int k = 0; k < 8; ++k)
        points.push_back(t * btVector3((k & 1) ? h.x() : -h.x(), (k & 2) ? h.y() : -h.y(), (k & 4) ? h.z() : -h.z()));
      break;
    }
    case ShapeKind::Cylinder:
      // Rim points half a segment off the shape's x axis, so that a side facet faces each of
      // the shape's -x, +-y, ... directions exactly (n divisible by 4).
      for (int k = 0; k < n; ++k) {
        const double a = (k + 0.5) * 2.0 * M_PI / n;
        for (double z : {-0.5 * s.length_m, 0.5 * s.length_m})
          points.push_back(t * btVector3(s.radius_m * std::cos(a), s.radius_m * std::sin(a), z));
      }
      break;
    case ShapeKind::Sphere: {
      // Latitude circles half a ring off the poles: flat caps face the shape's +-z.
      const int rings = n / 2;
      for (int r = 0; r < rings; ++r) {
        const double polar = M_PI * (r + 0.5) / rings;
        for (int k = 0; k < n; ++k) {
          const double a = (k + 0.5) * 2.0 * M_PI / n;
          points.push_back(t * btVector3(s.radius_m * std::sin(polar) * std::cos(a),
                                         s.radius_m * std::sin(polar) * std::sin(a), s.radius_m * std::cos(polar)));
        }
      }
      break;
    }
    case ShapeKind::ConvexHull:
      for (const btVector3& p : s.hull_points) points.push_back(t * p);
      break;
  }
}

SurfacePoints samplePoints(const RobotModel& m, const std::vector<btTransform>& frames, int segments) {
  SurfacePoints out;
  for (std::size_t i = 0; i < m.links.size(); ++i)
    for (const CollisionShape& s : m.links[i].collisions) out.addShape(s, frames[i] * s.origin_in_link, segments);
  return out;
}

}  // namespace grasplab::detail

#include "grasplab/grasp_quality.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

extern "C" {
#include <libqhull_r/libqhull_r.h>
}

namespace grasplab {

std::vector<Eigen::VectorXd> contactWrenches(const std::vector<GraspContact>& contacts, const Eigen::Vector3d& centre,
                                             const WrenchSpaceOptions& o) {
  std::vector<Eigen::VectorXd> out;
  const double rho = o.torque_scale_m > 0.0 ? o.torque_scale_m : 1.0;
  for (const GraspContact& c : contacts) {
    const Eigen::Vector3d n = c.normal.normalized();
    const Eigen::Vector3d r = c.point - centre;
    if (o.planar) {
      const Eigen::Vector2d n2(n.x(), n.y());
      const Eigen::Vector2d t2(-n.y(), n.x());
      const int edges = o.friction > 0.0 ? 2 : 1;
      for (int k = 0; k < edges; ++k) {
        const Eigen::Vector2d f = edges == 1 ? n2 : Eigen::Vector2d(n2 + (k == 0 ? 1.0 : -1.0) * o.friction * t2);
        Eigen::VectorXd w(3);
        w << f.x(), f.y(), (r.x() * f.y() - r.y() * f.x()) / rho;
        out.push_back(w);
      }
      continue;
    }
    // A tangent basis of the contact plane.
    const Eigen::Vector3d a = std::fabs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d t1 = n.cross(a).normalized(), t2 = n.cross(t1);
    const int edges = o.friction > 0.0 ? std::max(3, o.cone_edges) : 1;
    for (int k = 0; k < edges; ++k) {
      const double phi = 2.0 * M_PI * k / edges;
      const Eigen::Vector3d f = edges == 1 ? n : Eigen::Vector3d(n + o.friction * (std::cos(phi) * t1 + std::sin(phi) * t2));
      Eigen::VectorXd w(6);
      w.head<3>() = f;
      w.tail<3>() = r.cross(f) / rho;
      out.push_back(w);
    }
  }
  return out;
}

WrenchSpaceQuality wrenchSpaceQuality(const std::vector<Eigen::VectorXd>& wrenches, const Eigen::VectorXd& direction) {
  WrenchSpaceQuality q;
  if (wrenches.empty()) return q;
  const int dim = static_cast<int>(wrenches.front().size());
  if (dim < 2 || static_cast<int>(wrenches.size()) <= dim) return q;  // cannot enclose the origin
  Eigen::VectorXd d = Eigen::VectorXd::Zero(dim);
  if (direction.size() == dim && direction.allFinite() && direction.norm() > 0.0) d = direction.normalized();
  std::vector<coordT> points;
  points.reserve(wrenches.size() * static_cast<std::size_t>(dim));
  for (const Eigen::VectorXd& w : wrenches) {
    if (w.size() != dim || !w.allFinite()) return q;
    for (int i = 0; i < dim; ++i) points.push_back(w[i]);
  }
  qhT context;
  qhT* qh = &context;
  QHULL_LIB_CHECK
  qh_zero(qh, nullptr);
  // Quiet: qhull writes errors to a stream; a flat (rank-deficient) wrench set is an expected
  // outcome here (no force closure), not a failure to report.
  FILE* sink = std::fopen("/dev/null", "w");
  char options[] = "qhull Qt";
  const int status = qh_new_qhull(qh, dim, static_cast<int>(wrenches.size()), points.data(), False, options, nullptr, sink);
  if (status == 0) {
    double epsilon = std::numeric_limits<double>::infinity(), along = std::numeric_limits<double>::infinity();
    facetT* facet;
    FORALLfacets {
      // Facet hyperplane: normal . x + offset = 0 with the normal pointing out of the hull; the
      // origin is inside when every offset is negative, at distance -offset from each facet. The
      // ray t * d leaves the hull through the first facet it meets: t = -offset / (normal . d).
      epsilon = std::min(epsilon, -facet->offset);
      double nd = 0.0;
      for (int i = 0; i < dim; ++i) nd += facet->normal[i] * d[i];
      if (nd > 1e-12) along = std::min(along, -facet->offset / nd);
    }
    if (epsilon > 1e-12 && std::isfinite(epsilon)) {
      q.epsilon = epsilon;
      q.along_direction = std::isfinite(along) ? along : 0.0;
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (sink) std::fclose(sink);
  return q;
}

double epsilonQuality(const std::vector<Eigen::VectorXd>& wrenches) {
  if (wrenches.empty()) return 0.0;
  return wrenchSpaceQuality(wrenches, Eigen::VectorXd::Zero(wrenches.front().size())).epsilon;
}

double epsilonQuality(const std::vector<GraspContact>& contacts, const Eigen::Vector3d& centre, const WrenchSpaceOptions& options) {
  return epsilonQuality(contactWrenches(contacts, centre, options));
}

}  // namespace grasplab

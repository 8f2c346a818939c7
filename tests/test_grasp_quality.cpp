// Ferrari-Canny epsilon quality against hand-computed cases and an independent brute-force hull.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "grasplab/grasp_quality.hpp"

namespace grasplab {
namespace {

// Contacts on a disk of radius r at the given angles (rad), pushing toward the centre.
std::vector<GraspContact> onDisk(const std::vector<double>& angles, double r = 1.0) {
  std::vector<GraspContact> c;
  for (double a : angles) {
    const Eigen::Vector3d p(r * std::cos(a), r * std::sin(a), 0.0);
    c.push_back({p, -p.normalized()});
  }
  return c;
}

// Independent check for 3-D point sets: every plane through three points with all points on one
// side is a facet; epsilon is the least origin-to-facet distance when the origin is inside all.
double bruteForceEpsilon3(const std::vector<Eigen::VectorXd>& w) {
  double best = INFINITY;
  bool any = false;
  const std::size_t n = w.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      for (std::size_t k = j + 1; k < n; ++k) {
        const Eigen::Vector3d a = w[i], b = w[j], c = w[k];
        Eigen::Vector3d nrm = (b - a).cross(c - a);
        if (nrm.norm() < 1e-12) continue;
        nrm.normalize();
        double lo = 0, hi = 0;
        for (const auto& p : w) {
          const double d = nrm.dot(Eigen::Vector3d(p) - a);
          lo = std::min(lo, d), hi = std::max(hi, d);
        }
        if (lo < -1e-9 && hi > 1e-9) continue;  // not a supporting plane
        const double origin_side = nrm.dot(-a);
        // The origin must lie on the hull's side, strictly.
        const bool inside = (hi <= 1e-9) ? origin_side < -1e-12 : origin_side > 1e-12;
        if (!inside) return 0.0;
        best = std::min(best, std::fabs(origin_side));
        any = true;
      }
  return any ? best : 0.0;
}

TEST(EpsilonQuality, PlanarAntipodalGraspWithUnitFrictionIsARegularTetrahedron) {
  // Wrenches (f_x, f_y, t_z / r) of two antipodal contacts with mu = 1 are the even corners of the
  // cube [-1, 1]^3: a regular tetrahedron about the origin, inradius 1/sqrt(3).
  WrenchSpaceOptions o;
  o.planar = true;
  o.friction = 1.0;
  o.torque_scale_m = 1.0;
  EXPECT_NEAR(epsilonQuality(onDisk({0.0, M_PI}), Eigen::Vector3d::Zero(), o), 1.0 / std::sqrt(3.0), 1e-9);
}

TEST(EpsilonQuality, SymmetricThreeContactDiskGraspMatchesTheBruteForceHull) {
  WrenchSpaceOptions o;
  o.planar = true;
  o.friction = 0.5;
  o.torque_scale_m = 1.0;
  const auto contacts = onDisk({0.0, 2 * M_PI / 3, 4 * M_PI / 3});
  const double q = epsilonQuality(contacts, Eigen::Vector3d::Zero(), o);
  EXPECT_GT(q, 0.0);
  EXPECT_NEAR(q, bruteForceEpsilon3(contactWrenches(contacts, Eigen::Vector3d::Zero(), o)), 1e-9);
  // Turning the whole grasp changes nothing; more friction only helps.
  EXPECT_NEAR(epsilonQuality(onDisk({0.3, 0.3 + 2 * M_PI / 3, 0.3 + 4 * M_PI / 3}), Eigen::Vector3d::Zero(), o), q, 1e-9);
  o.friction = 0.8;
  EXPECT_GT(epsilonQuality(contacts, Eigen::Vector3d::Zero(), o), q);
}

TEST(EpsilonQuality, GraspsThatAreNotForceClosureScoreZero) {
  WrenchSpaceOptions o;
  o.planar = true;
  o.torque_scale_m = 1.0;
  o.friction = 0.0;  // frictionless: the disk spins freely under any number of point contacts
  EXPECT_EQ(epsilonQuality(onDisk({0.0, 2 * M_PI / 3, 4 * M_PI / 3}), Eigen::Vector3d::Zero(), o), 0.0);
  o.friction = 0.5;  // with friction, but every contact on one side: the object can leave
  EXPECT_EQ(epsilonQuality(onDisk({-0.3, 0.0, 0.3}), Eigen::Vector3d::Zero(), o), 0.0);
  EXPECT_EQ(epsilonQuality(onDisk({0.0}), Eigen::Vector3d::Zero(), o), 0.0);
  EXPECT_EQ(epsilonQuality(std::vector<GraspContact>{}, Eigen::Vector3d::Zero(), o), 0.0);
}

TEST(EpsilonQuality, SpatialGraspsOfASphere) {
  // Four contacts on a unit sphere at the corners of a regular tetrahedron: force closure with
  // friction, none without (a sphere spins about any axis under frictionless point contacts).
  std::vector<GraspContact> c;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1, -1, -1), Eigen::Vector3d(-1, 1, -1), Eigen::Vector3d(-1, -1, 1)})
    c.push_back({p.normalized(), -p.normalized()});
  WrenchSpaceOptions o;
  o.torque_scale_m = 1.0;
  o.friction = 0.5;
  const double q = epsilonQuality(c, Eigen::Vector3d::Zero(), o);
  EXPECT_GT(q, 0.0);
  EXPECT_LT(q, 1.0);  // never more than the unit normal force
  o.friction = 0.0;
  EXPECT_EQ(epsilonQuality(c, Eigen::Vector3d::Zero(), o), 0.0);
}

TEST(WrenchSpaceQuality, LiftCapacityOfAnEquatorGraspIsTheFrictionCoefficient) {
  // Four contacts on the equator of a unit sphere pushing toward its centre: per newton of summed
  // normal force the most upward force they apply is mu (every contact at the top edge of its
  // cone; the normal forces and the torques cancel in pairs). The linearized cones have an edge
  // exactly along +z for these normals, so the value is exact.
  std::vector<GraspContact> c;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, -1, 0)})
    c.push_back({p, -p});
  WrenchSpaceOptions o;
  o.torque_scale_m = 1.0;
  Eigen::VectorXd up = Eigen::VectorXd::Zero(6);
  up[2] = 1.0;
  for (const double mu : {0.3, 0.5, 1.0}) {
    o.friction = mu;
    const WrenchSpaceQuality q = wrenchSpaceQuality(contactWrenches(c, Eigen::Vector3d::Zero(), o), up);
    EXPECT_NEAR(q.along_direction, mu, 1e-9) << "mu " << mu;
    EXPECT_NEAR(q.epsilon, epsilonQuality(c, Eigen::Vector3d::Zero(), o), 1e-12);
    EXPECT_GE(q.along_direction, q.epsilon);  // the ball of radius epsilon is inside the hull
  }
  // Lower the contacts below the equator (normals tilted up by 15 deg, inside the 26.6 deg cone so
  // that friction still pushes down): more lift per newton (sin 15 + mu cos 15 = 0.74; 0.71 or more
  // with the 8-edge cones).
  std::vector<GraspContact> below;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(1, 0, -0.268), Eigen::Vector3d(-1, 0, -0.268), Eigen::Vector3d(0, 1, -0.268), Eigen::Vector3d(0, -1, -0.268)})
    below.push_back({p.normalized(), -p.normalized()});
  o.friction = 0.5;
  EXPECT_GT(wrenchSpaceQuality(contactWrenches(below, Eigen::Vector3d::Zero(), o), up).along_direction, 0.5 + 0.15);
  // Not force closure (frictionless): both measures are zero.
  o.friction = 0.0;
  const WrenchSpaceQuality none = wrenchSpaceQuality(contactWrenches(c, Eigen::Vector3d::Zero(), o), up);
  EXPECT_EQ(none.epsilon, 0.0);
  EXPECT_EQ(none.along_direction, 0.0);
}

}  // namespace
}  // namespace grasplab

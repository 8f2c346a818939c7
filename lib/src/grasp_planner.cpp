#include "grasplab/grasp_planner.hpp"

#include <LinearMath/btConvexHullComputer.h>

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>

#include "grasplab/launch.hpp"
#include "grasplab/scene.hpp"
#include "mesh_loader.hpp"

namespace grasplab {

namespace {

using Vec3d = Eigen::Vector3d;

Vec3d toEigen(const btVector3& v) { return Vec3d(v.x(), v.y(), v.z()); }

fcl::Transform3d toFcl(const btTransform& t) {
  fcl::Transform3d out = fcl::Transform3d::Identity();
  const btMatrix3x3& b = t.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = b[r][c];
  out.translation() = toEigen(t.getOrigin());
  return out;
}

// The radical inverse of i in base b (Halton sequence), shifted by 1/2 (Cranley-Patterson) so
// that the first sample sits in the middle of every range.
double halton(int i, int base) {
  double f = 1.0, r = 0.0;
  for (int n = i; n > 0; n /= base) {
    f /= base;
    r += f * (n % base);
  }
  r += 0.5;
  return r - std::floor(r);
}

// One convex piece of a link with what a plane clearance needs and its FCL geometry.
struct Piece {
  ShapeKind kind = ShapeKind::Box;
  btTransform in_link = btTransform::getIdentity();
  btVector3 half{0, 0, 0};     // Box
  double radius = 0.0, half_length = 0.0;
  std::vector<btVector3> points;  // ConvexHull (shrunk by margin)
  double margin = 0.0;         // surface lies this far outside the stored geometry (hulls)
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  // A sphere (piece frame) holding the whole piece with its margin: the distance between two
  // pieces is at least the distance between their spheres.
  btVector3 bound_centre{0, 0, 0};
  double bound_radius = 0.0;
};

std::vector<Piece> piecesOf(const Link& link) {
  std::vector<Piece> out;
  for (const CollisionShape& s : link.collisions) {
    Piece p;
    p.kind = s.kind;
    p.in_link = s.origin_in_link;
    switch (s.kind) {
      case ShapeKind::Box:
        p.half = s.box_size * 0.5;
        p.geometry = std::make_shared<fcl::Boxd>(s.box_size.x(), s.box_size.y(), s.box_size.z());
        break;
      case ShapeKind::Cylinder:
        p.radius = s.radius_m;
        p.half_length = 0.5 * s.length_m;
        p.geometry = std::make_shared<fcl::Cylinderd>(s.radius_m, s.length_m);
        break;
      case ShapeKind::Sphere:
        p.radius = s.radius_m;
        p.geometry = std::make_shared<fcl::Sphered>(s.radius_m);
        break;
      case ShapeKind::ConvexHull: {
        p.margin = s.margin_m;
        btConvexHullComputer hull;
        detail::computeHull(hull, s.hull_points);
        if (hull.vertices.size() < 4 || hull.faces.size() < 4) continue;  // degenerate: cannot be touched
        auto vertices = std::make_shared<std::vector<Vec3d>>();
        for (int i = 0; i < hull.vertices.size(); ++i) {
          vertices->push_back(toEigen(hull.vertices[i]));
          p.points.push_back(hull.vertices[i]);
        }
        auto faces = std::make_shared<std::vector<int>>();
        for (const std::vector<int>& loop : detail::hullFaceEdges(hull)) {
          faces->push_back(static_cast<int>(loop.size()));
          for (int e : loop) faces->push_back(hull.edges[e].getTargetVertex());
        }
        p.geometry = std::make_shared<fcl::Convexd>(vertices, hull.faces.size(), faces);
        break;
      }
    }
    switch (p.kind) {
      case ShapeKind::Box: p.bound_radius = p.half.length(); break;
      case ShapeKind::Cylinder: p.bound_radius = std::hypot(p.radius, p.half_length); break;
      case ShapeKind::Sphere: p.bound_radius = p.radius; break;
      case ShapeKind::ConvexHull: {
        btVector3 low = p.points.front(), high = p.points.front();
        for (const btVector3& v : p.points) low.setMin(v), high.setMax(v);
        p.bound_centre = 0.5 * (low + high);
        for (const btVector3& v : p.points) p.bound_radius = std::max(p.bound_radius, (v - p.bound_centre).length());
        break;
      }
    }
    p.bound_radius += p.margin;
    out.push_back(std::move(p));
  }
  return out;
}

// Signed height of a piece's lowest surface point above the plane (point, unit normal).
double pieceClearance(const Piece& p, const btTransform& world, const btVector3& point, const btVector3& normal) {
  const btVector3 c = world.getOrigin();
  const btMatrix3x3& b = world.getBasis();
  const double centre = (c - point).dot(normal);
  switch (p.kind) {
    case ShapeKind::Box: {
      double reach = 0.0;
      for (int k = 0; k < 3; ++k) reach += std::fabs(b.getColumn(k).dot(normal)) * p.half[k];
      return centre - reach;
    }
    case ShapeKind::Cylinder: {
      const double along = std::fabs(b.getColumn(2).dot(normal));
      return centre - p.half_length * along - p.radius * std::sqrt(std::max(0.0, 1.0 - along * along));
    }
    case ShapeKind::Sphere: return centre - p.radius;
    case ShapeKind::ConvexHull: {
      double lowest = std::numeric_limits<double>::infinity();
      for (const btVector3& v : p.points) lowest = std::min(lowest, (world * v - point).dot(normal));
      return lowest - p.margin;
    }
  }
  return centre;
}

}  // namespace

struct GeometricGraspPlanner::Impl {
  // The hand as a tree of links: index 0 is the hand link; each other entry hangs from an earlier
  // one through a model joint (`up` marks links above the hand, reached through fixed joints).
  struct HandLink {
    int parent = -1;
    int joint = -1;   // model joint between this and parent (-1: the hand link)
    bool up = false;  // the parent is the child of `joint` (an ancestor of the hand link)
    std::vector<Piece> pieces;
  };
  struct ObjectLink {
    btTransform in_root = btTransform::getIdentity();
    std::vector<Piece> pieces;
  };
  const RobotModel& robot;
  std::vector<HandLink> links;
  std::map<int, int> link_of_model;  // model link index -> index in links
  btTransform palm_in_hand = btTransform::getIdentity();
  int spread_joint = -1;
  std::array<int, 3> inner_joint{-1, -1, -1}, outer_joint{-1, -1, -1};
  std::array<int, 3> inner_link{-1, -1, -1}, outer_link{-1, -1, -1};  // indices into links
  std::array<btTransform, 3> tip_in_outer;
  std::array<double, 3> inner_upper{2.44, 2.44, 2.44}, outer_upper{0.84, 0.84, 0.84};
  std::array<double, 3> coupling{1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0};
  std::array<double, 3> finger_reach{0.2, 0.2, 0.2};  // m, bound on any finger point's distance from its inner joint
  std::vector<ObjectLink> object_links;
  btTransform site = btTransform::getIdentity();
  btVector3 com_in_root{0, 0, 0};
  double object_radius = 0.05;

  Impl(const RobotModel& r, const RobotModel& object, const RigNames& names) : robot(r) {
    auto jointOf = [&](const std::string& n) {
      const int j = r.findJoint(n);
      if (j < 0) throw std::invalid_argument("grasp planner: model '" + r.name + "' has no joint '" + n + "'");
      return j;
    };
    const int hand = r.findLink(names.hand_link);
    if (hand < 0) throw std::invalid_argument("grasp planner: model '" + r.name + "' has no link '" + names.hand_link + "'");
    // Palm frame on the hand link.
    const int link = r.findLink(names.control_frame);
    if (link >= 0) {
      if (link != hand) throw std::invalid_argument("grasp planner: control frame '" + names.control_frame + "' is not the hand link");
    } else {
      const int f = r.findFrame(names.control_frame);
      if (f < 0 || r.frames[static_cast<std::size_t>(f)].link != hand)
        throw std::invalid_argument("grasp planner: no control frame '" + names.control_frame + "' on '" + names.hand_link + "'");
      palm_in_hand = r.frames[static_cast<std::size_t>(f)].in_link;
    }
    // The hand link, its rigid ancestors, and its descendants.
    links.push_back(HandLink{-1, -1, false, piecesOf(r.links[static_cast<std::size_t>(hand)])});
    link_of_model[hand] = 0;
    for (int child = hand, child_index = 0;;) {
      const int j = r.links[static_cast<std::size_t>(child)].parent_joint;
      if (j < 0 || r.joints[static_cast<std::size_t>(j)].movable()) break;
      const int parent = r.joints[static_cast<std::size_t>(j)].parent_link;
      links.push_back(HandLink{child_index, j, true, piecesOf(r.links[static_cast<std::size_t>(parent)])});
      child_index = static_cast<int>(links.size()) - 1;
      link_of_model[parent] = child_index;
      child = parent;
    }
    // Descendants: model links are ordered so that parents come first.
    for (std::size_t l = 0; l < r.links.size(); ++l) {
      const int j = r.links[l].parent_joint;
      if (j < 0) continue;
      const int parent = r.joints[static_cast<std::size_t>(j)].parent_link;
      auto it = link_of_model.find(parent);
      if (it == link_of_model.end() || link_of_model.count(static_cast<int>(l)) || links[static_cast<std::size_t>(it->second)].up) continue;
      links.push_back(HandLink{it->second, j, false, piecesOf(r.links[l])});
      link_of_model[static_cast<int>(l)] = static_cast<int>(links.size()) - 1;
    }
    if (!names.spread_joint.empty()) spread_joint = jointOf(names.spread_joint);
    if (names.inner_joints.size() != 3 || names.outer_joints.size() != 3 || names.tip_frames.size() != 3)
      throw std::invalid_argument("grasp planner: the hand needs three fingers");
    for (std::size_t f = 0; f < 3; ++f) {
      inner_joint[f] = jointOf(names.inner_joints[f]);
      outer_joint[f] = jointOf(names.outer_joints[f]);
      const Joint& ij = r.joints[static_cast<std::size_t>(inner_joint[f])];
      const Joint& oj = r.joints[static_cast<std::size_t>(outer_joint[f])];
      auto in = link_of_model.find(ij.child_link), out = link_of_model.find(oj.child_link);
      if (in == link_of_model.end() || out == link_of_model.end())
        throw std::invalid_argument("grasp planner: finger joints are not below the hand link");
      inner_link[f] = in->second;
      outer_link[f] = out->second;
      if (ij.has_limits) inner_upper[f] = ij.upper;
      if (oj.has_limits) outer_upper[f] = oj.upper;
      if (oj.mimic) coupling[f] = oj.mimic->multiplier;
      const int tf = r.findFrame(names.tip_frames[f]);
      const int tl = r.findLink(names.tip_frames[f]);
      if (tf >= 0 && r.frames[static_cast<std::size_t>(tf)].link == oj.child_link) tip_in_outer[f] = r.frames[static_cast<std::size_t>(tf)].in_link;
      else if (tl == oj.child_link) tip_in_outer[f] = btTransform::getIdentity();
      else throw std::invalid_argument("grasp planner: fingertip frame '" + names.tip_frames[f] + "' is not on the outer link");
      // Reach: inner link points from the inner joint, plus the outer joint's offset and the outer
      // link's points from the outer joint.
      auto farthest = [](const std::vector<Piece>& pieces) {
        double m = 0.0;
        for (const Piece& p : pieces) {
          const double extent = p.kind == ShapeKind::ConvexHull ? 0.0 : p.half.length() + p.radius + p.half_length;
          m = std::max(m, p.in_link.getOrigin().length() + extent);
          for (const btVector3& v : p.points) m = std::max(m, (p.in_link * v).length() + p.margin);
        }
        return m;
      };
      finger_reach[f] = std::max(farthest(links[static_cast<std::size_t>(inner_link[f])].pieces),
                                 oj.origin.getOrigin().length() + farthest(links[static_cast<std::size_t>(outer_link[f])].pieces)) + 0.005;
    }
    // The object: every link at zero joint values, relative to the root.
    const std::vector<btTransform> pose = object.linkFramesAtZero();
    for (std::size_t l = 0; l < object.links.size(); ++l) object_links.push_back(ObjectLink{pose[l], piecesOf(object.links[l])});
    com_in_root = object.links.front().inertial.principal_frame.getOrigin();
    site = graspSiteInLink(object);
    object_radius = 0.0;
    for (const ObjectLink& ol : object_links)
      for (const Piece& p : ol.pieces) {
        for (const btVector3& v : p.points) object_radius = std::max(object_radius, (ol.in_root * (p.in_link * v) - com_in_root).length());
        if (p.kind != ShapeKind::ConvexHull)
          object_radius = std::max(object_radius, (ol.in_root * p.in_link.getOrigin() - com_in_root).length() + p.half.length() + p.radius + p.half_length);
      }
    if (object_radius <= 0.0) object_radius = 0.05;
  }

  double jointValue(int joint, const HandConfiguration& q) const {
    for (std::size_t f = 0; f < 3; ++f) {
      if (joint == inner_joint[f]) return q.inner_rad[f];
      if (joint == outer_joint[f]) return q.outer_rad[f];
    }
    if (joint == spread_joint) return q.spread_rad;
    const Joint& j = robot.joints[static_cast<std::size_t>(joint)];
    if (j.mimic) return j.mimic->multiplier * jointValue(j.mimic->leader_joint, q) + j.mimic->offset;
    return 0.0;
  }

  // World pose of every hand link.
  std::vector<btTransform> linkPoses(const btTransform& palm_world, const HandConfiguration& q) const {
    std::vector<btTransform> out(links.size());
    out[0] = palm_world * palm_in_hand.inverse();
    for (std::size_t i = 1; i < links.size(); ++i) {
      const HandLink& l = links[i];
      const Joint& j = robot.joints[static_cast<std::size_t>(l.joint)];
      if (l.up) {
        out[i] = out[static_cast<std::size_t>(l.parent)] * j.origin.inverse();
        continue;
      }
      btTransform motion = btTransform::getIdentity();
      const double v = j.movable() ? jointValue(l.joint, q) : 0.0;
      if (j.type == JointType::Revolute || j.type == JointType::Continuous) motion.setRotation(btQuaternion(j.axis, v));
      else if (j.type == JointType::Prismatic) motion.setOrigin(j.axis * v);
      out[i] = out[static_cast<std::size_t>(l.parent)] * j.origin * motion;
    }
    return out;
  }

  double linkClearance(std::size_t link, const btTransform& pose, const btVector3& point, const btVector3& normal) const {
    double c = std::numeric_limits<double>::infinity();
    for (const Piece& p : links[link].pieces) c = std::min(c, pieceClearance(p, pose * p.in_link, point, normal));
    return c;
  }

  // Signed height (m) of the object's lowest surface point above the plane (point, unit normal).
  double objectClearance(const btTransform& object_world, const btVector3& point, const btVector3& normal) const {
    double c = std::numeric_limits<double>::infinity();
    for (const ObjectLink& ol : object_links)
      for (const Piece& p : ol.pieces) c = std::min(c, pieceClearance(p, object_world * ol.in_root * p.in_link, point, normal));
    return c;
  }

  double handClearance(const std::vector<btTransform>& poses, const btVector3& point, const btVector3& normal) const {
    double c = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < links.size(); ++i) c = std::min(c, linkClearance(i, poses[i], point, normal));
    return c;
  }

  // Distance (surface to surface, m) from a hand link to the object; nearest points in world.
  // Pairs of pieces are tried nearest bounding spheres first, and a pair whose spheres are at
  // least as far apart as the nearest pair so far (or `cutoff`) is skipped: it cannot be nearer,
  // so the result is exact (infinity when every pair is at least `cutoff` away).
  double linkDistance(std::size_t link, const btTransform& pose, const btTransform& object_world, Vec3d* on_hand = nullptr,
                      Vec3d* on_object = nullptr, double cutoff = std::numeric_limits<double>::infinity()) const {
    struct Pair {
      double bound;
      const Piece* hand;
      const Piece* object;
      btTransform hand_world, object_world;
    };
    std::array<Pair, 16> fixed;
    std::vector<Pair> more;
    std::size_t count = 0;
    for (const Piece& hp : links[link].pieces) {
      const btTransform hand_piece = pose * hp.in_link;
      const btVector3 hand_centre = hand_piece * hp.bound_centre;
      for (const ObjectLink& ol : object_links)
        for (const Piece& op : ol.pieces) {
          const btTransform object_piece = object_world * ol.in_root * op.in_link;
          const double bound = (object_piece * op.bound_centre - hand_centre).length() - hp.bound_radius - op.bound_radius;
          const Pair pair{bound, &hp, &op, hand_piece, object_piece};
          if (count < fixed.size()) fixed[count] = pair;
          else more.push_back(pair);
          ++count;
        }
    }
    Pair* first = fixed.data();
    if (!more.empty()) {
      more.insert(more.begin(), fixed.begin(), fixed.end());
      first = more.data();
    }
    std::sort(first, first + count, [](const Pair& a, const Pair& b) { return a.bound < b.bound; });
    double best = std::numeric_limits<double>::infinity();
    fcl::DistanceRequestd request(on_hand != nullptr);
    for (std::size_t k = 0; k < count; ++k) {
      const Pair& pair = first[k];
      if (pair.bound >= std::min(best, cutoff)) break;  // sorted: no later pair can be nearer
      fcl::DistanceResultd result;
      const double raw = fcl::distance(pair.hand->geometry.get(), toFcl(pair.hand_world), pair.object->geometry.get(), toFcl(pair.object_world),
                                       request, result);
      const double d = raw - pair.hand->margin - pair.object->margin;
      if (d < best) {
        best = d;
        if (on_hand) {
          Vec3d a = result.nearest_points[0], b = result.nearest_points[1];
          const Vec3d dir = (b - a).norm() > 1e-12 ? Vec3d((b - a).normalized()) : Vec3d::Zero();
          *on_hand = a + dir * pair.hand->margin;
          *on_object = b - dir * pair.object->margin;
        }
      }
    }
    return best;
  }

  double handDistance(const std::vector<btTransform>& poses, const btTransform& object_world) const {
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < links.size(); ++i) d = std::min(d, linkDistance(i, poses[i], object_world, nullptr, nullptr, d));
    return d;
  }

  // The kinematic closing of one candidate and the contacts it ends with.
  struct Closing {
    HandConfiguration q;
    std::array<bool, 3> touches{false, false, false};
    bool near_table = false;             // a finger link came within the margin of the table
    std::vector<GraspContact> contacts;  // world frame; normals point into the object
    std::vector<btTransform> poses;      // every hand link's world pose at q (unless near_table)
  };

  // Closes each finger of the hand at `palm` from `open` until a link touches the object at
  // `object_world`: the coupled closing (outer at the coupling ratio); when the inner link touches
  // first, the outer link goes on alone (the BH8-280's breakaway). A link that would come within
  // `table_margin_m` of the table stops the closing with near_table set. The contacts are every
  // hand link within `tol` of the object.
  Closing closeFingers(const btTransform& palm, const HandConfiguration& open, const btTransform& object_world, const btVector3& surface_point,
                       const btVector3& up, double table_margin_m, double tol) const {
    Closing c;
    HandConfiguration& q = c.q;
    q = open;
    std::vector<btTransform>& poses = c.poses;
    for (std::size_t f = 0; f < 3 && !c.near_table; ++f) {
      const std::size_t in = static_cast<std::size_t>(inner_link[f]), out = static_cast<std::size_t>(outer_link[f]);
      for (int phase = 0; phase < 2 && !c.touches[f] && !c.near_table; ++phase) {
        for (int iter = 0; iter < 400; ++iter) {
          poses = linkPoses(palm, q);
          if (std::min(linkClearance(in, poses[in], surface_point, up), linkClearance(out, poses[out], surface_point, up)) < table_margin_m) {
            c.near_table = true;
            break;
          }
          const double d_out = linkDistance(out, poses[out], object_world);
          const double d_in = phase == 0 ? linkDistance(in, poses[in], object_world) : std::numeric_limits<double>::infinity();
          if (d_out <= tol) {
            c.touches[f] = true;
            break;
          }
          if (d_in <= tol) break;  // the inner link is stopped: the outer link goes on alone
          const double d = std::min(d_in, d_out);
          // A finger point moves at most reach * (1 + coupling) per radian of inner joint.
          const double step = std::max(d - 0.5 * tol, 0.5 * tol) / (finger_reach[f] * (phase == 0 ? 1.0 + coupling[f] : 1.0));
          if (phase == 0) {
            if (q.inner_rad[f] >= inner_upper[f]) break;
            q.inner_rad[f] = std::min(inner_upper[f], q.inner_rad[f] + step);
            q.outer_rad[f] = std::min(outer_upper[f], q.inner_rad[f] * coupling[f]);
          } else {
            if (q.outer_rad[f] >= outer_upper[f]) break;
            q.outer_rad[f] = std::min(outer_upper[f], q.outer_rad[f] + step);
          }
        }
        if (phase == 0 && !c.touches[f] && !c.near_table) {
          // Phase 2 only when the inner link touches.
          poses = linkPoses(palm, q);
          if (linkDistance(in, poses[in], object_world) > tol) break;
          c.touches[f] = true;  // the inner link is on the object; the outer closes further below
        }
      }
    }
    if (c.near_table) return c;
    poses = linkPoses(palm, q);
    const Vec3d com_world = toEigen(object_world * com_in_root);
    for (std::size_t l = 0; l < links.size(); ++l) {
      Vec3d on_hand, on_object;
      const double d = linkDistance(l, poses[l], object_world, &on_hand, &on_object);
      if (d > tol) continue;
      Vec3d n = on_object - on_hand;
      if (n.norm() < 1e-7) n = com_world - on_object;
      c.contacts.push_back(GraspContact{on_object, n.normalized()});
    }
    return c;
  }
};

GeometricGraspPlanner::GeometricGraspPlanner(const RobotModel& robot, const RobotModel& object, const RigNames& names)
    : impl_(std::make_unique<Impl>(robot, object, names)) {}

GeometricGraspPlanner::~GeometricGraspPlanner() = default;

const btTransform& GeometricGraspPlanner::graspSite() const { return impl_->site; }

double GeometricGraspPlanner::tableClearance(const btTransform& palm_world, const HandConfiguration& q, const btVector3& point,
                                             const btVector3& normal) const {
  return impl_->handClearance(impl_->linkPoses(palm_world, q), point, normal.normalized());
}

double GeometricGraspPlanner::objectDistance(const btTransform& palm_world, const HandConfiguration& q, const btTransform& object_world) const {
  return impl_->handDistance(impl_->linkPoses(palm_world, q), object_world);
}

double GeometricGraspPlanner::objectTop(const btTransform& object_world, const btVector3& point, const btVector3& normal) const {
  // The lowest point against the reversed normal is the highest along it.
  return -impl_->objectClearance(object_world, point, -normal.normalized());
}

HandConfiguration GeometricGraspPlanner::coupledConfiguration(double spread_rad, const std::array<double, 3>& inner_rad) const {
  HandConfiguration q;
  q.spread_rad = spread_rad;
  for (std::size_t f = 0; f < 3; ++f) {
    q.inner_rad[f] = inner_rad[f];
    q.outer_rad[f] = inner_rad[f] * impl_->coupling[f];
  }
  return q;
}

std::array<btVector3, 3> GeometricGraspPlanner::fingertipsInPalm(const HandConfiguration& q) const {
  const std::vector<btTransform> poses = impl_->linkPoses(btTransform::getIdentity(), q);
  std::array<btVector3, 3> tips;
  for (std::size_t f = 0; f < 3; ++f) tips[f] = (poses[static_cast<std::size_t>(impl_->outer_link[f])] * impl_->tip_in_outer[f]).getOrigin();
  return tips;
}

GraspPlanResult GeometricGraspPlanner::plan(const btTransform& object_world, const btVector3& surface_point, const btVector3& surface_normal_in,
                                            const GraspPlannerParams& P) const {
  const Impl& I = *impl_;
  GraspPlanResult result;
  const btVector3 up = surface_normal_in.normalized();
  const btVector3 down = -up;
  const btTransform site_world = object_world * I.site;
  const btVector3 object_x = site_world.getBasis().getColumn(0);
  btVector3 t1 = object_x - up * object_x.dot(up);
  if (t1.length() < 1e-6) t1 = btVector3(1, 0, 0) - up * up.x();
  t1.normalize();
  const btVector3 t2 = up.cross(t1);
  const btVector3 com_world = object_world * I.com_in_root;

  // An object perceived inside the table is an inconsistent scene: nothing is planned.
  const double object_clearance = I.objectClearance(object_world, surface_point, up);

  if (object_clearance < -P.max_object_penetration_m) {
    char text[96];
    std::snprintf(text, sizeof text, "object perceived %.1f mm inside the table", -object_clearance * 1e3);
    result.reason = text;
    return result;
  }

  WrenchSpaceOptions wrench;
  wrench.friction = P.friction;
  wrench.cone_edges = std::max(3, P.cone_edges);
  wrench.torque_scale_m = I.object_radius;
  const double tol = P.contact_tolerance_m;
  double best_score = -1.0;
  struct Ranked {
    double score;
    PlannedGrasp grasp;
  };
  std::vector<Ranked> ranked;  // every valid candidate, for the robustness pass
  // The task wrench: a pure force along the table normal (holding the object's weight).
  Eigen::VectorXd lift_direction = Eigen::VectorXd::Zero(6);
  lift_direction.head<3>() = toEigen(up);

  for (int i = 0; i < P.samples; ++i) {
    ++result.candidates;
    const double tilt = P.max_tilt_rad * std::fabs(2.0 * halton(i, 2) - 1.0);
    const double azimuth = 2.0 * M_PI * halton(i, 3);
    const double roll = P.max_roll_rad * (2.0 * halton(i, 5) - 1.0);
    const double spread = P.max_spread_rad * std::fabs(2.0 * halton(i, 7) - 1.0);
    const double axial = P.axial_range_m * (2.0 * halton(i, 11) - 1.0);
    const double standoff = P.standoff_max_m * halton(i, 13);
    const double opening = P.open_inner_min_rad + (P.open_inner_max_rad - P.open_inner_min_rad) * halton(i, 17);

    const btVector3 horizontal = t1 * std::cos(azimuth) + t2 * std::sin(azimuth);
    const btVector3 approach = (down * std::cos(tilt) + horizontal * std::sin(tilt)).normalized();
    btVector3 x0 = object_x - approach * object_x.dot(approach);
    if (x0.length() < 1e-6) x0 = t1 - approach * t1.dot(approach);
    x0.normalize();
    const btVector3 x = x0.rotate(approach, roll);
    const btVector3 y = approach.cross(x);
    btMatrix3x3 basis(x.x(), y.x(), approach.x(), x.y(), y.y(), approach.y(), x.z(), y.z(), approach.z());

    const HandConfiguration open = coupledConfiguration(spread, {opening, opening, opening});
    // The grasp centre (equidistant from the fingertips, half closed) goes to the target point.
    const HandConfiguration half = coupledConfiguration(spread, {1.0, 1.0, 1.0});
    btVector3 centre_in_palm = graspCentreInPalm(fingertipsInPalm(half));
    centre_in_palm.setZ(0.0);
    const btVector3 target = site_world.getOrigin() + object_x * axial;
    auto palmAt = [&](double depth) { return btTransform(basis, target - basis * centre_in_palm - approach * depth); };

    // 1. Approach until contact (OpenRAVE's grasper): the open hand moves along the approach
    // from far back until it comes within the approach clearance of the object (the fingers
    // close over that gap; an execution error smaller than it does not push the object away)
    // or within the margin of the table,
    // then backs off by the sampled standoff. The table clearance of a translating hand changes
    // linearly with the distance moved, so its stop is exact; the object's is found by
    // conservative advancement (stepping by the current distance cannot skip over it).
    const double start = P.approach_distance_m + 2.0 * I.object_radius + I.finger_reach[0];
    const double start_clearance = I.handClearance(I.linkPoses(palmAt(start), open), surface_point, up);
    if (start_clearance < P.table_margin_m) {
      ++result.near_table;
      continue;
    }
    const double sink = -approach.dot(up);  // table clearance lost per metre of approach
    const double table_stop = sink > 1e-9 ? start - (start_clearance - P.table_margin_m) / sink : -start;
    double depth = start;
    bool stopped = false;
    for (int iter = 0; iter < 200 && !stopped; ++iter) {
      if (depth <= table_stop) {
        depth = table_stop;
        stopped = true;
        break;
      }
      const double d = I.handDistance(I.linkPoses(palmAt(depth), open), object_world) - P.approach_clearance_m;
      if (d <= tol) {
        stopped = true;
        break;
      }
      depth -= std::max(d - 0.5 * tol, 0.5 * tol);
    }
    if (!stopped || depth >= start) {  // passed the object by, or touching it from the start
      ++result.hits_object;
      continue;
    }
    depth = std::max(depth, table_stop) + standoff;
    const btTransform palm = palmAt(depth);
    const std::vector<btTransform> poses = I.linkPoses(palm, open);
    const double clearance = I.handClearance(poses, surface_point, up);
    if (clearance < P.table_margin_m) {
      ++result.near_table;
      continue;
    }
    // 2. The open hand's straight approach keeps the approach clearance from the object (conservative
    // advancement: stepping by the current distance cannot skip over it).
    bool hits = false;
    for (double s = 0.0; s <= P.approach_distance_m;) {
      const double d = I.handDistance(s == 0.0 ? poses : I.linkPoses(palmAt(depth + s), open), object_world) - P.approach_clearance_m;
      if (d <= tol) {
        hits = true;
        break;
      }
      s += d;
    }
    if (hits) {
      ++result.hits_object;
      continue;
    }
    // 3. Close each finger until a link touches the object (a link that would come within the
    // margin of the table rejects the candidate); 4. the contacts it ends with.
    const Impl::Closing closing = I.closeFingers(palm, open, object_world, surface_point, up, P.table_margin_m, tol);
    if (closing.near_table) {
      ++result.near_table;
      continue;
    }
    const HandConfiguration& q = closing.q;
    const std::array<bool, 3>& touches = closing.touches;
    const std::vector<GraspContact>& contacts = closing.contacts;
    const WrenchSpaceQuality measured =
        contacts.size() >= 2 ? wrenchSpaceQuality(contactWrenches(contacts, toEigen(com_world), wrench), lift_direction) : WrenchSpaceQuality{};
    const double quality = measured.epsilon;
    if (!(quality > P.min_quality)) {
      ++result.low_quality;
      continue;
    }
    ++result.valid;
    // Lift capacity first (rounded so that near-equal capacities fall to epsilon), or epsilon alone.
    const double score = P.rank_by_lift ? std::round(measured.along_direction * 100.0) + quality : quality;
    // The plan's record; its table clearance over the closing costs a pass over the links, so it
    // is made only for a candidate that may be returned.
    auto record = [&] {
      PlannedGrasp g;
      g.palm_world = palm;
      g.spread_rad = spread;
      g.open_inner_rad = opening;
      g.inner_rad = q.inner_rad;
      g.outer_rad = q.outer_rad;
      g.finger_touches = touches;
      g.quality = quality;
      g.lift_capacity = measured.along_direction;
      g.table_clearance_m = std::min(clearance, I.handClearance(closing.poses, surface_point, up));
      g.contacts = contacts;
      return g;
    };
    if (P.robust_candidates > 0) {
      ranked.push_back(Ranked{score, record()});
    } else if (score > best_score) {
      best_score = score;
      result.best = record();
      result.found = true;
    }
  }
  if (P.robust_candidates > 0 && !ranked.empty()) {
    // Stable: equal scores keep the sampling order, as the single pass above does.
    std::stable_sort(ranked.begin(), ranked.end(), [](const Ranked& a, const Ranked& b) { return a.score > b.score; });
    if (ranked.size() > static_cast<std::size_t>(P.robust_candidates)) ranked.resize(static_cast<std::size_t>(P.robust_candidates));
    // The perturbed object poses: shifted along and across the object's axis in the table plane
    // (t1, t2), turned about the table normal through the grasp site.
    std::vector<btTransform> perturbed;
    for (const btVector3& axis : {t1, t2})
      for (double sign : {1.0, -1.0}) {
        btTransform moved = object_world;
        moved.getOrigin() += axis * (sign * P.robust_offset_m);
        perturbed.push_back(moved);
      }
    for (double sign : {1.0, -1.0}) {
      const btTransform turn(btQuaternion(up, sign * P.robust_yaw_rad), btVector3(0, 0, 0));
      const btTransform about_site = btTransform(btMatrix3x3::getIdentity(), site_world.getOrigin()) * turn *
                                     btTransform(btMatrix3x3::getIdentity(), -site_world.getOrigin());
      perturbed.push_back(about_site * object_world);
    }
    double best_robust = -1.0;
    for (Ranked& r : ranked) {
      PlannedGrasp& g = r.grasp;
      const HandConfiguration open = coupledConfiguration(g.spread_rad, {g.open_inner_rad, g.open_inner_rad, g.open_inner_rad});
      const std::vector<btTransform> open_poses = I.linkPoses(g.palm_world, open);
      double sum = P.rank_by_lift ? g.lift_capacity : g.quality;
      for (const btTransform& pose : perturbed) {
        if (I.handDistance(open_poses, pose) <= tol) continue;  // the open hand would push it
        const Impl::Closing c = I.closeFingers(g.palm_world, open, pose, surface_point, up, P.table_margin_m, tol);
        if (c.near_table || c.contacts.size() < 2) continue;
        const WrenchSpaceQuality m = wrenchSpaceQuality(contactWrenches(c.contacts, toEigen(pose * I.com_in_root), wrench), lift_direction);
        if (!(m.epsilon > P.min_quality)) continue;
        sum += P.rank_by_lift ? m.along_direction : m.epsilon;
      }
      g.robust_score = sum / static_cast<double>(perturbed.size() + 1);
      // Rounded as the nominal ranking is, so that near-equal robust scores fall to the nominal rank.
      const double robust = std::round(g.robust_score * 100.0);
      if (robust > best_robust) {
        best_robust = robust;
        result.best = g;
        result.found = true;
      }
    }
  }
  if (!result.found) {
    result.reason = "no valid grasp of " + std::to_string(result.candidates) + " candidates (" + std::to_string(result.near_table) +
                    " near table, " + std::to_string(result.hits_object) + " hit object, " + std::to_string(result.low_quality) +
                    " low quality)";
  }
  return result;
}

}  // namespace grasplab

#include "grasplab/model.hpp"

namespace grasplab {

const char* toString(JointType type) {
  switch (type) {
    case JointType::Fixed: return "fixed";
    case JointType::Revolute: return "revolute";
    case JointType::Continuous: return "continuous";
    case JointType::Prismatic: return "prismatic";
  }
  return "?";
}

const char* toString(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::Box: return "box";
    case ShapeKind::Cylinder: return "cylinder";
    case ShapeKind::Sphere: return "sphere";
    case ShapeKind::ConvexHull: return "convex_hull";
  }
  return "?";
}

int RobotModel::findLink(const std::string& n) const {
  for (std::size_t i = 0; i < links.size(); ++i)
    if (links[i].name == n) return static_cast<int>(i);
  return -1;
}

int RobotModel::findJoint(const std::string& n) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == n) return static_cast<int>(i);
  return -1;
}

int RobotModel::findFrame(const std::string& n) const {
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (frames[i].name == n) return static_cast<int>(i);
  return -1;
}

double RobotModel::totalMass() const {
  double m = 0.0;
  for (const Link& l : links) m += l.inertial.mass_kg;
  return m;
}

int RobotModel::dof() const {
  int n = 0;
  for (const Joint& j : joints) n += j.movable() ? 1 : 0;
  return n;
}

int RobotModel::independentDof() const {
  int n = 0;
  for (const Joint& j : joints) n += (j.movable() && !j.mimic) ? 1 : 0;
  return n;
}

}  // namespace grasplab

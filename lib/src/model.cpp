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

std::vector<btTransform> RobotModel::linkFramesAtZero() const {
  std::vector<btTransform> frames(links.size(), btTransform::getIdentity());
  for (std::size_t i = 1; i < links.size(); ++i) {
    const Joint& j = joints[i - 1];
    frames[i] = frames[static_cast<std::size_t>(j.parent_link)] * j.origin;
  }
  return frames;
}

Inertial RobotModel::compositeInertial() const {
  if (links.size() == 1) return links.front().inertial;
  const std::vector<btTransform> frames = linkFramesAtZero();
  Inertial out;
  btVector3 weighted(0, 0, 0);
  for (std::size_t i = 0; i < links.size(); ++i) {
    out.mass_kg += links[i].inertial.mass_kg;
    weighted += links[i].inertial.mass_kg * (frames[i] * links[i].inertial.principal_frame.getOrigin());
  }
  const btVector3 com = out.mass_kg > 0.0 ? weighted / out.mass_kg : btVector3(0, 0, 0);
  // Each link's inertia turned into the root frame and moved to the common centre of mass.
  btMatrix3x3 inertia(0, 0, 0, 0, 0, 0, 0, 0, 0);
  for (std::size_t i = 0; i < links.size(); ++i) {
    const Inertial& in = links[i].inertial;
    const btMatrix3x3 r = frames[i].getBasis() * in.principal_frame.getBasis();
    const btVector3& m = in.principal_moments;
    inertia = inertia + r.scaled(m) * r.transpose();
    const btVector3 d = frames[i] * in.principal_frame.getOrigin() - com;
    const double dd = d.dot(d);
    inertia = inertia + btMatrix3x3(dd - d.x() * d.x(), -d.x() * d.y(), -d.x() * d.z(),
                                    -d.y() * d.x(), dd - d.y() * d.y(), -d.y() * d.z(),
                                    -d.z() * d.x(), -d.z() * d.y(), dd - d.z() * d.z()) * in.mass_kg;
  }
  return Inertial::fromTensor(out.mass_kg, com, inertia);
}

Inertial Inertial::fromTensor(double mass_kg, const btVector3& com, btMatrix3x3 tensor) {
  btMatrix3x3 rot;
  rot.setIdentity();
  tensor.diagonalize(rot, 1e-14, 64);
  if (rot.determinant() < 0) rot.setValue(-rot[0][0], rot[0][1], rot[0][2], -rot[1][0], rot[1][1], rot[1][2],
                                          -rot[2][0], rot[2][1], rot[2][2]);
  Inertial out;
  out.mass_kg = mass_kg;
  out.principal_frame = btTransform(rot, com);
  out.principal_moments = btVector3(tensor[0][0], tensor[1][1], tensor[2][2]);
  return out;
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

std::optional<Diagnostic> freeBodyProblem(const RobotModel& model) {
  if (model.links.empty() || model.links.front().inertial.mass_kg > 0.0) return std::nullopt;
  const Link& root = model.links.front();
  return Diagnostic{SourceLocation{model.source_file, root.source_line, 0, "link '" + root.name + "'"},
                    "an object is a free body and needs a positive mass on its root link (a massless root is accepted only as a frame "
                    "without geometry welded to a massive link)"};
}

}  // namespace grasplab

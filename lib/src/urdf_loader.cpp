// URDF -> RobotModel. Two readers of one text: tinyxml2 for validation with line numbers and for
// GraspLab's extensions, urdfdom (the reference parser) for the model itself.
#include "grasplab/urdf_loader.hpp"

#include <LinearMath/btMatrix3x3.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <charconv>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "grasplab/error.hpp"
#include "mesh_loader.hpp"

namespace fs = std::filesystem;
using tinyxml2::XMLElement;

namespace grasplab {

namespace {
// Plausibility bounds: a grasping scene has no 100 m links, no meshes scaled by more than 1000
// (a mm-to-m slip goes the other way) and no 100 t links. Larger values are typos or attacks.
constexpr double kMaxShapeSize_m = 100.0;
constexpr double kMaxMeshScale = 1000.0;
constexpr double kMaxLinkMass_kg = 1e5;
std::string compact(double x) {
  std::ostringstream o;
  o << std::setprecision(6) << x;
  return o.str();
}
}  // namespace

namespace {

bool parseNumbers(const char* text, std::vector<double>& out) {
  out.clear();
  if (!text) return false;
  const char* p = text;
  const char* end = text + std::strlen(text);
  while (p < end) {
    while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
    if (p >= end) break;
    if (*p == '+') ++p;
    double v = 0.0;
    auto [next, ec] = std::from_chars(p, end, v);
    if (ec != std::errc() || next == p) return false;
    if (next < end && !std::isspace(static_cast<unsigned char>(*next))) return false;
    out.push_back(v);
    p = next;
  }
  return true;
}

btTransform transformFromRpy(const btVector3& xyz, const btVector3& rpy) {
  btQuaternion q;
  q.setEulerZYX(rpy.z(), rpy.y(), rpy.x());  // URDF: R = Rz(yaw) Ry(pitch) Rx(roll)
  return btTransform(q, xyz);
}

btTransform toBullet(const urdf::Pose& p) {
  return btTransform(btQuaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                     btVector3(p.position.x, p.position.y, p.position.z));
}

struct XmlLink {
  std::string name;
  const XMLElement* element = nullptr;
  std::vector<const XMLElement*> collisions;  // in file order
  int parent_joint = -1;                      // index into joints
  std::vector<int> child_joints;
};

struct XmlJoint {
  std::string name;
  const XMLElement* element = nullptr;
  std::string type, parent, child;
  int parent_link = -1, child_link = -1;
};

class Loader {
 public:
  Loader(const std::string& xml, std::string source, std::string base_dir, const UrdfLoadOptions& options)
      : xml_(xml), source_(std::move(source)), base_dir_(std::move(base_dir)), options_(options) {}

  std::shared_ptr<const RobotModel> run();

 private:
  SourceLocation at(const XMLElement* e, const std::string& element) const {
    return SourceLocation{source_, e ? e->GetLineNum() : 0, 0, element};
  }
  void problem(const XMLElement* e, const std::string& element, const std::string& message) {
    problems_.add(at(e, element), message);
  }
  // Reads `count` finite numbers from an attribute. Missing: `fallback` (if given) or a problem.
  bool numbers(const XMLElement* e, const char* attr, std::size_t count, const std::string& element,
               std::vector<double>& out, const std::vector<double>* fallback = nullptr);
  bool number(const XMLElement* e, const char* attr, const std::string& element, double& out, bool required,
              double fallback = 0.0);
  btTransform origin(const XMLElement* parent, const std::string& element);
  void validateGeometry(const XMLElement* owner, const std::string& element);
  void validateLink(XmlLink& link);
  void validateJoint(XmlJoint& joint);
  void validateTree();
  void validateExtensions(const XMLElement* robot);
  void buildModel(const urdf::ModelInterface& urdf);
  void addCollisions(int model_link, const btTransform& to_model_link, const XmlLink& xl, const urdf::Link& ul);
  void readContact(Link& link, const XmlLink& xl);
  bool inertial(const urdf::Link& ul, const XmlLink& xl, Inertial& out);

  const std::string& xml_;
  std::string source_;
  std::string base_dir_;
  const UrdfLoadOptions& options_;
  DiagnosticList problems_;
  std::vector<XmlLink> links_;
  std::vector<XmlJoint> joints_;
  std::map<std::string, int> link_index_, joint_index_;
  int root_ = -1;
  std::shared_ptr<RobotModel> model_;
  // Per URDF link: the model link that carries it and its frame in that link's frame.
  std::vector<int> target_;
  std::vector<btTransform> to_target_;
  std::map<std::string, std::vector<std::vector<btVector3>>> mesh_cache_;
};

bool Loader::numbers(const XMLElement* e, const char* attr, std::size_t count, const std::string& element,
                     std::vector<double>& out, const std::vector<double>* fallback) {
  const char* text = e->Attribute(attr);
  if (!text) {
    if (fallback) {
      out = *fallback;
      return true;
    }
    problem(e, element, std::string("missing attribute '") + attr + "'");
    return false;
  }
  if (!parseNumbers(text, out) || out.size() != count) {
    problem(e, element, std::string("attribute '") + attr + "' must be " + std::to_string(count) +
                            (count == 1 ? " number" : " numbers") + ", got \"" + text + "\"");
    return false;
  }
  for (double v : out)
    if (!std::isfinite(v)) {
      problem(e, element, std::string("attribute '") + attr + "' is not finite (\"" + text + "\")");
      return false;
    }
  return true;
}

bool Loader::number(const XMLElement* e, const char* attr, const std::string& element, double& out, bool required,
                    double fallback) {
  if (!e->Attribute(attr) && !required) {
    out = fallback;
    return true;
  }
  std::vector<double> v;
  if (!numbers(e, attr, 1, element, v)) return false;
  out = v[0];
  return true;
}

btTransform Loader::origin(const XMLElement* parent, const std::string& element) {
  const XMLElement* o = parent->FirstChildElement("origin");
  if (!o) return btTransform::getIdentity();
  static const std::vector<double> zero{0, 0, 0};
  std::vector<double> xyz, rpy;
  // Both are read (no short circuit) so that both report their problems.
  const bool xyz_ok = numbers(o, "xyz", 3, element + " <origin>", xyz, &zero);
  const bool rpy_ok = numbers(o, "rpy", 3, element + " <origin>", rpy, &zero);
  const bool ok = xyz_ok && rpy_ok;
  if (!ok) return btTransform::getIdentity();
  return transformFromRpy(btVector3(xyz[0], xyz[1], xyz[2]), btVector3(rpy[0], rpy[1], rpy[2]));
}

void Loader::validateGeometry(const XMLElement* owner, const std::string& element) {
  origin(owner, element);
  const XMLElement* g = owner->FirstChildElement("geometry");
  if (!g) {
    problem(owner, element, "has no <geometry>");
    return;
  }
  const XMLElement* shape = g->FirstChildElement();
  if (!shape) {
    problem(g, element, "<geometry> is empty");
    return;
  }
  const std::string kind = shape->Name();
  std::vector<double> v;
  auto positive = [&](const char* attr, std::size_t count) {
    if (!numbers(shape, attr, count, element + " <" + kind + ">", v)) return;
    for (double x : v) {
      if (x <= 0.0) {
        problem(shape, element + " <" + kind + ">", std::string("'") + attr + "' must be positive");
        return;
      }
      if (x > kMaxShapeSize_m) {
        problem(shape, element + " <" + kind + ">",
                std::string("'") + attr + "' is absurdly large (" + compact(x) + " m; at most 100 m)");
        return;
      }
    }
  };
  if (kind == "box") {
    positive("size", 3);
  } else if (kind == "cylinder") {
    positive("radius", 1);
    positive("length", 1);
  } else if (kind == "sphere") {
    positive("radius", 1);
  } else if (kind == "mesh") {
    const char* file = shape->Attribute("filename");
    if (!file || !*file) problem(shape, element + " <mesh>", "missing attribute 'filename'");
    if (shape->Attribute("scale")) {
      static const std::vector<double> one{1, 1, 1};
      if (numbers(shape, "scale", 3, element + " <mesh>", v, &one))
        for (double x : v) {
          if (x == 0.0) problem(shape, element + " <mesh>", "'scale' has a zero component");
          if (std::fabs(x) > kMaxMeshScale) {
            problem(shape, element + " <mesh>", "'scale' is absurdly large (" + compact(x) + "; at most 1000)");
            break;
          }
        }
    }
  } else {
    problem(shape, element, "unsupported geometry <" + kind + "> (box, cylinder, sphere or mesh)");
  }
}

void Loader::validateLink(XmlLink& link) {
  const std::string el = "link '" + link.name + "'";
  const XMLElement* e = link.element;
  if (const XMLElement* in = e->FirstChildElement("inertial")) {
    origin(in, el + " <inertial>");
    const XMLElement* mass = in->FirstChildElement("mass");
    double m = 0.0;
    if (!mass) problem(in, el + " <inertial>", "has no <mass>");
    else if (number(mass, "value", el + " <mass>", m, true) && m < 0.0)
      problem(mass, el, "mass must not be negative (" + std::to_string(m) + " kg)");
    else if (m > kMaxLinkMass_kg)
      problem(mass, el, "mass is absurdly large (" + compact(m) + " kg; at most 1e5 kg)");
    const XMLElement* inertia = in->FirstChildElement("inertia");
    if (!inertia) {
      problem(in, el + " <inertial>", "has no <inertia>");
    } else {
      for (const char* a : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}) {
        double x;
        number(inertia, a, el + " <inertia>", x, true);
      }
    }
  }
  for (const XMLElement* v = e->FirstChildElement("visual"); v; v = v->NextSiblingElement("visual"))
    validateGeometry(v, el + " <visual>");
  for (const XMLElement* c = e->FirstChildElement("collision"); c; c = c->NextSiblingElement("collision")) {
    validateGeometry(c, el + " <collision>");
    link.collisions.push_back(c);
  }
  if (const XMLElement* contact = e->FirstChildElement("contact")) {
    for (const XMLElement* c = contact->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string n = c->Name();
      if (n == "material") {
        const char* name = c->Attribute("name");
        if (!name) problem(c, el + " <contact>", "<material> needs a 'name'");
        else if (!options_.materials.has(name))
          problem(c, el + " <contact>", std::string("unknown contact material '") + name + "'");
      } else if (n == "lateral_friction" || n == "spinning_friction" || n == "rolling_friction" ||
                 n == "restitution") {
        double x;
        if (number(c, "value", el + " <contact> <" + n + ">", x, true) && x < 0.0)
          problem(c, el + " <contact>", "<" + n + "> must not be negative");
      }
      // Other PyBullet contact entries (stiffness, damping, ...) are ignored.
    }
  }
}

void Loader::validateJoint(XmlJoint& joint) {
  const std::string el = "joint '" + joint.name + "'";
  const XMLElement* e = joint.element;
  const char* type = e->Attribute("type");
  joint.type = type ? type : "";
  if (!type) problem(e, el, "missing attribute 'type'");
  else if (joint.type == "floating" || joint.type == "planar")
    problem(e, el, "type '" + joint.type + "' is not supported (revolute, continuous, prismatic or fixed)");
  else if (joint.type != "revolute" && joint.type != "continuous" && joint.type != "prismatic" && joint.type != "fixed")
    problem(e, el, "unknown joint type '" + joint.type + "'");
  for (const char* which : {"parent", "child"}) {
    const XMLElement* p = e->FirstChildElement(which);
    const char* link = p ? p->Attribute("link") : nullptr;
    if (!link) {
      problem(p ? p : e, el, std::string("missing <") + which + " link=\"...\">");
      continue;
    }
    auto it = link_index_.find(link);
    if (it == link_index_.end()) {
      problem(p, el, std::string(which) + " link '" + link + "' is not defined");
      continue;
    }
    (std::string(which) == "parent" ? joint.parent : joint.child) = link;
    (std::string(which) == "parent" ? joint.parent_link : joint.child_link) = it->second;
  }
  origin(e, el);
  if (const XMLElement* axis = e->FirstChildElement("axis")) {
    std::vector<double> a;
    if (numbers(axis, "xyz", 3, el + " <axis>", a) && std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) < 1e-12)
      problem(axis, el + " <axis>", "axis must not be zero");
  }
  const XMLElement* limit = e->FirstChildElement("limit");
  if (limit) {
    double lo = 0, hi = 0, x = 0;
    const bool lower_ok = number(limit, "lower", el + " <limit>", lo, false);  // both report
    const bool upper_ok = number(limit, "upper", el + " <limit>", hi, false);
    const bool ok = lower_ok && upper_ok;
    if (ok && (joint.type == "revolute" || joint.type == "prismatic") && lo > hi)
      problem(limit, el + " <limit>", "lower limit is above the upper limit");
    if (number(limit, "effort", el + " <limit>", x, joint.type == "revolute" || joint.type == "prismatic") && x < 0)
      problem(limit, el + " <limit>", "effort must not be negative");
    if (number(limit, "velocity", el + " <limit>", x, joint.type == "revolute" || joint.type == "prismatic") && x < 0)
      problem(limit, el + " <limit>", "velocity must not be negative");
  } else if (joint.type == "revolute" || joint.type == "prismatic") {
    problem(e, el, "a " + joint.type + " joint needs a <limit>");
  }
  if (const XMLElement* dyn = e->FirstChildElement("dynamics")) {
    double x;
    if (number(dyn, "damping", el + " <dynamics>", x, false) && x < 0)
      problem(dyn, el + " <dynamics>", "damping must not be negative");
    if (number(dyn, "friction", el + " <dynamics>", x, false) && x < 0)
      problem(dyn, el + " <dynamics>", "friction must not be negative");
  }
  if (const XMLElement* mimic = e->FirstChildElement("mimic")) {
    double x;
    number(mimic, "multiplier", el + " <mimic>", x, false, 1.0);
    number(mimic, "offset", el + " <mimic>", x, false, 0.0);
    const char* leader = mimic->Attribute("joint");
    if (!leader) problem(mimic, el + " <mimic>", "missing attribute 'joint'");
    else if (!joint_index_.count(leader)) problem(mimic, el + " <mimic>", std::string("mimics unknown joint '") + leader + "'");
    else if (leader == joint.name) problem(mimic, el + " <mimic>", "a joint cannot mimic itself");
    if (joint.type == "fixed") problem(mimic, el + " <mimic>", "a fixed joint cannot mimic another");
  }
}

void Loader::validateTree() {
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    XmlJoint& joint = joints_[j];
    if (joint.child_link < 0 || joint.parent_link < 0) continue;
    XmlLink& child = links_[static_cast<std::size_t>(joint.child_link)];
    if (joint.child_link == joint.parent_link) {
      problem(joint.element, "joint '" + joint.name + "'", "parent and child are the same link");
      continue;
    }
    if (child.parent_joint >= 0) {
      const XmlJoint& other = joints_[static_cast<std::size_t>(child.parent_joint)];
      problem(joint.element, "joint '" + joint.name + "'",
              "link '" + child.name + "' already has parent joint '" + other.name + "' (line " +
                  std::to_string(other.element->GetLineNum()) + "): a kinematic loop, which URDF cannot describe");
      continue;
    }
    child.parent_joint = static_cast<int>(j);
    links_[static_cast<std::size_t>(joint.parent_link)].child_joints.push_back(static_cast<int>(j));
  }
  if (!problems_.empty()) return;
  std::vector<int> roots;
  for (std::size_t i = 0; i < links_.size(); ++i)
    if (links_[i].parent_joint < 0) roots.push_back(static_cast<int>(i));
  if (roots.empty()) {
    problems_.add(SourceLocation{source_, 0, 0, ""}, "no root link: every link has a parent (a kinematic loop)");
    return;
  }
  if (roots.size() > 1) {
    std::string names;
    for (int r : roots) names += (names.empty() ? "'" : ", '") + links_[static_cast<std::size_t>(r)].name + "'";
    problem(links_[static_cast<std::size_t>(roots[1])].element, "link '" + links_[static_cast<std::size_t>(roots[1])].name + "'",
            "more than one root link (" + names + "): every link but one needs a parent joint");
    return;
  }
  root_ = roots[0];
  // Links not reachable from the root sit on a cycle.
  std::vector<bool> seen(links_.size(), false);
  std::vector<int> stack{root_};
  while (!stack.empty()) {
    const int l = stack.back();
    stack.pop_back();
    if (seen[static_cast<std::size_t>(l)]) continue;
    seen[static_cast<std::size_t>(l)] = true;
    for (int j : links_[static_cast<std::size_t>(l)].child_joints) stack.push_back(joints_[static_cast<std::size_t>(j)].child_link);
  }
  for (std::size_t i = 0; i < links_.size(); ++i)
    if (!seen[i])
      problem(links_[i].element, "link '" + links_[i].name + "'", "is on a kinematic loop (not reachable from the root)");
}

void Loader::validateExtensions(const XMLElement* robot) {
  std::set<std::string> pose_names;
  for (const XMLElement* ext = robot->FirstChildElement("grasplab"); ext; ext = ext->NextSiblingElement("grasplab")) {
    for (const XMLElement* c = ext->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string n = c->Name();
      std::vector<double> v;
      static const std::vector<double> zero{0, 0, 0};
      if (n == "natural_pose") {
        const char* name = c->Attribute("name");
        if (!name || !*name) problem(c, "<grasplab> <natural_pose>", "missing attribute 'name'");
        else if (!pose_names.insert(name).second) problem(c, "<grasplab> <natural_pose>", std::string("duplicate natural pose '") + name + "'");
        numbers(c, "xyz", 3, "<grasplab> <natural_pose>", v, &zero);
        numbers(c, "rpy", 3, "<grasplab> <natural_pose>", v, &zero);
      } else if (n == "grasp_site") {
        const char* name = c->Attribute("name");
        if (!name || !*name) problem(c, "<grasplab> <grasp_site>", "missing attribute 'name'");
        numbers(c, "xyz", 3, "<grasplab> <grasp_site>", v, &zero);
        numbers(c, "rpy", 3, "<grasplab> <grasp_site>", v, &zero);
      } else if (n == "support_surface") {
        const char* link = c->Attribute("link");
        if (!link || !link_index_.count(link)) problem(c, "<grasplab> <support_surface>", "needs 'link' naming a link of this robot");
        numbers(c, "xyz", 3, "<grasplab> <support_surface>", v, &zero);
        static const std::vector<double> up{0, 0, 1};
        if (numbers(c, "normal", 3, "<grasplab> <support_surface>", v, &up) && std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) < 1e-12)
          problem(c, "<grasplab> <support_surface>", "normal must not be zero");
      } else if (n == "disable_collisions") {
        for (const char* a : {"link1", "link2"}) {
          const char* link = c->Attribute(a);
          if (!link || !link_index_.count(link))
            problem(c, "<grasplab> <disable_collisions>", std::string("'") + a + "' must name a link of this robot");
        }
      } else {
        problem(c, "<grasplab>", "unknown element <" + n + "> (natural_pose, grasp_site, support_surface, disable_collisions)");
      }
    }
  }
}

bool Loader::inertial(const urdf::Link& ul, const XmlLink& xl, Inertial& out) {
  out = Inertial{};
  if (!ul.inertial) return true;
  const urdf::Inertial& in = *ul.inertial;
  out.mass_kg = in.mass;
  if (in.mass <= 0.0) return true;  // massless: checked by the caller where it matters
  const btTransform frame = toBullet(in.origin);
  btMatrix3x3 tensor(in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz);
  tensor = frame.getBasis() * tensor * frame.getBasis().transpose();  // into the link frame
  const Inertial principal = Inertial::fromTensor(in.mass, frame.getOrigin(), tensor);
  const btVector3& moments = principal.principal_moments;
  const double largest = std::max<double>({std::fabs(moments.x()), std::fabs(moments.y()), std::fabs(moments.z())});
  const double tolerance = 1e-9 * largest;
  const XMLElement* inertia_el = xl.element->FirstChildElement("inertial");
  const bool positive = moments.x() > 0 && moments.y() > 0 && moments.z() > 0;
  const bool triangle = moments.x() <= moments.y() + moments.z() + tolerance &&
                        moments.y() <= moments.x() + moments.z() + tolerance &&
                        moments.z() <= moments.x() + moments.y() + tolerance;
  if (!positive || !triangle) {
    std::ostringstream msg;
    msg << "non-physical inertia: principal moments (" << moments.x() << ", " << moments.y() << ", " << moments.z()
        << ") kg m^2 must be positive and each at most the sum of the other two";
    problem(inertia_el, "link '" + ul.name + "'", msg.str());
    return false;
  }
  out = principal;
  return true;
}

void Loader::readContact(Link& link, const XmlLink& xl) {
  const XMLElement* contact = xl.element->FirstChildElement("contact");
  if (contact) {
    for (const XMLElement* c = contact->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string n = c->Name();
      double v = 0.0;
      if (n == "material") link.contact_material = c->Attribute("name");
      else if (c->QueryDoubleAttribute("value", &v) == tinyxml2::XML_SUCCESS) {
        if (n == "lateral_friction") link.contact_overrides.lateral_friction = v;
        else if (n == "spinning_friction") link.contact_overrides.spinning_friction = v;
        else if (n == "rolling_friction") link.contact_overrides.rolling_friction = v;
        else if (n == "restitution") link.contact_overrides.restitution = v;
      }
    }
  }
  ContactCoefficients c = options_.materials.material(link.contact_material);
  const ContactOverrides& o = link.contact_overrides;
  if (o.lateral_friction) c.lateral_friction = *o.lateral_friction;
  if (o.spinning_friction) c.spinning_friction = *o.spinning_friction;
  if (o.rolling_friction) c.rolling_friction = *o.rolling_friction;
  if (o.restitution) c.restitution = *o.restitution;
  link.contact = c;
}

void Loader::addCollisions(int model_link, const btTransform& to_model_link, const XmlLink& xl, const urdf::Link& ul) {
  Link& link = model_->links[static_cast<std::size_t>(model_link)];
  const double margin = options_.collision_margin_m;
  for (std::size_t k = 0; k < ul.collision_array.size(); ++k) {
    const urdf::Collision& col = *ul.collision_array[k];
    const XMLElement* cel = k < xl.collisions.size() ? xl.collisions[k] : xl.element;
    const std::string el = "link '" + ul.name + "' <collision>";
    if (!col.geometry) continue;
    CollisionShape shape;
    shape.origin_in_link = to_model_link * toBullet(col.origin);
    shape.margin_m = margin;
    switch (col.geometry->type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(*col.geometry);
        shape.kind = ShapeKind::Box;
        shape.box_size = btVector3(b.dim.x, b.dim.y, b.dim.z);
        shape.margin_m = std::min(margin, 0.25 * 0.5 * std::min<double>({b.dim.x, b.dim.y, b.dim.z}));
        link.collisions.push_back(shape);
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& c = static_cast<const urdf::Cylinder&>(*col.geometry);
        shape.kind = ShapeKind::Cylinder;
        shape.radius_m = c.radius;
        shape.length_m = c.length;
        shape.margin_m = std::min(margin, 0.25 * std::min(c.radius, 0.5 * c.length));
        link.collisions.push_back(shape);
        break;
      }
      case urdf::Geometry::SPHERE: {
        shape.kind = ShapeKind::Sphere;
        shape.radius_m = static_cast<const urdf::Sphere&>(*col.geometry).radius;
        shape.margin_m = shape.radius_m;  // Bullet's sphere is all margin
        link.collisions.push_back(shape);
        break;
      }
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(*col.geometry);
        const XMLElement* mesh_el = cel->FirstChildElement("geometry") ? cel->FirstChildElement("geometry")->FirstChildElement("mesh") : cel;
        std::string why;
        const std::string path = options_.packages.resolve(m.filename, base_dir_, &why);
        if (path.empty()) {
          problem(mesh_el, el + " <mesh>", "cannot resolve '" + m.filename + "': " + why);
          break;
        }
        std::error_code ec;
        if (fs::file_size(path, ec) > options_.max_file_bytes) {
          problem(mesh_el, el + " <mesh>", "mesh file " + path + " is larger than the limit of " +
                                                std::to_string(options_.max_file_bytes) + " bytes");
          break;
        }
        std::ostringstream key;
        key.precision(17);
        key << path << '|' << m.scale.x << ' ' << m.scale.y << ' ' << m.scale.z;
        auto cached = mesh_cache_.find(key.str());
        if (cached == mesh_cache_.end()) {
          detail::MeshParts parts;
          std::string error;
          if (!detail::loadMeshParts(path, btVector3(m.scale.x, m.scale.y, m.scale.z), options_.max_mesh_vertices, parts, error)) {
            problem(mesh_el, el + " <mesh>", path + ": " + error);
            break;
          }
          cached = mesh_cache_.emplace(key.str(), std::move(parts.parts)).first;
        }
        int part_index = 0;
        for (const auto& points : cached->second) {
          CollisionShape hull = shape;
          hull.kind = ShapeKind::ConvexHull;
          hull.source = path;
          double applied = 0.0;
          if (!detail::shrunkConvexHull(points, margin, options_.max_hull_vertices, hull.hull_points, applied)) {
            problem(mesh_el, el + " <mesh>", path + ": part " + std::to_string(part_index) +
                                                  " is degenerate (flat or fewer than 4 points): no convex volume");
            break;
          }
          hull.margin_m = applied;
          link.collisions.push_back(std::move(hull));
          ++part_index;
        }
        break;
      }
    }
  }
}

void Loader::buildModel(const urdf::ModelInterface& urdf) {
  model_ = std::make_shared<RobotModel>();
  model_->name = urdf.getName();
  model_->source_file = source_;
  model_->collision_margin_m = options_.collision_margin_m;
  target_.assign(links_.size(), -1);
  to_target_.assign(links_.size(), btTransform::getIdentity());

  // Depth first from the root, children in file order.
  std::vector<int> order;
  std::vector<int> stack{root_};
  while (!stack.empty()) {
    const int l = stack.back();
    stack.pop_back();
    order.push_back(l);
    const auto& children = links_[static_cast<std::size_t>(l)].child_joints;
    for (auto it = children.rbegin(); it != children.rend(); ++it) stack.push_back(joints_[static_cast<std::size_t>(*it)].child_link);
  }

  std::map<std::string, int> model_joint_of;  // URDF joint name -> model joint index
  for (int l : order) {
    const XmlLink& xl = links_[static_cast<std::size_t>(l)];
    urdf::LinkConstSharedPtr ul = urdf.getLink(xl.name);
    if (!ul) {
      problem(xl.element, "link '" + xl.name + "'", "urdfdom did not read this link");
      continue;
    }
    Inertial in;
    if (!inertial(*ul, xl, in)) continue;
    const std::string el = "link '" + xl.name + "'";
    if (xl.parent_joint < 0) {  // root
      Link link;
      link.name = xl.name;
      link.inertial = in;
      link.source_line = xl.element->GetLineNum();
      readContact(link, xl);
      model_->links.push_back(link);
      target_[static_cast<std::size_t>(l)] = 0;
      addCollisions(0, btTransform::getIdentity(), xl, *ul);
      continue;
    }
    const XmlJoint& xj = joints_[static_cast<std::size_t>(xl.parent_joint)];
    urdf::JointConstSharedPtr uj = urdf.getJoint(xj.name);
    const int parent_target = target_[static_cast<std::size_t>(xj.parent_link)];
    if (!uj || parent_target < 0) continue;
    const btTransform joint_origin = to_target_[static_cast<std::size_t>(xj.parent_link)] * toBullet(uj->parent_to_joint_origin_transform);
    const bool fixed = uj->type == urdf::Joint::FIXED;
    if (fixed && in.mass_kg <= 0.0) {
      // Fold a massless link on a fixed joint into its parent; keep it as a named frame.
      target_[static_cast<std::size_t>(l)] = parent_target;
      to_target_[static_cast<std::size_t>(l)] = joint_origin;
      model_->frames.push_back(Frame{xl.name, parent_target, joint_origin});
      addCollisions(parent_target, joint_origin, xl, *ul);
      continue;
    }
    Link& root = model_->links.front();
    if (fixed && parent_target == 0 && root.inertial.mass_kg <= 0.0 && root.collisions.empty()) {
      // A massless root without geometry (ROS's `base_link` frame) welded to a massive link: the
      // root is that link, its mass, inertia, geometry and contact material, at the joint's
      // origin; the link's name stays as a frame. Otherwise a free body would have a root of no
      // mass (refused: Bullet's floating base needs one), and a fixed one an extra link.
      target_[static_cast<std::size_t>(l)] = 0;
      to_target_[static_cast<std::size_t>(l)] = joint_origin;
      model_->frames.push_back(Frame{xl.name, 0, joint_origin});
      root.inertial = in;
      root.inertial.principal_frame = joint_origin * in.principal_frame;
      root.contact_material = "default";
      root.contact_overrides = ContactOverrides{};
      readContact(root, xl);
      addCollisions(0, joint_origin, xl, *ul);
      continue;
    }
    if (in.mass_kg <= 0.0) {
      problem(xl.element, el, "a link on a movable joint ('" + xj.name + "') needs a positive mass (got " +
                                  std::to_string(in.mass_kg) + " kg)");
      continue;
    }
    Joint joint;
    joint.name = xj.name;
    joint.source_line = xj.element->GetLineNum();
    joint.parent_link = parent_target;
    joint.child_link = static_cast<int>(model_->links.size());
    joint.origin = joint_origin;
    switch (uj->type) {
      case urdf::Joint::REVOLUTE: joint.type = JointType::Revolute; break;
      case urdf::Joint::CONTINUOUS: joint.type = JointType::Continuous; break;
      case urdf::Joint::PRISMATIC: joint.type = JointType::Prismatic; break;
      default: joint.type = JointType::Fixed; break;
    }
    if (joint.movable()) {
      joint.axis = btVector3(uj->axis.x, uj->axis.y, uj->axis.z).normalized();
      if (uj->limits) {
        joint.effort_limit = uj->limits->effort;
        joint.velocity_limit = uj->limits->velocity;
        if (joint.type != JointType::Continuous) {
          joint.has_limits = true;
          joint.lower = uj->limits->lower;
          joint.upper = uj->limits->upper;
        }
      }
      if (uj->dynamics) {
        joint.damping = uj->dynamics->damping;
        joint.friction = uj->dynamics->friction;
      }
    }
    Link link;
    link.name = xl.name;
    link.inertial = in;
    link.parent_joint = static_cast<int>(model_->joints.size());
    link.source_line = xl.element->GetLineNum();
    readContact(link, xl);
    model_->links[static_cast<std::size_t>(parent_target)].child_joints.push_back(link.parent_joint);
    model_joint_of[joint.name] = link.parent_joint;
    model_->joints.push_back(joint);
    model_->links.push_back(link);
    target_[static_cast<std::size_t>(l)] = joint.child_link;
    addCollisions(joint.child_link, btTransform::getIdentity(), xl, *ul);
  }
  if (!problems_.empty()) return;

  // Mimic couplings (after every joint exists).
  for (Joint& joint : model_->joints) {
    urdf::JointConstSharedPtr uj = urdf.getJoint(joint.name);
    if (!uj || !uj->mimic) continue;
    const XMLElement* mel = joints_[static_cast<std::size_t>(joint_index_.at(joint.name))].element->FirstChildElement("mimic");
    auto it = model_joint_of.find(uj->mimic->joint_name);
    const std::string el = "joint '" + joint.name + "' <mimic>";
    if (it == model_joint_of.end() || !model_->joints[static_cast<std::size_t>(it->second)].movable()) {
      problem(mel, el, "mimics '" + uj->mimic->joint_name + "', which is not a movable joint");
      continue;
    }
    joint.mimic = Mimic{it->second, uj->mimic->multiplier, uj->mimic->offset};
  }
  for (const Joint& joint : model_->joints) {
    if (joint.mimic && model_->joints[static_cast<std::size_t>(joint.mimic->leader_joint)].mimic) {
      const XMLElement* mel = joints_[static_cast<std::size_t>(joint_index_.at(joint.name))].element->FirstChildElement("mimic");
      problem(mel, "joint '" + joint.name + "' <mimic>", "mimics a joint that itself mimics another (not supported)");
    }
  }
}

std::shared_ptr<const RobotModel> Loader::run() {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml_.c_str(), xml_.size()) != tinyxml2::XML_SUCCESS) {
    problems_.add(SourceLocation{source_, doc.ErrorLineNum(), 0, ""},
                  std::string("malformed XML: ") + (doc.ErrorStr() ? doc.ErrorStr() : "parse error"));
    problems_.throwIfAny();
  }
  const XMLElement* robot = doc.RootElement();
  if (!robot || std::string(robot->Name()) != "robot") {
    problems_.add(SourceLocation{source_, robot ? robot->GetLineNum() : 1, 0, ""}, "the root element must be <robot>");
    problems_.throwIfAny();
  }
  if (!robot->Attribute("name")) problem(robot, "<robot>", "missing attribute 'name'");
  for (const XMLElement* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link")) {
    const char* name = e->Attribute("name");
    if (!name || !*name) {
      problem(e, "<link>", "missing attribute 'name'");
      continue;
    }
    auto [it, inserted] = link_index_.emplace(name, static_cast<int>(links_.size()));
    if (!inserted) {
      problem(e, std::string("link '") + name + "'", "duplicate link name (first defined on line " +
                                                         std::to_string(links_[static_cast<std::size_t>(it->second)].element->GetLineNum()) + ")");
      continue;
    }
    links_.push_back(XmlLink{name, e, {}, -1, {}});
  }
  if (links_.empty()) problem(robot, "<robot>", "has no <link>");
  for (const XMLElement* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    const char* name = e->Attribute("name");
    if (!name || !*name) {
      problem(e, "<joint>", "missing attribute 'name'");
      continue;
    }
    auto [it, inserted] = joint_index_.emplace(name, static_cast<int>(joints_.size()));
    if (!inserted) {
      problem(e, std::string("joint '") + name + "'", "duplicate joint name (first defined on line " +
                                                          std::to_string(joints_[static_cast<std::size_t>(it->second)].element->GetLineNum()) + ")");
      continue;
    }
    joints_.push_back(XmlJoint{name, e, "", "", "", -1, -1});
  }
  for (XmlLink& l : links_) validateLink(l);
  for (XmlJoint& j : joints_) validateJoint(j);
  validateExtensions(robot);
  problems_.throwIfAny();
  validateTree();
  problems_.throwIfAny();

  urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml_);
  if (!urdf) {
    problems_.add(SourceLocation{source_, 0, 0, ""}, "urdfdom could not parse the file (see its messages above)");
    problems_.throwIfAny();
  }
  buildModel(*urdf);
  problems_.throwIfAny();

  // Extensions that refer to links, resolved through folding.
  for (const XMLElement* ext = robot->FirstChildElement("grasplab"); ext; ext = ext->NextSiblingElement("grasplab")) {
    for (const XMLElement* c = ext->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string n = c->Name();
      std::vector<double> xyz{0, 0, 0}, rpy{0, 0, 0}, normal{0, 0, 1};
      parseNumbers(c->Attribute("xyz") ? c->Attribute("xyz") : "0 0 0", xyz);
      if (n == "natural_pose") {
        parseNumbers(c->Attribute("rpy") ? c->Attribute("rpy") : "0 0 0", rpy);
        model_->natural_poses.push_back(NaturalPose{c->Attribute("name"), transformFromRpy(btVector3(xyz[0], xyz[1], xyz[2]), btVector3(rpy[0], rpy[1], rpy[2]))});
      } else if (n == "grasp_site") {
        parseNumbers(c->Attribute("rpy") ? c->Attribute("rpy") : "0 0 0", rpy);
        model_->grasp_sites.push_back(GraspSite{c->Attribute("name"), transformFromRpy(btVector3(xyz[0], xyz[1], xyz[2]), btVector3(rpy[0], rpy[1], rpy[2]))});
      } else if (n == "support_surface") {
        parseNumbers(c->Attribute("normal") ? c->Attribute("normal") : "0 0 1", normal);
        const int l = link_index_.at(c->Attribute("link"));
        const btTransform& t = to_target_[static_cast<std::size_t>(l)];
        model_->support_surfaces.push_back(SupportSurface{target_[static_cast<std::size_t>(l)], t * btVector3(xyz[0], xyz[1], xyz[2]),
                                                          (t.getBasis() * btVector3(normal[0], normal[1], normal[2])).normalized()});
      } else if (n == "disable_collisions") {
        int a = target_[static_cast<std::size_t>(link_index_.at(c->Attribute("link1")))];
        int b = target_[static_cast<std::size_t>(link_index_.at(c->Attribute("link2")))];
        if (a != b) model_->disabled_collisions.emplace_back(std::min(a, b), std::max(a, b));
      }
    }
  }
  return model_;
}

}  // namespace

std::shared_ptr<const RobotModel> loadUrdfString(const std::string& xml, const std::string& source_name,
                                                 const std::string& base_dir, const UrdfLoadOptions& options) {
  Loader loader(xml, source_name, base_dir, options);
  return loader.run();
}

std::shared_ptr<const RobotModel> loadUrdfFile(const std::string& path, const UrdfLoadOptions& options) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(SourceLocation{path, 0, 0, ""}, "no such file");
  const auto size = fs::file_size(path, ec);
  if (ec) throw InputError(SourceLocation{path, 0, 0, ""}, "cannot read the file: " + ec.message());
  if (size > options.max_file_bytes)
    throw InputError(SourceLocation{path, 0, 0, ""}, "file is larger than the limit of " + std::to_string(options.max_file_bytes) + " bytes");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(SourceLocation{path, 0, 0, ""}, "cannot open the file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string base = fs::path(path).parent_path().string();
  return loadUrdfString(text.str(), path, base.empty() ? "." : base, options);
}

}  // namespace grasplab

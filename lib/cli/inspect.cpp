// grasplab inspect FILE.urdf [--json]
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "commands.hpp"
#include "grasplab/assets.hpp"
#include "grasplab/mass_properties.hpp"
#include "grasplab/resting_poses.hpp"
#include "grasplab/scene.hpp"
#include "grasplab/urdf_loader.hpp"

namespace grasplab::cli {

namespace {

nlohmann::json vec(const btVector3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

// URDF roll, pitch, yaw (rad) of a rotation.
btVector3 rpy(const btTransform& t) {
  btScalar r, p, y;
  t.getBasis().getEulerZYX(y, p, r);
  return btVector3(r, p, y);
}

nlohmann::json pose(const btTransform& t) { return {{"xyz", vec(t.getOrigin())}, {"rpy", vec(rpy(t))}}; }

// The support surfaces a study would use with this URDF as its table: those declared, or else,
// for a body without joints, the computed top of its collision geometry (topSupportSurface);
// `computed` says which.
std::vector<SupportSurface> tableSurfaces(const RobotModel& m, bool& computed) {
  computed = m.support_surfaces.empty();
  if (!computed) return m.support_surfaces;
  if (m.dof() > 0) return {};  // a robot, not a table
  const std::optional<SupportSurface> top = topSupportSurface(m);
  return top ? std::vector<SupportSurface>{*top} : std::vector<SupportSurface>{};
}

nlohmann::json toJson(const RobotModel& m, bool as_object) {
  nlohmann::json links = nlohmann::json::array();
  for (const Link& l : m.links) {
    nlohmann::json shapes = nlohmann::json::array();
    for (const CollisionShape& c : l.collisions) {
      nlohmann::json s{{"kind", toString(c.kind)}, {"origin", pose(c.origin_in_link)}, {"margin_m", c.margin_m}};
      if (c.kind == ShapeKind::Box) s["size_m"] = vec(c.box_size);
      if (c.kind == ShapeKind::Cylinder) s["radius_m"] = c.radius_m, s["length_m"] = c.length_m;
      if (c.kind == ShapeKind::Sphere) s["radius_m"] = c.radius_m;
      if (c.kind == ShapeKind::ConvexHull) s["hull_vertices"] = c.hull_points.size(), s["source"] = c.source;
      shapes.push_back(s);
    }
    links.push_back({{"name", l.name},
                     {"mass_kg", l.inertial.mass_kg},
                     {"com_m", vec(l.inertial.principal_frame.getOrigin())},
                     {"principal_moments_kgm2", vec(l.inertial.principal_moments)},
                     {"parent_joint", l.parent_joint < 0 ? nlohmann::json() : nlohmann::json(m.joints[static_cast<std::size_t>(l.parent_joint)].name)},
                     {"contact_material", l.contact_material},
                     {"lateral_friction", l.contact.lateral_friction},
                     {"collision_shapes", shapes}});
  }
  nlohmann::json joints = nlohmann::json::array();
  for (const Joint& j : m.joints) {
    nlohmann::json o{{"name", j.name},
                     {"type", toString(j.type)},
                     {"parent", m.links[static_cast<std::size_t>(j.parent_link)].name},
                     {"child", m.links[static_cast<std::size_t>(j.child_link)].name},
                     {"origin", pose(j.origin)}};
    if (j.movable()) o["axis"] = vec(j.axis);
    if (j.has_limits) o["lower"] = j.lower, o["upper"] = j.upper;
    if (j.movable()) o["effort_limit"] = j.effort_limit, o["velocity_limit"] = j.velocity_limit;
    if (j.movable()) o["damping"] = j.damping, o["friction"] = j.friction;  // URDF <dynamics>, applied
    o["mimic"] = j.mimic ? nlohmann::json{{"joint", m.joints[static_cast<std::size_t>(j.mimic->leader_joint)].name},
                                          {"multiplier", j.mimic->multiplier},
                                          {"offset", j.mimic->offset}}
                         : nlohmann::json();
    joints.push_back(o);
  }
  nlohmann::json frames = nlohmann::json::array();
  for (const Frame& f : m.frames)
    frames.push_back({{"name", f.name}, {"link", m.links[static_cast<std::size_t>(f.link)].name}, {"origin", pose(f.in_link)}});
  nlohmann::json poses = nlohmann::json::array();
  for (const NaturalPose& p : m.natural_poses) poses.push_back({{"name", p.name}, {"on_surface", pose(p.on_surface)}});
  nlohmann::json resting = nlohmann::json::array();
  nlohmann::json site;
  if (as_object) site = pose(graspSiteInLink(m));
  if (as_object)
    for (const RestingPose& r : computeRestingPoses(m))
      resting.push_back({{"name", r.pose.name},
                         {"on_surface", pose(r.pose.on_surface)},
                         {"probability", r.probability},
                         {"com_height_m", r.com_height_m},
                         {"tipping_margin_m", r.tipping_margin_m}});
  bool computed_top = false;
  nlohmann::json surfaces = nlohmann::json::array();
  for (const SupportSurface& t : tableSurfaces(m, computed_top))
    surfaces.push_back({{"link", m.links[static_cast<std::size_t>(t.link)].name}, {"point_m", vec(t.point)}, {"normal", vec(t.normal)},
                        {"computed", computed_top}});
  return {{"name", m.name},          {"source", m.source_file},
          {"support_surfaces", surfaces},
          {"links", links},          {"joints", joints},
          {"frames", frames},        {"natural_poses", poses},
          {"computed_resting_poses", resting}, {"grasp_site", site},
          {"inertia_checks", checkInertia(m)},
          {"dof", m.dof()},          {"independent_dof", m.independentDof()},
          {"total_mass_kg", m.totalMass()}};
}

// Declared natural poses, and for an object (a body without joints, or any with --as-object) the
// grasp site and the resting poses computed from its collision geometry, joints at 0 (what a study
// uses when none is declared).
void printPoses(const RobotModel& m, bool as_object) {
  if (!m.natural_poses.empty()) {
    std::cout << "\nnatural poses (declared)        xyz m, rpy rad\n";
    for (const NaturalPose& p : m.natural_poses) {
      const btVector3 o = p.on_surface.getOrigin(), a = rpy(p.on_surface);
      std::cout << "  " << std::left << std::setw(28) << p.name << std::right << std::setprecision(4) << o.x() << ' ' << o.y()
                << ' ' << o.z() << "   " << a.x() << ' ' << a.y() << ' ' << a.z() << '\n';
    }
  }
  if (!as_object) return;
  const btTransform site = graspSiteInLink(m);
  const btVector3 o = site.getOrigin(), x = site.getBasis().getColumn(0);
  std::cout << "\ngrasp site" << (m.grasp_sites.empty() ? " (default: the centre of mass, x along the long axis)" : " '" + m.grasp_sites.front().name + "'")
            << std::setprecision(4) << ": at " << o.x() << ' ' << o.y() << ' ' << o.z() << " m, x axis " << x.x() << ' ' << x.y() << ' '
            << x.z() << '\n';
  const std::vector<RestingPose> resting = computeRestingPoses(m);
  std::cout << "\nresting poses (computed from the collision geometry" << (m.natural_poses.empty() ? "; used by studies" : "")
            << ")\n  name      probability  com height m  tipping margin m  xyz m, rpy rad\n";
  for (const RestingPose& r : resting) {
    const btVector3 o = r.pose.on_surface.getOrigin(), a = rpy(r.pose.on_surface);
    std::cout << "  " << std::left << std::setw(10) << r.pose.name << std::right << std::setprecision(3) << std::setw(11)
              << r.probability << std::setprecision(4) << std::setw(14) << r.com_height_m << std::setw(18) << r.tipping_margin_m
              << "  " << o.x() << ' ' << o.y() << ' ' << o.z() << "   " << a.x() << ' ' << a.y() << ' ' << a.z() << '\n';
  }
  if (resting.empty()) std::cout << "  none (no collision geometry with volume)\n";
}

void printText(const RobotModel& m, bool as_object) {
  std::cout << "robot " << m.name << "  (" << m.source_file << ")\n"
            << "links " << m.links.size() << ", joints " << m.joints.size() << ", degrees of freedom " << m.dof()
            << " (" << m.independentDof() << " independent), total mass " << std::fixed << std::setprecision(4)
            << m.totalMass() << " kg\n\n";
  std::cout << std::left << std::setw(26) << "link" << std::right << std::setw(10) << "mass kg" << "  shapes\n";
  for (const Link& l : m.links) {
    std::cout << std::left << std::setw(26) << l.name << std::right << std::setw(10) << std::setprecision(4)
              << l.inertial.mass_kg << "  ";
    for (std::size_t i = 0; i < l.collisions.size(); ++i) std::cout << (i ? ", " : "") << toString(l.collisions[i].kind);
    if (l.collisions.empty()) std::cout << "-";
    std::cout << "  [" << l.contact_material << "]\n";
  }
  std::cout << '\n' << std::left << std::setw(30) << "joint" << std::setw(11) << "type" << "parent -> child, axis, limits\n";
  for (const Joint& j : m.joints) {
    std::cout << std::left << std::setw(30) << j.name << std::setw(11) << toString(j.type)
              << m.links[static_cast<std::size_t>(j.parent_link)].name << " -> " << m.links[static_cast<std::size_t>(j.child_link)].name;
    if (j.movable())
      std::cout << std::setprecision(3) << ", axis (" << j.axis.x() << ' ' << j.axis.y() << ' ' << j.axis.z() << ')';
    if (j.has_limits) std::cout << ", [" << j.lower << ", " << j.upper << ']';
    if (j.mimic)
      std::cout << ", mimics " << m.joints[static_cast<std::size_t>(j.mimic->leader_joint)].name << " x" << j.mimic->multiplier
                << (j.mimic->offset != 0 ? " + offset" : "");
    if (j.damping > 0) std::cout << ", damping " << j.damping;
    if (j.friction > 0) std::cout << ", friction " << j.friction;
    std::cout << '\n';
  }
  if (!m.frames.empty()) {
    std::cout << "\nframes (links folded into others: massless links on fixed joints, a massive link welded to a massless root):";
    for (const Frame& f : m.frames) std::cout << ' ' << f.name;
    std::cout << '\n';
  }
  // The declared inertia against the collision geometry's (mass_properties.hpp).
  const std::vector<std::string> concerns = checkInertia(m);
  std::cout << "\ninertia against the collision geometry (uniform density): "
            << (concerns.empty() ? "consistent\n" : std::to_string(concerns.size()) + " concern(s)\n");
  for (const std::string& c : concerns) std::cout << "  " << c << '\n';
  bool computed_top = false;
  const std::vector<SupportSurface> surfaces = tableSurfaces(m, computed_top);
  if (computed_top && surfaces.empty()) return printPoses(m, as_object);
  std::cout << "\nsupport surfaces" << (computed_top ? " (none declared; the top of the collision geometry, which a study stands objects on when this is its table)" : " (declared)") << '\n';
  for (std::size_t k = 0; k < surfaces.size(); ++k) {
    const SupportSurface& t = surfaces[k];
    std::cout << "  " << k << ": link " << m.links[static_cast<std::size_t>(t.link)].name << std::setprecision(4) << ", at " << t.point.x() << ' '
              << t.point.y() << ' ' << t.point.z() << " m, normal " << t.normal.x() << ' ' << t.normal.y() << ' ' << t.normal.z() << '\n';
  }
  printPoses(m, as_object);
}

}  // namespace

Action addInspect(CLI::App& app, const CommonOptions& common) {
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto as_object = std::make_shared<bool>(false);
  app.add_option("file", *file, "URDF file")->required();
  app.add_flag("--json", *json, "machine-readable output (links, joints, dof, total_mass_kg, ...)");
  app.add_flag("--as-object", *as_object,
               "show the grasp site and computed resting poses (joints at 0) for a body with joints too, as a study would use them for an object");
  return [file, json, as_object, &common]() {
    std::string assets = common.assets.empty() ? defaultAssetDirectory() : common.assets;
    const UrdfLoadOptions options = defaultLoadOptions(assets, common.package_path);
    const auto model = loadUrdfFile(*file, options);
    const std::optional<Diagnostic> not_free = freeBodyProblem(*model);
    if (*as_object && not_free) throw InputError({*not_free});
    const bool object = (*as_object || model->dof() == 0) && !not_free;
    if (*json) std::cout << toJson(*model, object).dump(2) << '\n';
    else printText(*model, object);
    return 0;
  };
}

}  // namespace grasplab::cli

#include "grasplab/experiment_toml.hpp"

#include <cmath>
#include <fstream>
#include <algorithm>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <toml++/toml.h>

namespace grasplab {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Reads one TOML table against a schema: every key must be claimed by a getter; the rest are
// reported as unknown (with the closest known key) by finish().
class TableReader {
 public:
  TableReader(const std::string& file, const toml::table& table, std::string path, DiagnosticList& problems)
      : file_(file), table_(table), path_(std::move(path)), problems_(problems) {}

  SourceLocation at(const toml::node& node, const std::string& key) const {
    const auto& b = node.source().begin;
    return SourceLocation{file_, static_cast<int>(b.line), static_cast<int>(b.column), qualified(key)};
  }
  SourceLocation here() const { return at(table_, ""); }
  std::string qualified(const std::string& key) const {
    if (key.empty()) return path_;
    return path_.empty() ? key : path_ + "." + key;
  }
  void error(const toml::node& node, const std::string& key, const std::string& message) {
    problems_.add(at(node, key), message);
  }

  bool has(const std::string& key) const { return table_.contains(key); }
  DiagnosticList& problems() { return problems_; }

  const toml::node* claim(const std::string& key) {
    known_.insert(key);
    return table_.get(key);
  }

  // A finite real in [lo, hi]; integers are accepted. Returns whether the key was present.
  bool real(const std::string& key, double& out, double lo = -kInf, double hi = kInf, const std::string& unit = "") {
    const toml::node* n = claim(key);
    if (!n) return false;
    std::optional<double> v = n->value<double>();
    if (!v || n->is_boolean()) {
      error(*n, key, "must be a number" + (unit.empty() ? std::string() : " (" + unit + ")"));
      return false;
    }
    if (!std::isfinite(*v)) {
      error(*n, key, "must be finite (got " + std::string(std::isnan(*v) ? "nan" : "inf") + ")");
      return false;
    }
    if (*v < lo || *v > hi) {
      std::ostringstream s;
      s << "must be in [" << lo << ", " << hi << "]" << (unit.empty() ? "" : " " + unit) << " (got " << *v << ")";
      error(*n, key, s.str());
      return false;
    }
    out = *v;
    return true;
  }

  // Which spelling of an angle key the table uses: STEM_deg (scale kDeg) or STEM_rad (1). Both
  // are claimed; giving both is an error (returns false).
  bool angleKey(const std::string& stem, std::string& key, double& scale) {
    known_.insert(stem + "_rad");
    known_.insert(stem + "_deg");
    const bool has_deg = table_.contains(stem + "_deg");
    if (has_deg && table_.contains(stem + "_rad")) {
      error(*table_.get(stem + "_deg"), stem + "_deg", "give " + stem + "_rad or " + stem + "_deg, not both");
      return false;
    }
    key = stem + (has_deg ? "_deg" : "_rad");
    scale = has_deg ? kDeg : 1.0;
    return true;
  }

  // An angle given as KEY_rad or KEY_deg (not both), stored in rad; bounds in rad.
  bool angle(const std::string& stem, double& out_rad, double lo_rad = -kInf, double hi_rad = kInf) {
    std::string key;
    double scale = 1.0;
    if (!angleKey(stem, key, scale)) return false;
    double v = 0.0;
    if (!real(key, v, lo_rad / scale, hi_rad / scale, scale == 1.0 ? "rad" : "deg")) return false;
    out_rad = v * scale;
    return true;
  }

  bool integer(const std::string& key, std::int64_t& out, std::int64_t lo, std::int64_t hi) {
    const toml::node* n = claim(key);
    if (!n) return false;
    std::optional<std::int64_t> v = n->is_integer() ? n->value<std::int64_t>() : std::nullopt;
    if (!v) {
      error(*n, key, "must be an integer");
      return false;
    }
    if (*v < lo || *v > hi) {
      error(*n, key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " + std::to_string(*v) + ")");
      return false;
    }
    out = *v;
    return true;
  }
  bool integer(const std::string& key, int& out, int lo, int hi) {
    std::int64_t v = 0;
    if (!integer(key, v, lo, hi)) return false;
    out = static_cast<int>(v);
    return true;
  }

  bool boolean(const std::string& key, bool& out) {
    const toml::node* n = claim(key);
    if (!n) return false;
    if (!n->is_boolean()) {
      error(*n, key, "must be true or false");
      return false;
    }
    out = *n->value<bool>();
    return true;
  }

  // A string that must be one of `allowed` (reported at the value otherwise).
  bool choice(const std::string& key, std::string& out, const std::vector<std::string>& allowed, const std::string& what) {
    const toml::node* n = table_.get(key);
    if (!text(key, out)) return false;
    if (std::find(allowed.begin(), allowed.end(), out) != allowed.end()) return true;
    error(*n, key, what + " (got \"" + out + "\")");
    return false;
  }

  // Whether the table gives `key` as a string (nothing is claimed).
  bool isString(const std::string& key) const {
    const toml::node* n = table_.get(key);
    return n && n->is_string();
  }

  bool text(const std::string& key, std::string& out, bool allow_empty = false) {
    const toml::node* n = claim(key);
    if (!n) return false;
    if (!n->is_string()) {
      error(*n, key, "must be a string");
      return false;
    }
    std::string v = *n->value<std::string>();
    if (v.empty() && !allow_empty) {
      error(*n, key, "must not be empty");
      return false;
    }
    out = std::move(v);
    return true;
  }

  // A fixed-size array of finite reals, each in [lo, hi].
  template <std::size_t N>
  bool reals(const std::string& key, std::array<double, N>& out, double lo = -kInf, double hi = kInf) {
    std::vector<double> v;
    if (!realList(key, v, lo, hi, N, N)) return false;
    std::copy(v.begin(), v.end(), out.begin());
    return true;
  }
  bool realList(const std::string& key, std::vector<double>& out, double lo, double hi, std::size_t min_n, std::size_t max_n) {
    const toml::node* n = claim(key);
    if (!n) return false;
    const toml::array* a = n->as_array();
    if (!a || a->size() < min_n || a->size() > max_n) {
      error(*n, key, min_n == max_n ? "must be an array of " + std::to_string(min_n) + " numbers"
                                    : "must be an array of " + std::to_string(min_n) + " to " + std::to_string(max_n) + " numbers");
      return false;
    }
    std::vector<double> v;
    for (const toml::node& e : *a) {
      std::optional<double> x = e.value<double>();
      if (!x || e.is_boolean() || !std::isfinite(*x) || *x < lo || *x > hi) {
        std::ostringstream s;
        s << "elements must be finite numbers in [" << lo << ", " << hi << "]";
        error(e, key, s.str());
        return false;
      }
      v.push_back(*x);
    }
    out = std::move(v);
    return true;
  }
  // An angle pair [lo, hi] given as KEY_rad or KEY_deg.
  bool angleRange(const std::string& stem, std::array<double, 2>& out, double bound_rad) {
    std::string key;
    double scale = 1.0;
    if (!angleKey(stem, key, scale)) return false;
    std::array<double, 2> v{};
    if (!reals(key, v, -bound_rad / scale, bound_rad / scale)) return false;
    if (v[0] > v[1]) {
      error(*table_.get(key), key, "must be [low, high] with low <= high");
      return false;
    }
    out = {v[0] * scale, v[1] * scale};
    return true;
  }

  bool strings(const std::string& key, std::vector<std::string>& out) {
    const toml::node* n = claim(key);
    if (!n) return false;
    const toml::array* a = n->as_array();
    if (!a) {
      error(*n, key, "must be an array of strings");
      return false;
    }
    std::vector<std::string> v;
    for (const toml::node& e : *a) {
      if (!e.is_string()) {
        error(e, key, "elements must be strings");
        return false;
      }
      v.push_back(*e.value<std::string>());
    }
    out = std::move(v);
    return true;
  }

  // A reader of a subtable of this one (messages name it as this table's KEY).
  TableReader child(const toml::table& table, const std::string& key) { return TableReader(file_, table, qualified(key), problems_); }

  const toml::table* subtable(const std::string& key) {
    const toml::node* n = claim(key);
    if (!n) return nullptr;
    const toml::table* t = n->as_table();
    if (!t) error(*n, key, "must be a table");
    return t;
  }

  // Reports keys nobody claimed.
  void finish() {
    std::vector<std::string> known(known_.begin(), known_.end());
    for (const auto& [k, node] : table_) {
      const std::string key(k.str());
      if (known_.count(key)) continue;
      const std::string near = closestMatch(key, known);
      const auto& b = k.source().begin;
      problems_.add(SourceLocation{file_, static_cast<int>(b.line), static_cast<int>(b.column), qualified(key)},
                    "unknown key" + (near.empty() ? std::string() : " (did you mean '" + near + "'?)"));
    }
  }

 private:
  const std::string& file_;
  const toml::table& table_;
  std::string path_;
  DiagnosticList& problems_;
  std::set<std::string> known_;
};

void readStudy(TableReader& r, ExperimentSpec& spec) {
  r.text("name", spec.name);
  std::int64_t seed = 0;
  if (r.integer("seed", seed, 0, std::numeric_limits<std::int64_t>::max())) spec.seed = static_cast<std::uint64_t>(seed);
  r.integer("trials_per_condition", spec.trials_per_condition, 1, 1000000);
  r.boolean("grant_ground_truth", spec.grant_ground_truth);
  r.text("assets", spec.asset_directory);
  r.finish();
}

void readPhysics(TableReader& r, PhysicsSettings& p) {
  r.real("time_step_s", p.time_step_s, 1e-5, 0.02, "s");
  r.reals("gravity_mps2", p.gravity_mps2, -100.0, 100.0);
  r.integer("solver_iterations", p.solver_iterations, 1, 10000);
  r.real("solver_residual_threshold", p.solver_residual_threshold, 0.0, 1.0);
  r.real("solver_relaxation", p.solver_relaxation, 0.1, 1.99);
  r.real("joint_erp", p.joint_erp, 0.0, 1.0);
  r.real("contact_erp", p.contact_erp, 0.0, 1.0);
  r.real("friction_erp", p.friction_erp, 0.0, 1.0);
  r.boolean("soft_contact_friction_anchors", p.soft_contact_friction_anchors);
  std::string capsules;
  if (r.has("capsule_colliders") &&
      r.choice("capsule_colliders", capsules, {"parts", "fused_on_rigid_links", "fused"},
               "must be \"parts\", \"fused_on_rigid_links\" or \"fused\""))
    p.capsule_colliders = capsules == "fused"                  ? PhysicsSettings::CapsuleColliders::Fused
                          : capsules == "fused_on_rigid_links" ? PhysicsSettings::CapsuleColliders::FusedOnRigidLinks
                                                               : PhysicsSettings::CapsuleColliders::Parts;
  r.real("linear_slop_m", p.linear_slop_m, 0.0, 0.01, "m");
  r.real("warmstarting_factor", p.warmstarting_factor, 0.0, 1.0);
  r.real("collision_margin_m", p.collision_margin_m, 0.0, 0.02, "m");
  r.integer("max_hull_vertices", p.max_hull_vertices, 16, 100000);
  r.integer("convex_multipoint_iterations", p.convex_multipoint_iterations, 0, 64);
  r.integer("convex_multipoint_min_points", p.convex_multipoint_min_points, 0, 64);
  r.integer("cylinder_box_multipoint_min_points", p.cylinder_box_multipoint_min_points, 0, 64);
  r.integer("soft_contact_multipoint_iterations", p.soft_contact_multipoint_iterations, 0, 64);
  r.real("linear_damping", p.linear_damping, 0.0, 10.0, "1/s");
  r.real("angular_damping", p.angular_damping, 0.0, 10.0, "1/s");
  r.real("max_joint_velocity_radps", p.max_joint_velocity_radps, 1.0, 1e4, "rad/s");
  r.boolean("allow_sleeping", p.allow_sleeping);
  r.real("joint_limit_max_torque_nm", p.joint_limit_max_torque_nm, 0.0, 1e9, "N m");
  r.real("mimic_max_torque_nm", p.mimic_max_torque_nm, 0.0, 1e9, "N m");
  r.finish();
}

void readHand(TableReader& r, FingerControlParams& h) {
  r.real("closing_speed_radps", h.closing_speed_radps, 1e-3, 100.0, "rad/s");
  r.real("spread_speed_radps", h.spread_speed_radps, 1e-3, 100.0, "rad/s");
  r.real("position_gain_per_s", h.position_gain_per_s, 1e-3, 1e4, "1/s");
  r.real("max_acceleration_radps2", h.max_acceleration_radps2, 1e-3, 1e5, "rad/s^2");
  r.real("reached_tolerance_rad", h.reached_tolerance_rad, 1e-5, 0.5, "rad");
  r.real("stuck_time_s", h.stuck_time_s, 1e-3, 10.0, "s");
  r.real("stuck_progress_rad", h.stuck_progress_rad, 0.0, 0.5, "rad");
  r.real("breakaway_torque_nm", h.breakaway_torque_nm, 0.0, 100.0, "N m");
  r.real("hold_torque_nm", h.hold_torque_nm, 0.0, 1000.0, "N m");
  r.real("worm_hold_torque_nm", h.worm_hold_torque_nm, 0.0, 1000.0, "N m");
  r.real("worm_slip_rad", h.worm_slip_rad, 1e-5, 0.5, "rad");
  r.real("reengage_tolerance_rad", h.reengage_tolerance_rad, 1e-5, 0.5, "rad");
  r.finish();
}

// [scene.rig]: the robot's part names (rig_names.hpp); whether they name parts of the robot is
// checked when the study is compiled.
void readRig(TableReader& r, RigNames& n) {
  auto names = [&](const std::string& key, std::vector<std::string>& out, std::size_t count) {
    std::vector<std::string> v;
    if (!r.strings(key, v)) return;
    const toml::node& node = *r.claim(key);
    if (count > 0 && v.size() != count)
      r.error(node, key, "must name " + std::to_string(count) + " (one per finger: the plugin interface's GRASPLAB_FINGERS), got " +
                             std::to_string(v.size()));
    else if (v.empty())
      r.error(node, key, "must name at least one joint");
    else
      out = std::move(v);
  };
  names("arm_joints", n.arm_joints, 0);
  r.text("hand_link", n.hand_link);
  r.text("control_frame", n.control_frame);
  r.text("wrist_ft_joint", n.wrist_ft_joint, true);
  r.text("spread_joint", n.spread_joint, true);
  r.text("spread_follower_joint", n.spread_follower_joint, true);
  names("inner_joints", n.inner_joints, GRASPLAB_FINGERS);
  names("outer_joints", n.outer_joints, GRASPLAB_FINGERS);
  names("tip_frames", n.tip_frames, GRASPLAB_FINGERS);
  r.finish();
}

void readScene(TableReader& r, SceneSpec& s) {
  r.text("robot", s.robot);
  r.text("table", s.table);
  r.reals("table_position_m", s.table_position_m, -100.0, 100.0);
  r.angle("table_yaw", s.table_yaw_rad, -2 * M_PI, 2 * M_PI);
  r.integer("support_surface", s.support_surface, 0, 1000);
  r.text("materials", s.materials);
  if (const toml::table* t = r.subtable("rig")) {
    TableReader rig = r.child(*t, "rig");
    readRig(rig, s.rig);
  }
  r.finish();
}

void readLaunch(TableReader& r, LaunchSpec& l) {
  r.real("hover_m", l.hover_m, 0.0, 0.5, "m");
  r.angleRange("tilt", l.tilt_rad, 30.0 * kDeg);
  if (l.tilt_rad[0] < 0.0) {
    SourceLocation where = r.here();
    where.element = "launch.tilt";
    r.problems().add(where, "tilt magnitudes must be >= 0");
  }
  r.real("settle_s", l.settle_s, 0.0, 10.0, "s");
  r.real("clearance_m", l.clearance_m, 0.0, 0.2, "m");
  r.real("max_rise_m", l.max_rise_m, 0.0, 1.0, "m");
  r.realList("arm_start_rad", l.arm_start_rad, -10.0, 10.0, 1, 64);
  r.finish();
}

// An error model: { kind = "none|gaussian|uniform|ring", sigma_*, min_*, max_* } where * is "m"
// for positions, "rad" or "deg" for angles.
void readErrorModel(const std::string& file, TableReader& parent, const std::string& key, bool is_angle, ErrorModel& out,
                    DiagnosticList& problems) {
  const toml::table* t = parent.subtable(key);
  if (!t) return;
  TableReader r(file, *t, parent.qualified(key), problems);
  std::string kind = "none";
  r.text("kind", kind);
  const double bound = is_angle ? 45.0 * kDeg : 0.5;
  auto value = [&](const std::string& stem, double& v) {
    return is_angle ? r.angle(stem, v, 0.0, bound) : r.real(stem + "_m", v, 0.0, bound, "m");
  };
  ErrorModel m;
  bool known_kind = true;  // an unknown kind is one error, not one per key it does not take
  if (kind == "none") {
    m.kind = ErrorModel::Kind::none;
  } else if (kind == "gaussian") {
    m.kind = ErrorModel::Kind::gaussian;
    if (!value("sigma", m.sigma)) r.error(*t, "", "a gaussian error needs sigma" + std::string(is_angle ? "_rad or sigma_deg" : "_m"));
  } else if (kind == "uniform") {
    m.kind = ErrorModel::Kind::uniform;
    if (!value("max", m.max)) r.error(*t, "", "a uniform error needs max" + std::string(is_angle ? "_rad or max_deg" : "_m"));
  } else if (kind == "ring") {
    m.kind = ErrorModel::Kind::ring;
    const bool lo = value("min", m.min), hi = value("max", m.max);
    if (!lo || !hi) r.error(*t, "", "a ring error needs min and max" + std::string(is_angle ? " (_rad or _deg)" : "_m"));
    else if (m.min > m.max) r.error(*t, "", "min must not exceed max");
  } else {
    known_kind = false;
    const std::string near = closestMatch(kind, {"none", "gaussian", "uniform", "ring"});
    r.error(*t->get("kind"), "kind", "unknown error kind '" + kind + "' (none, gaussian, uniform, ring" +
                                         (near.empty() ? "" : "; did you mean '" + near + "'?") + ")");
  }
  // The keys of the other kinds are still accepted by finish() only when they belong to this kind.
  if (known_kind && m.kind != ErrorModel::Kind::gaussian) {
    for (const char* k : {"sigma_m", "sigma_rad", "sigma_deg"})
      if (t->contains(k)) r.error(*t->get(k), k, "only a gaussian error takes a sigma");
  }
  if (known_kind && (m.kind == ErrorModel::Kind::none || m.kind == ErrorModel::Kind::gaussian)) {
    for (const char* k : {"min_m", "min_rad", "min_deg", "max_m", "max_rad", "max_deg"})
      if (t->contains(k)) r.error(*t->get(k), k, "only uniform and ring errors take min or max");
  }
  if (m.kind == ErrorModel::Kind::uniform) {
    for (const char* k : {"min_m", "min_rad", "min_deg"})
      if (t->contains(k)) r.error(*t->get(k), k, "a uniform error takes only max (use kind = \"ring\" for a band)");
  }
  // Claim every spelling so that finish() reports only true strangers.
  for (const char* k : {"sigma_m", "min_m", "max_m"}) r.claim(k);
  for (const char* k : {"sigma_rad", "sigma_deg", "min_rad", "min_deg", "max_rad", "max_deg"}) r.claim(k);
  if (!is_angle)
    for (const char* k : {"sigma_rad", "sigma_deg", "min_rad", "min_deg", "max_rad", "max_deg"})
      if (t->contains(k)) r.error(*t->get(k), k, "a position error is in metres (use _m)");
  if (is_angle)
    for (const char* k : {"sigma_m", "min_m", "max_m"})
      if (t->contains(k)) r.error(*t->get(k), k, "an angle error is in rad or deg (use _rad or _deg)");
  r.finish();
  out = m;
}

ParameterValue parameterValue(TableReader& r, const toml::node& node, const std::string& key, bool& ok) {
  ok = true;
  if (node.is_string()) return ParameterValue::of(*node.value<std::string>());
  if (node.is_boolean()) return ParameterValue::of(*node.value<bool>() ? 1.0 : 0.0);
  if (node.is_integer() || node.is_floating_point()) {
    const double v = *node.value<double>();
    if (!std::isfinite(v)) {
      r.error(node, key, "must be finite");
      ok = false;
    }
    return ParameterValue::of(v);
  }
  r.error(node, key, "a plugin parameter must be a number, a boolean or a string (a choice)");
  ok = false;
  return {};
}

void readMethod(const std::string& file, TableReader& r, MethodSpec& m, DiagnosticList& problems) {
  const toml::node* steps = r.claim("steps");
  if (!steps) {
    problems.add(r.here(), "a method needs steps = [{ plugin = \"NAME\", ... }, ...]");
    r.finish();
    return;
  }
  const toml::array* a = steps->as_array();
  if (!a || a->empty()) {
    r.error(*steps, "steps", "must be a non-empty array of steps ({ plugin = \"...\", ... })");
    r.finish();
    return;
  }
  int index = 0;
  for (const toml::node& n : *a) {
    ++index;
    const toml::table* t = n.as_table();
    if (!t) {
      r.error(n, "steps", "each step must be a table { plugin = \"...\" }");
      continue;
    }
    TableReader s(file, *t, r.qualified("steps[" + std::to_string(index) + "]"), problems);
    StepSpec step;
    step.where = s.here();
    if (!s.text("plugin", step.plugin)) s.error(*t, "", "a step needs plugin = \"NAME\"");
    if (s.text("role", step.role)) {
      static const std::vector<std::string> roles{"landing", "grasp", "lift", "release", "other"};
      if (std::find(roles.begin(), roles.end(), step.role) == roles.end()) {
        const std::string near = closestMatch(step.role, roles);
        s.error(*t->get("role"), "role", "unknown role '" + step.role + "' (landing, grasp, lift, release, other" +
                                              (near.empty() ? "" : "; did you mean '" + near + "'?") + ")");
      }
    }
    s.real("time_budget_s", step.time_budget_s, 0.01, 3600.0, "s");
    if (const toml::table* p = s.subtable("parameters")) {
      for (const auto& [k, v] : *p) {
        bool ok = true;
        const std::string name(k.str());
        ParameterValue value = parameterValue(s, v, "parameters." + name, ok);
        if (ok) step.parameters[name] = value;
      }
    }
    s.finish();
    m.steps.push_back(std::move(step));
  }
  r.finish();
}

// Iterates the sub-tables of [kind.NAME] sections.
void forEachNamed(const std::string& file, TableReader& root, const std::string& kind, DiagnosticList& problems,
                  const std::function<void(const std::string&, TableReader&)>& read) {
  const toml::table* t = root.subtable(kind);
  if (!t) return;
  // In the order of the file (toml++ tables iterate sorted by key).
  std::vector<std::pair<std::string, const toml::node*>> entries;
  for (const auto& [k, node] : *t) entries.emplace_back(std::string(k.str()), &node);
  std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
    const auto& pa = a.second->source().begin;
    const auto& pb = b.second->source().begin;
    return pa.line != pb.line ? pa.line < pb.line : pa.column < pb.column;
  });
  for (const auto& [name, node_ptr] : entries) {
    const toml::node& node = *node_ptr;
    const toml::table* entry = node.as_table();
    if (!entry) {
      const auto& b = node.source().begin;
      problems.add(SourceLocation{file, static_cast<int>(b.line), static_cast<int>(b.column), kind + "." + name},
                   "must be a table ([" + kind + "." + name + "])");
      continue;
    }
    TableReader r(file, *entry, kind + "." + name, problems);
    read(name, r);
  }
}

}  // namespace

// Every table, array and key under `node`, by dotted path, with where it was written.
void recordKeyLocations(const std::string& file, const toml::node& node, const std::string& path,
                        std::map<std::string, SourceLocation>& out) {
  const auto& b = node.source().begin;
  if (!path.empty()) out[path] = SourceLocation{file, static_cast<int>(b.line), static_cast<int>(b.column), path};
  if (const toml::table* t = node.as_table()) {
    for (const auto& [key, child] : *t)
      recordKeyLocations(file, child, path.empty() ? std::string(key.str()) : path + "." + std::string(key.str()), out);
  } else if (const toml::array* a = node.as_array()) {
    for (std::size_t i = 0; i < a->size(); ++i) recordKeyLocations(file, (*a)[i], path + "[" + std::to_string(i) + "]", out);
  }
}

ExperimentSpec parseExperiment(const std::string& toml_text, const std::string& source_name) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(SourceLocation{source_name, static_cast<int>(b.line), static_cast<int>(b.column), ""},
                     std::string(e.description()));
  }
  ExperimentSpec spec;
  spec.source_file = source_name;
  spec.descriptor_text = toml_text;
  recordKeyLocations(source_name, root, "", spec.key_locations);
  DiagnosticList problems;
  const std::string& file = source_name;
  TableReader top(file, root, "", problems);

  if (const toml::table* t = top.subtable("study")) {
    TableReader r(file, *t, "study", problems);
    readStudy(r, spec);
  } else {
    problems.add(SourceLocation{file, 1, 1, "study"}, "missing [study] table (name, seed, trials_per_condition)");
  }
  if (const toml::table* t = top.subtable("physics")) {
    TableReader r(file, *t, "physics", problems);
    readPhysics(r, spec.physics);
  }
  if (const toml::table* t = top.subtable("hand")) {
    TableReader r(file, *t, "hand", problems);
    readHand(r, spec.hand);
  }
  if (const toml::table* t = top.subtable("scene")) {
    TableReader r(file, *t, "scene", problems);
    readScene(r, spec.scene);
  }
  if (const toml::table* t = top.subtable("launch")) {
    TableReader r(file, *t, "launch", problems);
    readLaunch(r, spec.launch);
  }
  forEachNamed(file, top, "objects", problems, [&](const std::string& name, TableReader& r) {
    ObjectSpec o;
    o.name = name;
    o.where = r.here();
    if (!r.has("asset")) problems.add(r.here(), "an object needs asset = \"PATH.urdf\"");
    r.text("asset", o.asset);
    std::vector<double> poses;
    std::string by_chance;
    if (r.isString("natural_poses")) {
      o.natural_poses_by_chance =
          r.choice("natural_poses", by_chance, {"by_chance"}, "must be a list of pose indices or \"by_chance\"");
    } else if (r.realList("natural_poses", poses, 0.0, 1000.0, 1, 1000)) {
      o.natural_poses.clear();
      for (double p : poses) o.natural_poses.push_back(static_cast<int>(p));
    }
    std::string inertia;
    if (r.has("inertia") && r.choice("inertia", inertia, {"urdf", "from_geometry"}, "must be \"urdf\" or \"from_geometry\""))
      o.inertia_from_geometry = inertia == "from_geometry";
    r.reals("center_m", o.placement.center_m, -10.0, 10.0);
    r.reals("half_size_m", o.placement.half_size_m, 0.0, 10.0);
    r.angleRange("yaw", o.placement.yaw_rad, 2.0 * M_PI);
    r.integer("trials", o.trials, 1, 1000000);
    r.finish();
    spec.objects.push_back(std::move(o));
  });
  forEachNamed(file, top, "preshapes", problems, [&](const std::string& name, TableReader& r) {
    PreshapeSpec p;
    p.name = name;
    p.where = r.here();
    r.angle("spread", p.spread_rad, 0.0, M_PI);
    r.reals("inner_rad", p.inner_rad, 0.0, 2.44);
    r.finish();
    spec.preshapes.push_back(std::move(p));
  });
  forEachNamed(file, top, "perception", problems, [&](const std::string& name, TableReader& r) {
    PerceptionErrorSpec p;
    p.name = name;
    p.where = r.here();
    readErrorModel(file, r, "object_position", false, p.object_position, problems);
    readErrorModel(file, r, "object_yaw", true, p.object_yaw, problems);
    readErrorModel(file, r, "object_tilt", true, p.object_tilt, problems);
    readErrorModel(file, r, "table_height", false, p.table_height, problems);
    readErrorModel(file, r, "encoder_bias", true, p.encoder_bias, problems);
    std::string turn_about;
    if (r.has("turn_about") && r.choice("turn_about", turn_about, {"centre_of_mass", "link_origin"},
                                        "must be \"centre_of_mass\" or \"link_origin\""))
      p.turn_about = turn_about == "link_origin" ? PerceptionErrorSpec::TurnAbout::link_origin
                                                 : PerceptionErrorSpec::TurnAbout::centre_of_mass;
    r.finish();
    spec.perception.push_back(std::move(p));
  });
  forEachNamed(file, top, "methods", problems, [&](const std::string& name, TableReader& r) {
    MethodSpec m;
    m.name = name;
    m.where = r.here();
    readMethod(file, r, m, problems);
    spec.methods.push_back(std::move(m));
  });
  if (const toml::table* t = top.subtable("success")) {
    TableReader r(file, *t, "success", problems);
    SuccessSpec& s = spec.success;
    r.real("lift_height_m", s.lift_height_m, 0.0, 2.0, "m");
    r.real("hold_s", s.hold_s, 0.0, 60.0, "s");
    r.real("transport_tolerance_m", s.transport_tolerance_m, 0.0, 2.0, "m");
    r.real("release_tolerance_m", s.release_tolerance_m, 0.0, 2.0, "m");
    r.angle("release_tilt_tolerance", s.release_tilt_tolerance_rad, 0.0, M_PI);
    r.boolean("finger_overload_fails", s.finger_overload_fails);
    r.finish();
  }
  if (const toml::table* t = top.subtable("factors")) {
    TableReader r(file, *t, "factors", problems);
    spec.factors.where = r.here();
    r.strings("object", spec.factors.object);
    r.strings("preshape", spec.factors.preshape);
    r.strings("perception", spec.factors.perception);
    r.strings("method", spec.factors.method);
    r.finish();
  }
  top.finish();
  problems.throwIfAny();
  return spec;
}

ExperimentSpec loadExperimentFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(SourceLocation{path, 0, 0, ""}, "cannot open the descriptor (missing or unreadable)");
  std::ostringstream text;
  text << in.rdbuf();
  constexpr std::size_t kMaxDescriptorBytes = 4u << 20;
  if (text.str().size() > kMaxDescriptorBytes)
    throw InputError(SourceLocation{path, 0, 0, ""}, "descriptor larger than 4 MiB; descriptors are small data files");
  return parseExperiment(text.str(), path);
}

}  // namespace grasplab

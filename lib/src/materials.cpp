#include "grasplab/materials.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <toml++/toml.h>

#include "grasplab/error.hpp"

namespace grasplab {

MaterialTable::MaterialTable() { materials_["default"] = ContactCoefficients{}; }

std::pair<std::string, std::string> MaterialTable::key(const std::string& a, const std::string& b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

const ContactCoefficients& MaterialTable::material(const std::string& name) const {
  auto it = materials_.find(name);
  if (it == materials_.end()) throw std::out_of_range("unknown contact material '" + name + "'");
  return it->second;
}

void MaterialTable::setPair(const std::string& a, const std::string& b, const ContactCoefficients& c) {
  pairs_[key(a, b)] = c;
}

bool MaterialTable::hasPair(const std::string& a, const std::string& b) const {
  return pairs_.count(key(a, b)) != 0;
}

ContactCoefficients MaterialTable::combine(const ContactCoefficients& a, const ContactCoefficients& b) {
  ContactCoefficients c;
  c.lateral_friction = std::sqrt(a.lateral_friction * b.lateral_friction);
  // Torsional friction comes from the contact patch, whose size the softer body sets: a rubber
  // pad resists twist against a rigid part that has none of its own.
  c.spinning_friction = std::max(a.spinning_friction, b.spinning_friction);
  c.rolling_friction = std::sqrt(a.rolling_friction * b.rolling_friction);
  c.restitution = std::max(a.restitution, b.restitution);
  auto series = [](double x, double y) {
    if (x <= 0.0) return y;
    if (y <= 0.0) return x;
    return 1.0 / (1.0 / x + 1.0 / y);
  };
  c.contact_stiffness_npm = series(a.contact_stiffness_npm, b.contact_stiffness_npm);
  c.contact_damping_nspm = series(a.contact_damping_nspm, b.contact_damping_nspm);
  return c;
}

ContactCoefficients MaterialTable::combine(const std::string& a, const std::string& b) const {
  auto it = pairs_.find(key(a, b));
  if (it != pairs_.end()) return it->second;
  return combine(material(a), material(b));
}

std::string MaterialTable::canonicalText() const {
  auto line = [](const ContactCoefficients& c) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "lateral_friction=%.17g spinning_friction_m=%.17g rolling_friction_m=%.17g restitution=%.17g "
                  "contact_stiffness_npm=%.17g contact_damping_nspm=%.17g\n",
                  c.lateral_friction, c.spinning_friction, c.rolling_friction, c.restitution, c.contact_stiffness_npm,
                  c.contact_damping_nspm);
    return std::string(buf);
  };
  std::string out;
  for (const auto& [name, c] : materials_) out += "material " + name + ": " + line(c);
  for (const auto& [names, c] : pairs_) out += "pair " + names.first + " " + names.second + ": " + line(c);
  return out;
}

namespace {

SourceLocation locationOf(const std::string& file, const toml::node& node, const std::string& element) {
  const toml::source_region& src = node.source();
  return SourceLocation{file, static_cast<int>(src.begin.line), static_cast<int>(src.begin.column), element};
}

// Reads the coefficient keys of a table into `c`, starting from `base`.
void readCoefficients(const std::string& file, const toml::table& table, const std::string& element,
                      ContactCoefficients& c, DiagnosticList& problems, bool pair) {
  for (const auto& [k, node] : table) {
    const std::string key(k.str());
    if (pair && (key == "a" || key == "b")) continue;
    double* target = nullptr;
    if (key == "lateral_friction") target = &c.lateral_friction;
    else if (key == "spinning_friction") target = &c.spinning_friction;
    else if (key == "rolling_friction") target = &c.rolling_friction;
    else if (key == "restitution") target = &c.restitution;
    else if (key == "contact_stiffness_npm") target = &c.contact_stiffness_npm;
    else if (key == "contact_damping_nspm") target = &c.contact_damping_nspm;
    if (!target) {
      problems.add(locationOf(file, node, element), "unknown key '" + key +
                                                        "' (expected lateral_friction, spinning_friction, "
                                                        "rolling_friction, restitution, contact_stiffness_npm, "
                                                        "contact_damping_nspm)");
      continue;
    }
    std::optional<double> v = node.value<double>();
    if (!v || !std::isfinite(*v) || *v < 0.0 || (key == "restitution" && *v > 1.0)) {
      problems.add(locationOf(file, node, element + "." + key),
                   key == "restitution" ? "must be a number in [0, 1]" : "must be a finite number >= 0");
      continue;
    }
    *target = *v;
  }
}

}  // namespace

MaterialTable MaterialTable::load(const std::string& path) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(SourceLocation{path, static_cast<int>(b.line), static_cast<int>(b.column), ""},
                     std::string(e.description()));
  }
  MaterialTable table;
  DiagnosticList problems;
  const ContactCoefficients base = table.material("default");
  for (const auto& [k, node] : root) {
    const std::string key(k.str());
    if (key == "material") {
      const toml::table* mats = node.as_table();
      if (!mats) {
        problems.add(locationOf(path, node, "material"), "must be a table of materials");
        continue;
      }
      // "default" first so that other materials inherit its values.
      if (const toml::table* def = (*mats)["default"].as_table()) {
        ContactCoefficients c = base;
        readCoefficients(path, *def, "material.default", c, problems, false);
        table.setMaterial("default", c);
      }
      for (const auto& [name, m] : *mats) {
        const std::string n(name.str());
        if (n == "default") continue;
        const toml::table* mt = m.as_table();
        if (!mt) {
          problems.add(locationOf(path, m, "material." + n), "must be a table");
          continue;
        }
        ContactCoefficients c = table.material("default");
        readCoefficients(path, *mt, "material." + n, c, problems, false);
        table.setMaterial(n, c);
      }
    } else if (key == "pair") {
      const toml::array* pairs = node.as_array();
      if (!pairs) {
        problems.add(locationOf(path, node, "pair"), "must be an array of tables ([[pair]])");
        continue;
      }
      for (const toml::node& p : *pairs) {
        const toml::table* pt = p.as_table();
        if (!pt) {
          problems.add(locationOf(path, p, "pair"), "must be a table");
          continue;
        }
        std::optional<std::string> a = (*pt)["a"].value<std::string>();
        std::optional<std::string> b = (*pt)["b"].value<std::string>();
        if (!a || !b) {
          problems.add(locationOf(path, p, "pair"), "needs string keys 'a' and 'b' naming two materials");
          continue;
        }
        if (!table.has(*a) || !table.has(*b)) {
          problems.add(locationOf(path, p, "pair"), "names an unknown material ('" + (!table.has(*a) ? *a : *b) + "')");
          continue;
        }
        ContactCoefficients c = combine(table.material(*a), table.material(*b));
        readCoefficients(path, *pt, "pair " + *a + "/" + *b, c, problems, true);
        table.setPair(*a, *b, c);
      }
    } else {
      problems.add(locationOf(path, node, key), "unknown key (expected 'material' or 'pair')");
    }
  }
  problems.throwIfAny();
  return table;
}

}  // namespace grasplab

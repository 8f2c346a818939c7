// Contact materials: per-material friction and restitution and per-pair overrides, loaded from
// data (assets/materials.toml). Coefficients are dimensionless except spinning and rolling
// friction (m, Bullet's torsional and rolling coefficients).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>

namespace grasplab {

struct ContactCoefficients {
  double lateral_friction = 0.5;   // Coulomb mu
  double spinning_friction = 0.0;  // m
  double rolling_friction = 0.0;   // m
  double restitution = 0.0;        // 0..1
  double contact_stiffness_npm = 0.0;  // N/m of surface compression (soft pads); 0 = rigid
  double contact_damping_nspm = 0.0;   // N s/m, with a nonzero stiffness
};

// Values a link's URDF <contact> sets explicitly; unset ones come from its material.
struct ContactOverrides {
  std::optional<double> lateral_friction, spinning_friction, rolling_friction, restitution;
  std::optional<double> contact_stiffness_npm, contact_damping_nspm;
};

class MaterialTable {
 public:
  // A table with only the "default" material (coefficients as in ContactCoefficients{}).
  MaterialTable();
  // Loads a TOML table ([material.NAME] and [[pair]] entries); throws InputError naming the file,
  // line and key on any problem.
  static MaterialTable load(const std::string& path);

  bool has(const std::string& name) const { return materials_.count(name) != 0; }
  // Coefficients of a material; throws std::out_of_range for an unknown name.
  const ContactCoefficients& material(const std::string& name) const;
  // Coefficients for a contact between two materials: the pair entry if present, otherwise the
  // geometric mean (lateral and rolling friction), the maximum (spinning friction: the softer
  // body's patch; restitution), and springs in series (stiffness: a
  // rigid side leaves the other's stiffness; damping likewise) of the two.
  ContactCoefficients combine(const std::string& a, const std::string& b) const;
  // Combination of two already-resolved coefficient sets with no pair entry.
  static ContactCoefficients combine(const ContactCoefficients& a, const ContactCoefficients& b);

  void setMaterial(const std::string& name, const ContactCoefficients& c) { materials_[name] = c; }
  void setPair(const std::string& a, const std::string& b, const ContactCoefficients& c);
  const std::map<std::string, ContactCoefficients>& materials() const { return materials_; }
  bool hasPair(const std::string& a, const std::string& b) const;
  // Every material and pair entry with all its coefficients, one line each in name order, the
  // numbers exact (17 significant digits): two tables with the same text simulate the same
  // contacts. A resumed study compares it with the one its trials were run with.
  std::string canonicalText() const;

 private:
  static std::pair<std::string, std::string> key(const std::string& a, const std::string& b);
  std::map<std::string, ContactCoefficients> materials_;
  std::map<std::pair<std::string, std::string>, ContactCoefficients> pairs_;
};

}  // namespace grasplab

// Plain-text tables for the program's stdout (study summaries, method comparisons). Private to
// the library.
#pragma once

#include <algorithm>
#include <array>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace grasplab::detail {

using FactorLevels = std::vector<std::pair<std::string, std::string>>;

// Left-aligned columns two spaces apart, a dashed rule under the first row (the header).
inline std::string alignedTable(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> width;
  for (const auto& r : rows) {
    width.resize(std::max(width.size(), r.size()), 0);
    for (std::size_t i = 0; i < r.size(); ++i) width[i] = std::max(width[i], r[i].size());
  }
  std::ostringstream s;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    for (std::size_t i = 0; i < rows[k].size(); ++i) s << std::left << std::setw(static_cast<int>(width[i]) + 2) << rows[k][i];
    s << "\n";
    if (k == 0) {
      std::size_t total = 0;
      for (std::size_t w : width) total += w + 2;
      s << std::string(total, '-') << "\n";
    }
  }
  return s.str();
}

// The factors worth a column: those whose level differs between the lists, and always the first.
inline std::vector<std::string> varyingFactors(const std::vector<const FactorLevels*>& lists) {
  std::vector<std::string> shown;
  if (lists.empty()) return shown;
  for (std::size_t f = 0; f < lists.front()->size(); ++f) {
    std::set<std::string> levels;
    for (const FactorLevels* l : lists)
      if (f < l->size()) levels.insert((*l)[f].second);
    if (levels.size() > 1 || f == 0) shown.push_back((*lists.front())[f].first);
  }
  return shown;
}

inline std::string levelOf(const FactorLevels& factors, const std::string& name) {
  for (const auto& [k, v] : factors)
    if (k == name) return v;
  return "";
}

inline std::string percent(double fraction) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(1) << 100.0 * fraction << "%";
  return o.str();
}

inline std::string percentInterval(const std::array<double, 2>& ci) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(1) << "[" << 100.0 * ci[0] << ", " << 100.0 * ci[1] << "]";
  return o.str();
}

// "dropped 2, missed 4", or "-" for none.
inline std::string failureList(const std::map<std::string, int>& failures) {
  std::string out;
  for (const auto& [k, v] : failures) out += (out.empty() ? "" : ", ") + k + " " + std::to_string(v);
  return out.empty() ? "-" : out;
}

}  // namespace grasplab::detail

#include "grasplab/comparison.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "text_table.hpp"

namespace grasplab {
namespace {

// log of the binomial coefficient (top choose k).
double logChoose(int top, int k) { return std::lgamma(top + 1.0) - std::lgamma(k + 1.0) - std::lgamma(top - k + 1.0); }

}  // namespace

double fisherExactTwoSided(int a, int b, int c, int d) {
  if (a < 0 || b < 0 || c < 0 || d < 0) return NAN;
  const int row1 = a + b, row2 = c + d, col1 = a + c, n = a + b + c + d;
  if (n == 0) return 1.0;
  // P(x) for the top-left cell x, hypergeometric with the margins fixed.
  auto logP = [&](int x) { return logChoose(row1, x) + logChoose(row2, col1 - x) - logChoose(n, col1); };
  const double observed = logP(a);
  const int lo = std::max(0, col1 - row2), hi = std::min(row1, col1);
  double p = 0.0;
  for (int x = lo; x <= hi; ++x) {
    const double lp = logP(x);
    if (lp <= observed + 1e-7) p += std::exp(lp);  // relative tolerance for ties
  }
  return std::min(1.0, p);
}

double mcnemarExactTwoSided(int only_first, int only_second) {
  if (only_first < 0 || only_second < 0) return NAN;
  const int n = only_first + only_second;
  if (n == 0) return 1.0;
  // 2 P(X <= min(b, c)) for X ~ Binomial(n, 1/2), capped at 1.
  const int k = std::min(only_first, only_second);
  const double log_half_to_n = -n * std::log(2.0);
  double tail = 0.0;
  for (int x = 0; x <= k; ++x) tail += std::exp(logChoose(n, x) + log_half_to_n);
  return std::min(1.0, 2.0 * tail);
}

std::vector<ComparisonRow> compareMethods(const std::vector<ConditionSummary>& conditions) {
  std::vector<ComparisonRow> rows;
  std::vector<std::vector<const std::vector<TrialOutcome>*>> outcomes_of;  // per row, in method order
  for (const ConditionSummary& c : conditions) {
    std::vector<std::pair<std::string, std::string>> key;
    std::string method;
    for (const auto& f : c.condition.factors) {
      if (f.first == "method") method = f.second;
      else key.push_back(f);
    }
    auto it = std::find_if(rows.begin(), rows.end(), [&](const ComparisonRow& r) { return r.factors == key; });
    if (it == rows.end()) {
      rows.push_back(ComparisonRow{key, {}});
      outcomes_of.emplace_back();
      it = rows.end() - 1;
    }
    MethodResult m;
    m.method = method;
    m.trials = c.trials;
    m.successes = c.successes;
    m.success_rate = c.success_rate;
    m.ci95 = c.ci95;
    m.failures = c.failures;
    it->methods.push_back(m);
    outcomes_of[static_cast<std::size_t>(it - rows.begin())].push_back(&c.outcomes);
  }
  for (std::size_t row = 0; row < rows.size(); ++row) {
    ComparisonRow& r = rows[row];
    if (r.methods.empty()) continue;
    const MethodResult& first = r.methods.front();
    const std::vector<const std::vector<TrialOutcome>*>& outcomes = outcomes_of[row];
    std::map<std::uint64_t, bool> first_by_seed;
    for (const TrialOutcome& o : *outcomes.front()) first_by_seed[o.seed] = o.success;
    for (std::size_t k = 0; k < r.methods.size(); ++k) {
      MethodResult& m = r.methods[k];
      m.difference = m.success_rate - first.success_rate;
      m.fisher_p = fisherExactTwoSided(first.successes, first.trials - first.successes, m.successes, m.trials - m.successes);
      for (const TrialOutcome& o : *outcomes[k]) {
        const auto paired = first_by_seed.find(o.seed);
        if (paired == first_by_seed.end()) continue;
        ++m.pairs;
        m.gained += o.success && !paired->second ? 1 : 0;
        m.lost += !o.success && paired->second ? 1 : 0;
      }
      if (m.pairs > 0) m.mcnemar_p = mcnemarExactTwoSided(m.lost, m.gained);
    }
  }
  return rows;
}

std::vector<ConditionSummary> conditionsOfStudies(const std::vector<std::pair<std::string, StudySummary>>& studies) {
  // How many studies ran each method name.
  std::map<std::string, int> studies_with;
  for (const auto& [label, summary] : studies) {
    std::set<std::string> methods;
    for (const ConditionSummary& c : summary.conditions)
      for (const auto& f : c.condition.factors)
        if (f.first == "method") methods.insert(f.second);
    for (const std::string& m : methods) ++studies_with[m];
  }
  std::vector<ConditionSummary> all;
  for (const auto& [label, summary] : studies)
    for (ConditionSummary c : summary.conditions) {
      for (auto& f : c.condition.factors)
        if (f.first == "method" && studies_with[f.second] > 1) f.second += " (" + label + ")";
      all.push_back(std::move(c));
    }
  return all;
}

std::string comparisonTable(const std::vector<ComparisonRow>& rows) {
  std::vector<const detail::FactorLevels*> lists;
  for (const auto& r : rows) lists.push_back(&r.factors);
  const std::vector<std::string> shown = detail::varyingFactors(lists);
  std::vector<std::vector<std::string>> table;
  std::vector<std::string> header = shown;
  header.insert(header.end(), {"method", "trials", "success", "95% CI", "diff", "Fisher p", "paired (+/-)", "McNemar p", "failures"});
  table.push_back(header);
  for (const ComparisonRow& r : rows) {
    for (std::size_t k = 0; k < r.methods.size(); ++k) {
      const MethodResult& m = r.methods[k];
      std::vector<std::string> row;
      for (const auto& name : shown) row.push_back(k == 0 ? detail::levelOf(r.factors, name) : "");  // once per group
      std::ostringstream diff, p, pairs, mcnemar;
      const bool paired = k > 0 && m.pairs > 0;
      if (k > 0) {
        diff << std::showpos << std::fixed << std::setprecision(1) << 100.0 * m.difference;
        p << std::setprecision(3) << m.fisher_p;
      }
      if (paired) {
        pairs << m.pairs << " (+" << m.gained << "/-" << m.lost << ")";
        mcnemar << std::setprecision(3) << m.mcnemar_p;
      }
      row.insert(row.end(), {m.method, std::to_string(m.trials), detail::percent(m.success_rate), detail::percentInterval(m.ci95),
                             k > 0 ? diff.str() : "-", k > 0 ? p.str() : "-", paired ? pairs.str() : "-", paired ? mcnemar.str() : "-",
                             detail::failureList(m.failures)});
      table.push_back(row);
    }
  }
  return detail::alignedTable(table);
}

StudySummary loadSummaryJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(SourceLocation{path, 0, 0, ""}, "cannot open the study summary (missing or unreadable)");
  StudySummary s;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    s.study = j.at("study").get<std::string>();
    s.seed = j.at("seed").get<std::uint64_t>();
    s.descriptor_sha256 = j.at("descriptor_sha256").get<std::string>();
    s.complete = j.value("complete", true);
    for (const auto& c : j.at("conditions")) {
      ConditionSummary cs;
      cs.condition.id = c.at("id").get<std::string>();
      for (const char* f : {"object", "preshape", "perception", "method"})
        if (c.at("factors").contains(f)) cs.condition.factors.emplace_back(f, c.at("factors").at(f).get<std::string>());
      cs.trials = c.at("trials").get<int>();
      cs.successes = c.at("successes").get<int>();
      cs.success_rate = c.at("success_rate").get<double>();
      cs.ci95 = {c.at("ci95").at(0).get<double>(), c.at("ci95").at(1).get<double>()};
      for (const auto& [k, v] : c.at("failures").items()) cs.failures[k] = v.get<int>();
      // Per-trial outcomes (absent from summaries written before 2026-12-17: no paired test).
      if (c.contains("outcomes"))
        for (const auto& o : c.at("outcomes"))
          cs.outcomes.push_back(TrialOutcome{o.at("trial").get<int>(), std::stoull(o.at("seed").get<std::string>()), o.at("success").get<bool>()});
      s.conditions.push_back(std::move(cs));
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(SourceLocation{path, 0, 0, ""}, std::string("not a GraspLab summary: ") + e.what());
  } catch (const std::logic_error& e) {  // std::stoull on a trial seed that is not a decimal number
    throw InputError(SourceLocation{path, 0, 0, ""}, std::string("not a GraspLab summary: a trial seed is not a 64-bit decimal number (") + e.what() + ")");
  }
  return s;
}

}  // namespace grasplab

// Comparing methods across studies (grasplab compare): per condition without its method factor,
// each method's success rate with its Wilson interval, the difference to the first method,
// Fisher's exact test on the 2 x 2 table of successes and failures, and, where the two methods ran
// trials with the same seeds (common random numbers: the same placement, perception error and
// noise), McNemar's exact test on those pairs; failure classes side by side. A seed fixes the
// scene only through the descriptor's objects, placements and perception models: folders from
// descriptors that define the same level names differently pair trials that did not meet the
// same scene (one study with a method factor, or copies differing only in methods, are safe).
#pragma once

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "grasplab/study.hpp"

namespace grasplab {

// Two-sided Fisher exact test p-value for the table [[a, b], [c, d]] (counts >= 0): the sum of
// the probabilities of all tables with the same margins that are no more likely than this one.
double fisherExactTwoSided(int a, int b, int c, int d);

// Two-sided exact McNemar test p-value for paired binary outcomes: `only_first` pairs where only
// the first method succeeded, `only_second` where only the second did (counts >= 0); the binomial
// test of the discordant pairs against 1/2. 1 when there are none.
double mcnemarExactTwoSided(int only_first, int only_second);

struct MethodResult {
  std::string method;
  int trials = 0, successes = 0;
  double success_rate = 0.0;
  std::array<double, 2> ci95{0.0, 1.0};
  std::map<std::string, int> failures;
  double difference = 0.0;   // success_rate minus the first method's
  double fisher_p = 1.0;     // against the first method
  // Trials paired with the first method's by seed; of them, those only this method succeeded in
  // (gained) and those only the first did (lost); McNemar's exact p on them (NAN: no pairs, e.g.
  // summaries written before the per-trial outcomes were recorded, or studies with other seeds).
  int pairs = 0, gained = 0, lost = 0;
  double mcnemar_p = NAN;
};

struct ComparisonRow {
  std::vector<std::pair<std::string, std::string>> factors;  // every factor but the method
  std::vector<MethodResult> methods;                          // in the order first seen
};

// Groups conditions (from one or more studies) by their factors other than the method.
std::vector<ComparisonRow> compareMethods(const std::vector<ConditionSummary>& conditions);
std::string comparisonTable(const std::vector<ComparisonRow>& rows);

// The conditions of several studies, for compareMethods: `studies` pairs a label (grasplab compare
// passes the folder's name) with each study's summary. A method name that more than one study ran
// becomes "method (label)" in every study that ran it, so that two runs of the same descriptor
// under different settings (physics data, plugin parameters) show as two methods; names only one
// study ran are kept.
std::vector<ConditionSummary> conditionsOfStudies(const std::vector<std::pair<std::string, StudySummary>>& studies);

// Reads a study folder's summary.json back (conditions with factors, counts and failures);
// throws InputError naming the file on a missing or malformed summary.
StudySummary loadSummaryJson(const std::string& path);

}  // namespace grasplab

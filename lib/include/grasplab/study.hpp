// The headless study runner: every trial of every condition, on N threads, each trial's row
// committed to results.sqlite as it finishes, resumable after an interruption, summarised into
// success rates with Wilson 95% intervals.
//
// Output folder (StudyOptions::out_dir):
//   results.sqlite   one row per trial + the descriptor, its SHA-256, GraspLab and plugin versions
//   summary.json     per condition: trials, successes, rate, ci95, failures, peak finger and
//                    outer-link forces, median in-hand turn, and each finished trial's index, seed
//                    and success (for paired comparisons)
//   trials.csv       one line per trial
//   traces/*.csv     control-rate time series of the traced trials
//   .lock            held while a run writes the folder; a second run refuses
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "grasplab/trial.hpp"

namespace grasplab {

struct StudyProgress {
  int done = 0;        // trials finished in this run and before it (resumed)
  int total = 0;
  int successes = 0;
  int resumed = 0;     // of `done`, found in the results from an earlier run
  double elapsed_s = 0.0;  // wall time of this run
  double eta_s = -1.0;     // estimate of the remaining wall time; -1 when unknown
};

struct StudyOptions {
  std::string out_dir;     // the output folder; created when missing
  int jobs = 1;            // worker threads
  bool resume = false;     // keep the trials already in out_dir and run only the missing ones
  int trace_trials = 0;    // trace the first N trials of each condition; -1: every trial
  const std::atomic<bool>* stop = nullptr;  // when it becomes true no new trial starts
  std::function<void(const StudyProgress&)> progress;  // called after each trial, under a lock
  // A batch-scheduler array's share of the study: of the study's trials, numbered 0, 1, ... in
  // condition order and trial order within a condition, only those with number % shard_count ==
  // shard_index. Seeds do not depend on it, so the shards together hold the trials of an
  // unsharded run bit for bit. A folder keeps its shard; --resume continues only that one.
  int shard_index = 0;
  int shard_count = 1;
  // Folders of the same study (shards, or runs killed part way) whose finished trials are taken
  // into out_dir before anything runs; a folder of another study (descriptor, seed, trial counts,
  // assets, materials or versions), or one whose trial differs from a row already taken, is
  // refused. Whatever no folder holds is then run. Not with a shard.
  std::vector<std::string> merge_from;
};

// One finished trial of a condition. Two trials with the same seed (two methods of one study, or
// of studies with the same seed and factor levels) met the same placement, perception error and
// sensor noise (common random numbers), so their outcomes pair.
struct TrialOutcome {
  int trial = 0;           // trial index within the condition
  std::uint64_t seed = 0;  // the trial's seed (trialSeed: study seed, non-method factors, index)
  bool success = false;
};

struct ConditionSummary {
  Condition condition;
  int trials = 0;       // finished trials of the condition
  int successes = 0;
  double success_rate = 0.0;
  std::array<double, 2> ci95{0.0, 1.0};           // Wilson score interval
  std::map<std::string, int> failures;            // outcome -> count (success not included)
  // Ground truth, N: TrialRecord::peak_fingertip_force_n (a finger's inner and outer links
  // together) and peak_outer_link_force_n (the outer link alone; NAN when no trial recorded it).
  double peak_fingertip_force_median_n = 0.0;
  double peak_fingertip_force_max_n = 0.0;
  double peak_outer_link_force_median_n = NAN;
  double peak_outer_link_force_max_n = NAN;
  // Ground truth: the median of TrialRecord::in_hand_rotation_rad (in deg) over the trials that
  // reached the end of the lift's hold (NAN when none did), and how many did.
  double in_hand_rotation_median_deg = NAN;
  int in_hand_rotation_trials = 0;
  std::vector<TrialOutcome> outcomes;             // finished trials in trial order (empty when unknown)
};

// The failures of a study grouped by failure class, failed step and reason with its numbers
// written '#' ("the object never left the table (rose # mm)"): what the table's failure counts
// are, in the trials' own words. The example is the group's first trial in condition order.
struct FailureReason {
  std::string outcome;            // failure class (trialOutcomes())
  std::string failed_step;        // the step that failed ("" when none)
  std::string pattern;            // the reason, each number written '#'
  int trials = 0;
  std::string example_condition;  // condition id
  int example_trial = 0;          // trial index within it
  std::string example_reason;     // that trial's reason as recorded
};

// `reason` with each number (not one inside a name such as "wam_j1") written '#'.
std::string reasonPattern(const std::string& reason);

struct StudySummary {
  std::string study;
  std::uint64_t seed = 0;
  std::string descriptor_sha256;
  bool complete = false;  // every trial of every condition has a row
  std::string shard;      // "K/N" when the folder holds one shard of the study (StudyOptions), else "".
  std::vector<ConditionSummary> conditions;
  std::vector<FailureReason> failure_reasons;  // the most frequent first
};

struct StudyResult {
  StudySummary summary;
  std::string out_dir;
  bool interrupted = false;  // stopped before every trial of the study (or of its shard) finished
  int trials_run = 0;      // in this run
  int trials_resumed = 0;  // found from an earlier run
  int trials_merged = 0;   // taken from StudyOptions::merge_from
};

// The output folder is in use by another run (its lock is held).
class StudyBusyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Runs (or resumes) a study. Throws InputError when out_dir holds another study or holds results
// and `resume` is not set; StudyBusyError when another run holds the folder.
StudyResult runStudy(const CompiledStudy& study, const StudyOptions& options);

// Reads a finished or partial study's rows back from DIR/results.sqlite.
std::vector<TrialRecord> readTrialRecords(const std::string& out_dir);

StudySummary summarize(const CompiledStudy& study, const std::vector<TrialRecord>& records);
std::string summaryJson(const StudySummary& summary);  // the summary.json document
std::string summaryTable(const StudySummary& summary);  // the table printed on stdout
// The most frequent failure reasons, one line each (at most `lines`; "" without failures).
std::string failureReasonsText(const StudySummary& summary, std::size_t lines = 8);
std::string trialsCsv(const CompiledStudy& study, const std::vector<TrialRecord>& records);

// A CSV text built in memory, written whole.
class CsvText {
 public:
  std::string text() const { return out_.str(); }
  void write(const std::string& path) const;  // via a temporary file, then renamed

 protected:
  std::ostringstream out_;
};

// Control-rate trace rows as CSV, the columns of traces/*.csv (experiments/README.md).
class TraceCsv : public CsvText {
 public:
  TraceCsv();
  void add(const TraceRow& row);
};

// The contact points of a trace's rows (TraceRow::contacts), one CSV line per point: the row's
// time and primitive, the two bodies and links, the point in the world and in each link's frame,
// the normal, the distance and the normal force (ground truth). Rows without contacts add nothing.
class TraceContactsCsv : public CsvText {
 public:
  TraceContactsCsv();
  void add(const TraceRow& row);
};

// Wilson score interval for k successes in n trials at z (1.96: 95%); [0, 1] for n = 0.
std::array<double, 2> wilsonInterval(int k, int n, double z = 1.959963984540054);

// SHA-256 of `bytes` as 64 lowercase hex digits (FIPS 180-4).
std::string sha256Hex(const std::string& bytes);

}  // namespace grasplab

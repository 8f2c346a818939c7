// grasplab validate FILE and grasplab run FILE: thin layers over experiment_toml.hpp and
// study.hpp. Signal handling lives here (the library takes a stop flag).
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "grasplab/comparison.hpp"
#include "grasplab/experiment_toml.hpp"
#include "grasplab/study.hpp"

namespace grasplab::cli {
namespace {

// The last component of a folder path, trailing slashes ignored ("results/worm/" -> "worm").
std::string folderName(std::string path) {
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// A check for integer options that names the rule ("a whole number >= 0") instead of
// CLI::NonNegativeNumber's range up to the largest double.
CLI::Validator wholeNumberAtLeastZero() {
  return CLI::Validator(
      [](const std::string& text) -> std::string {
        long long value = 0;
        std::size_t used = 0;
        try {
          value = std::stoll(text, &used);
        } catch (const std::exception&) {
          return "'" + text + "' is not a whole number (or is too large)";
        }
        if (used != text.size()) return "'" + text + "' is not a whole number";
        if (value < 0) return "must be a whole number >= 0, got " + text;
        return std::string();
      },
      "INT>=0");
}

// Set by SIGINT/SIGTERM; the first signal lets running trials finish, a second one kills.
std::atomic<bool> g_stop_requested{false};

extern "C" void onStopSignal(int signal) {
  g_stop_requested.store(true);
  std::signal(signal, SIG_DFL);
}

struct StudyCommand {
  std::string file;
  std::string out;
  int jobs = 1;
  int trials = 0;
  long long seed = -1;
  bool resume = false;
  std::string trace = "0";
  std::string shard;               // "K/N"
  std::vector<std::string> merge;  // folders whose trials to take
};

// "K/N" -> (K, N) with 0 <= K < N; InputError naming --shard otherwise.
std::pair<int, int> parseShard(const std::string& text) {
  const std::size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    std::size_t used_k = 0, used_n = 0;
    const int k = std::stoi(text.substr(0, slash), &used_k);
    const int n = std::stoi(text.substr(slash + 1), &used_n);
    if (used_k != slash || used_n != text.size() - slash - 1 || n < 1 || k < 0 || k >= n) throw std::invalid_argument("");
    return {k, n};
  } catch (const std::exception&) {
    throw InputError(SourceLocation{"--shard", 0, 0, ""},
                     "must be K/N with 0 <= K < N, the shard this run takes of N (a batch array's task index and size); got '" + text + "'");
  }
}

ExperimentSpec loadSpec(const StudyCommand& cmd, const CommonOptions& common) {
  ExperimentSpec spec = loadExperimentFile(cmd.file);
  if (!common.assets.empty() && spec.asset_directory.empty()) spec.asset_directory = common.assets;
  spec.package_path = common.package_path;
  if (cmd.trials > 0) {
    spec.trials_per_condition = cmd.trials;
    for (ObjectSpec& o : spec.objects) o.trials = 0;
  }
  if (cmd.seed >= 0) spec.seed = static_cast<std::uint64_t>(cmd.seed);
  return spec;
}

std::string duration(double s) {
  std::ostringstream o;
  const long long t = static_cast<long long>(s + 0.5);
  if (t >= 3600) o << t / 3600 << "h" << std::setw(2) << std::setfill('0') << (t % 3600) / 60 << "m";
  else if (t >= 60) o << t / 60 << "m" << std::setw(2) << std::setfill('0') << t % 60 << "s";
  else o << t << "s";
  return o.str();
}

}  // namespace

Action addValidate(CLI::App& app, const CommonOptions& common) {
  auto cmd = std::make_shared<StudyCommand>();
  app.add_option("file", cmd->file, "experiment descriptor (TOML)")->required();
  return [cmd, &common]() {
    const ExperimentSpec spec = loadSpec(*cmd, common);
    const PluginRegistry plugins(PluginRegistry::defaultDirectories());
    const CompiledStudy study = compileStudy(spec, plugins);
    int trials = 0;
    const auto conditions = expandConditions(study);
    for (const Condition& c : conditions) trials += c.trials;
    std::cout << cmd->file << ": valid: study '" << spec.name << "', " << conditions.size() << " conditions, " << trials
              << " trials\n";
    for (const std::string& note : study.notes) std::cout << "  note: " << note << '\n';
    return 0;
  };
}

Action addRun(CLI::App& app, const CommonOptions& common) {
  auto cmd = std::make_shared<StudyCommand>();
  app.add_option("file", cmd->file, "experiment descriptor (TOML)")->required();
  app.add_option("--out", cmd->out, "output folder (default: results/<study>/)");
  app.add_option("-j,--jobs", cmd->jobs, "worker threads")->check(CLI::Range(1, 1024));
  app.add_option("--trials", cmd->trials, "trials per condition (overrides the descriptor)")->check(CLI::Range(1, 1000000));
  app.add_option("--seed", cmd->seed, "study seed (overrides the descriptor)")->check(wholeNumberAtLeastZero());
  app.add_flag("--resume", cmd->resume, "run only the trials missing from --out");
  app.add_option("--trace", cmd->trace, "write control-rate traces of the first N trials of each condition (N or 'all')");
  app.add_option("--shard", cmd->shard,
                 "K/N: run only the study's trials numbered K, K+N, K+2N, ... (one task of a batch array; default --out "
                 "results/<study>.shard-K-of-N/); the shards' folders merge with --merge");
  app.add_option("--merge", cmd->merge, "take the finished trials of these folders of the same study (shards, killed runs) into --out first, then run what none holds")
      ->expected(1, -1);
  return [cmd, &common]() {
    const ExperimentSpec spec = loadSpec(*cmd, common);
    const std::pair<int, int> shard = cmd->shard.empty() ? std::make_pair(0, 1) : parseShard(cmd->shard);
    if (shard.second > 1 && !cmd->merge.empty())
      throw InputError(SourceLocation{"--merge", 0, 0, ""}, "cannot be given with --shard: merge the shards into a folder of the whole study");
    int trace = 0;
    if (cmd->trace == "all") {
      trace = -1;
    } else {
      try {
        std::size_t used = 0;
        trace = std::stoi(cmd->trace, &used);
        if (used != cmd->trace.size() || trace < 0) throw std::invalid_argument("");
      } catch (const std::exception&) {
        throw InputError(SourceLocation{"--trace", 0, 0, ""}, "must be a number >= 0 or 'all' (got '" + cmd->trace + "')");
      }
    }
    const PluginRegistry plugins(PluginRegistry::defaultDirectories());
    const CompiledStudy study = compileStudy(spec, plugins);
    for (const std::string& note : study.notes) std::cerr << "note: " << note << '\n';

    StudyOptions options;
    options.out_dir = cmd->out;
    options.shard_index = shard.first;
    options.shard_count = shard.second;
    options.merge_from = cmd->merge;
    if (options.out_dir.empty() && shard.second > 1)
      options.out_dir = "results/" + spec.name + ".shard-" + std::to_string(shard.first) + "-of-" + std::to_string(shard.second);
    options.jobs = cmd->jobs;
    options.resume = cmd->resume;
    options.trace_trials = trace;
    options.stop = &g_stop_requested;
    const bool terminal = ::isatty(STDERR_FILENO);
    auto last_line = std::chrono::steady_clock::now();
    options.progress = [&](const StudyProgress& p) {
      const double fraction = p.total ? static_cast<double>(p.done) / p.total : 1.0;
      std::ostringstream line;
      line << p.done << "/" << p.total << " trials, " << p.successes << " successes";
      if (p.eta_s >= 0) line << ", " << duration(p.elapsed_s) << " elapsed, ETA " << duration(p.eta_s);
      if (terminal) {
        const int width = 30, filled = static_cast<int>(fraction * width);
        std::cerr << "\r[" << std::string(static_cast<std::size_t>(filled), '#') << std::string(static_cast<std::size_t>(width - filled), '.')
                  << "] " << line.str() << "   " << std::flush;
      } else {
        const auto now = std::chrono::steady_clock::now();
        if (now - last_line > std::chrono::seconds(10) || p.done == p.total) {
          std::cerr << "progress: " << line.str() << "\n";
          last_line = now;
        }
      }
    };
    std::signal(SIGINT, onStopSignal);
    std::signal(SIGTERM, onStopSignal);
    StudyResult r;
    try {
      r = runStudy(study, options);
    } catch (const StudyBusyError& e) {
      std::cerr << "grasplab run: " << e.what() << "\n";
      return 3;
    }
    if (terminal) std::cerr << "\n";
    std::cout << "study '" << r.summary.study << "'";
    if (!r.summary.shard.empty()) std::cout << " shard " << r.summary.shard;
    std::cout << " -> " << r.out_dir << " (" << r.trials_run << " trials run";
    if (r.trials_resumed) std::cout << ", " << r.trials_resumed << " from an earlier run";
    if (r.trials_merged) std::cout << ", " << r.trials_merged << " merged";
    std::cout << ")\n\n" << summaryTable(r.summary);
    if (const std::string why = failureReasonsText(r.summary); !why.empty()) std::cout << "\n" << why;
    std::set<std::string> methods;
    for (const ConditionSummary& c : r.summary.conditions) methods.insert(c.condition.factors.back().second);
    if (methods.size() > 1) std::cout << "\nmethods compared (against the first: difference, Fisher's exact test, and McNemar's exact test on the trials paired by seed):\n\n"
                                      << comparisonTable(compareMethods(r.summary.conditions));
    if (r.interrupted) {
      std::cerr << "grasplab run: interrupted; finished trials are saved. Continue with: grasplab run " << cmd->file
                << " --out " << r.out_dir << (cmd->shard.empty() ? "" : " --shard " + cmd->shard) << " --resume\n";
      return 130;
    }
    return 0;
  };
}

Action addTrial(CLI::App& app, const CommonOptions& common) {
  auto cmd = std::make_shared<StudyCommand>();
  auto condition = std::make_shared<std::string>();
  auto trial = std::make_shared<int>(0);
  auto trace = std::make_shared<std::string>();
  auto contacts = std::make_shared<std::string>();
  auto contacts_period = std::make_shared<double>(0.01);
  app.add_option("file", cmd->file, "experiment descriptor (TOML)")->required();
  app.add_option("--condition", *condition, "condition id (as in trials.csv) or index (0-based)")->required();
  app.add_option("--trial", *trial, "trial index within the condition")->check(wholeNumberAtLeastZero());
  app.add_option("--trace", *trace, "write the trial's control-rate trace to this CSV file");
  app.add_option("--contacts", *contacts, "write every contact point (ground truth) to this CSV file");
  app.add_option("--contacts-period", *contacts_period, "seconds between the contact file's samples (0: every control cycle)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--seed", cmd->seed, "study seed (overrides the descriptor)")->check(wholeNumberAtLeastZero());
  return [cmd, condition, trial, trace, contacts, contacts_period, &common]() {
    const ExperimentSpec spec = loadSpec(*cmd, common);
    const PluginRegistry plugins(PluginRegistry::defaultDirectories());
    const CompiledStudy study = compileStudy(spec, plugins);
    const std::vector<Condition> conditions = expandConditions(study);
    const Condition* chosen = nullptr;
    for (const Condition& c : conditions)
      if (c.id == *condition || std::to_string(c.index) == *condition) chosen = &c;
    if (!chosen) {
      std::string ids;
      for (const Condition& c : conditions) ids += "\n  " + std::to_string(c.index) + ": " + c.id;
      throw InputError(SourceLocation{"--condition", 0, 0, ""}, "no condition '" + *condition + "'; the study has:" + ids);
    }
    TraceCsv csv;
    TraceContactsCsv contact_csv;
    double next_contacts_t = 0.0;
    TraceSink sink;
    if (!trace->empty() || !contacts->empty())
      sink = [&](const TraceRow& row) {
        if (!trace->empty()) csv.add(row);
        if (!contacts->empty() && row.t >= next_contacts_t - 1e-9) {
          contact_csv.add(row);
          next_contacts_t = row.t + *contacts_period;
        }
      };
    const TrialRecord r = runTrial(study, *chosen, *trial, sink);
    if (!trace->empty()) csv.write(*trace);
    if (!contacts->empty()) contact_csv.write(*contacts);
    std::cout << chosen->id << " trial " << r.trial_index << " (seed " << r.seed << "): " << r.outcome;
    if (!r.reason.empty()) std::cout << " (" << r.reason << ")";
    std::cout << "\n  peak finger force " << r.peak_fingertip_force_n << " N (outer link " << r.peak_outer_link_force_n
              << " N), peak wrist force " << r.peak_wrist_force_n
              << " N, object rise " << r.object_rise_m << " m, touch order " << (r.touch_order.empty() ? "-" : r.touch_order)
              << ", " << r.sim_time_s << " s simulated in " << r.wall_time_s << " s\n";
    for (const auto& [k, v] : r.samples) std::cout << "  sample " << k << " = " << v << "\n";
    for (const auto& [k, v] : r.durations_s) std::cout << "  step " << k << ": " << v << " s\n";
    for (const auto& [k, v] : r.metrics) std::cout << "  metric " << k << " = " << v << "\n";
    if (!trace->empty()) std::cout << "  trace: " << *trace << "\n";
    if (!contacts->empty()) std::cout << "  contacts: " << *contacts << "\n";
    return r.outcome == "success" ? 0 : 1;
  };
}

Action addCompare(CLI::App& app, const CommonOptions&) {
  auto dirs = std::make_shared<std::vector<std::string>>();
  app.add_option("dirs", *dirs, "study output folders (each with summary.json)")->required();
  return [dirs]() {
    // Each folder labelled by its name (the whole path where two folders share a name).
    std::map<std::string, int> name_count;
    for (const std::string& d : *dirs) ++name_count[folderName(d)];
    std::vector<std::pair<std::string, StudySummary>> studies;
    for (const std::string& d : *dirs)
      studies.emplace_back(name_count[folderName(d)] > 1 ? d : folderName(d), loadSummaryJson(d + "/summary.json"));
    std::cout << comparisonTable(compareMethods(conditionsOfStudies(studies)));
    return 0;
  };
}

}  // namespace grasplab::cli

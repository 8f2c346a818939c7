// grasplab bench [--json]: where a trial's time goes and how fast studies run, measured in one
// run on this machine (BENCHMARKS.md explains the method):
//   1. Bullet alone: the wall time inside Bullet's stepSimulation during the trials below (the
//      same worlds in the same states), as physics steps per second;
//   2. GraspLab: the same steps with sensors, controllers and the running primitives;
//   3. one full trial per object of the descriptor: wall time and real-time factor, overall and
//      per primitive (phase_rtf), with Bullet's solver rows and sweeps per step (phase_solver);
//   4. a study of N trials with -j 1 and -j 2: trials per minute and parallel efficiency;
//   5. peak memory of one trial (a forked child runs it; its peak RSS above its start).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.hpp"
#include "grasplab/assets.hpp"
#include "grasplab/experiment_toml.hpp"
#include "grasplab/study.hpp"

namespace grasplab::cli {
namespace {

namespace fs = std::filesystem;

// kB from /proc/self/status (VmRSS, VmHWM).
long procStatusKb(const std::string& key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind(key + ":", 0) == 0) return std::stol(line.substr(key.size() + 1));
  return -1;
}

// Peak RSS (MB) a forked child adds while it runs one trial.
double trialPeakMemoryMb(const CompiledStudy& study, const Condition& condition) {
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) return -1.0;
  const pid_t pid = fork();
  if (pid == 0) {
    close(pipe_fd[0]);
    const long before = procStatusKb("VmRSS");
    (void)runTrial(study, condition, 0);
    const double mb = (procStatusKb("VmHWM") - before) / 1024.0;
    if (write(pipe_fd[1], &mb, sizeof mb) != static_cast<ssize_t>(sizeof mb)) _exit(1);
    _exit(0);
  }
  close(pipe_fd[1]);
  double mb = -1.0;
  if (pid < 0 || read(pipe_fd[0], &mb, sizeof mb) != static_cast<ssize_t>(sizeof mb)) mb = -1.0;
  close(pipe_fd[0]);
  if (pid > 0) waitpid(pid, nullptr, 0);
  return mb;
}

double studyTrialsPerMinute(const CompiledStudy& study, int jobs, const std::string& dir) {
  fs::remove_all(dir);
  StudyOptions o;
  o.out_dir = dir;
  o.jobs = jobs;
  const auto start = std::chrono::steady_clock::now();
  const StudyResult r = runStudy(study, o);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  fs::remove_all(dir);
  return r.trials_run / (s / 60.0);
}

std::string defaultDescriptor(const std::string& assets) {
  const fs::path p = fs::path(assets).parent_path() / "experiments" / "table1_repeatability.toml";
  return fs::exists(p) ? p.string() : "";
}

}  // namespace

Action addBench(CLI::App& app, const CommonOptions& common) {
  struct Options {
    bool json = false;
    std::string descriptor;
    int study_trials = 2;
  };
  auto o = std::make_shared<Options>();
  app.add_flag("--json", o->json, "print the figures as one JSON object");
  app.add_option("--descriptor", o->descriptor, "study to measure (default: experiments/table1_repeatability.toml)");
  app.add_option("--study-trials", o->study_trials, "trials per condition of the -j 1 / -j 2 study")->check(CLI::Range(1, 1000));
  return [o, &common]() {
    const std::string assets = assetDirectory(common);
    const std::string file = o->descriptor.empty() ? defaultDescriptor(assets) : o->descriptor;
    if (file.empty()) throw InputError(SourceLocation{"--descriptor", 0, 0, ""}, "no default descriptor found; pass --descriptor FILE");
    ExperimentSpec spec = loadExperimentFile(file);
    if (spec.asset_directory.empty()) spec.asset_directory = assets;
    spec.package_path = common.package_path;
    const PluginRegistry plugins(PluginRegistry::defaultDirectories());
    const auto compile_start = std::chrono::steady_clock::now();
    const CompiledStudy study = compileStudy(spec, plugins);
    const double startup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - compile_start).count();
    const std::vector<Condition> conditions = expandConditions(study);

    // 1-3: one full trial per condition.
    nlohmann::json trials = nlohmann::json::array();
    double wall = 0.0, physics = 0.0, sim = 0.0;
    std::int64_t steps = 0;
    // Per primitive, summed over the trials: simulated and wall seconds and Bullet's solver work
    // (the phases differ: the held ones carry the most contact rows).
    struct PhaseTotals {
      double sim_s = 0.0, wall_s = 0.0;
      SolverWork solver;
    };
    std::vector<std::string> phase_order;
    std::map<std::string, PhaseTotals> phases;
    for (const Condition& c : conditions) {
      const TrialRecord r = runTrial(study, c, 0);
      wall += r.wall_time_s;
      physics += r.physics_wall_time_s;
      sim += r.sim_time_s;
      steps += r.physics_steps;
      nlohmann::json trial_steps = nlohmann::json::array();
      for (std::size_t i = 0; i < r.durations_s.size() && i < r.step_costs.size(); ++i) {
        const auto& [name, sim_s] = r.durations_s[i];
        const TrialRecord::StepCost& cost = r.step_costs[i];
        trial_steps.push_back({{"step", name}, {"sim_s", sim_s}, {"wall_s", cost.wall_s}, {"rtf", cost.wall_s > 0.0 ? sim_s / cost.wall_s : 0.0}});
        if (!phases.count(name)) phase_order.push_back(name);
        PhaseTotals& phase = phases[name];
        phase.sim_s += sim_s;
        phase.wall_s += cost.wall_s;
        phase.solver += cost.solver;
      }
      trials.push_back({{"condition", c.id}, {"outcome", r.outcome}, {"wall_s", r.wall_time_s}, {"sim_s", r.sim_time_s},
                        {"rtf", r.sim_time_s / r.wall_time_s}, {"bullet_share", r.physics_wall_time_s / r.wall_time_s},
                        {"steps", trial_steps}});
    }
    // Per primitive: its real-time factor, and per physics step the solver's sweeps and rows (its
    // cost is about their product, every row touching each degree of freedom of the bodies it
    // couples).
    nlohmann::json phase_rtf = nlohmann::json::object();
    nlohmann::json phase_solver = nlohmann::json::object();
    for (const std::string& name : phase_order) {
      const PhaseTotals& phase = phases[name];
      phase_rtf[name] = phase.wall_s > 0.0 ? phase.sim_s / phase.wall_s : 0.0;
      const double physics_steps = phase.sim_s / spec.physics.time_step_s;
      const auto per_step = [&](std::int64_t n) { return physics_steps > 0.0 ? static_cast<double>(n) / physics_steps : 0.0; };
      const SolverWork& w = phase.solver;
      phase_solver[name] = {{"iterations_per_step", per_step(w.iterations)},
                            {"rows_per_step", per_step(w.rows())},
                            {"joint_rows_per_step", per_step(w.joint_rows)},
                            {"contact_rows_per_step", per_step(w.contact_rows)},
                            {"friction_rows_per_step", per_step(w.friction_rows)},
                            {"friction_torque_rows_per_step", per_step(w.friction_torque_rows)}};
    }
    const double raw_steps_per_s = steps / physics;
    const double grasplab_steps_per_s = steps / wall;
    // 4: studies on one and two threads (trials are independent; the ratio is the efficiency).
    ExperimentSpec small = spec;
    small.trials_per_condition = o->study_trials;
    for (ObjectSpec& obj : small.objects) obj.trials = 0;
    small.name = "bench";
    const CompiledStudy small_study = compileStudy(small, plugins);
    const std::string scratch = (fs::temp_directory_path() / ("grasplab_bench_" + std::to_string(getpid()))).string();
    const double tpm1 = studyTrialsPerMinute(small_study, 1, scratch + "_j1");
    const double tpm2 = studyTrialsPerMinute(small_study, 2, scratch + "_j2");
    // 5: memory.
    const double memory_mb = trialPeakMemoryMb(study, conditions.front());

    nlohmann::json j = {{"descriptor", file},
                        {"study_startup_s", startup_s},
                        {"raw_bullet_steps_per_s", raw_steps_per_s},
                        {"grasplab_steps_per_s", grasplab_steps_per_s},
                        {"overhead_ratio", wall / physics - 1.0},
                        {"trial_rtf", sim / wall},
                        {"phase_rtf", phase_rtf},
                        {"phase_solver", phase_solver},
                        {"trials", trials},
                        {"trials_per_min_j1", tpm1},
                        {"trials_per_min_j2", tpm2},
                        {"parallel_efficiency", tpm2 / (2.0 * tpm1)},
                        {"world_peak_rss_mb", memory_mb},
                        {"hardware_threads", std::thread::hardware_concurrency()}};
    if (o->json) {
      std::cout << j.dump(2) << "\n";
      return 0;
    }
    std::cout << std::fixed << std::setprecision(2) << "descriptor            " << file << "\n"
              << "study start-up        " << startup_s << " s (models parsed once per study)\n"
              << "Bullet alone          " << raw_steps_per_s << " steps/s (time inside stepSimulation)\n"
              << "GraspLab              " << grasplab_steps_per_s << " steps/s (with sensors, controllers, primitives)\n"
              << "overhead              " << 100.0 * (wall / physics - 1.0) << " %\n"
              << "trial real-time factor " << sim / wall << " (simulated s / wall s, one core)\n";
    for (const auto& t : trials)
      std::cout << "  " << std::left << std::setw(64) << t["condition"].get<std::string>() << std::right << " rtf "
                << t["rtf"].get<double>() << "  " << t["outcome"].get<std::string>() << "\n";
    std::cout << "real-time factor per primitive (summed over those trials; simulated s / wall s)\n";
    for (const std::string& name : phase_order)
      std::cout << "  " << std::left << std::setw(24) << name << std::right << " rtf " << phase_rtf[name].get<double>() << "  ("
                << phases[name].sim_s << " simulated s)\n";
    std::cout << "Bullet's solver per physics step and primitive (iterations: Gauss-Seidel sweeps; rows: joints + contact normals + friction + rolling/spinning)\n";
    for (const std::string& name : phase_order) {
      const nlohmann::json& s = phase_solver[name];
      std::cout << "  " << std::left << std::setw(24) << name << std::right << std::setprecision(1) << " iterations "
                << s["iterations_per_step"].get<double>() << "  rows " << s["rows_per_step"].get<double>() << " ("
                << s["joint_rows_per_step"].get<double>() << " + " << s["contact_rows_per_step"].get<double>() << " + "
                << s["friction_rows_per_step"].get<double>() << " + " << s["friction_torque_rows_per_step"].get<double>()
                << ")\n";
    }
    std::cout << std::setprecision(2);
    std::cout << "study -j 1             " << tpm1 << " trials/min\n"
              << "study -j 2             " << tpm2 << " trials/min (parallel efficiency " << 100.0 * tpm2 / (2.0 * tpm1) << " %)\n"
              << "one trial's peak RSS   " << memory_mb << " MB\n";
    return 0;
  };
}

}  // namespace grasplab::cli

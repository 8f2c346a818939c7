// The quickstart study (experiments/quickstart.toml) defined in C++ instead of TOML. Same
// numbers, same names, so the same seeds: its trials are identical to its TOML twin's.
//   build/bin/grasplab_cpp_quickstart OUT_DIR [TRIALS_PER_CONDITION] [JOBS]
#include <grasplab/study.hpp>

#include <iostream>
#include <string>

namespace {

grasplab::ExperimentSpec quickstart() {
  using namespace grasplab;
  constexpr double deg = 3.14159265358979323846 / 180.0;
  ExperimentSpec spec;
  spec.name = "quickstart";
  spec.seed = 2012;
  spec.trials_per_condition = 3;
  spec.launch.hover_m = 0.04;
  for (const std::string name : {"maglite", "screwdriver"}) {
    ObjectSpec o;
    o.name = name;
    o.asset = "objects/" + name + ".urdf";
    o.placement.center_m = {-0.19, 0.0};
    o.placement.half_size_m = {0.03, 0.05};
    o.placement.yaw_rad = {-20 * deg, 20 * deg};
    spec.objects.push_back(o);
  }
  spec.preshapes.push_back(PreshapeSpec{"cup", 0.0, {1.0, 1.0, 1.0}, {}});
  PerceptionErrorSpec small;
  small.name = "small";
  small.object_position = ErrorModel::ringOf(0.005, 0.01);
  small.object_yaw = ErrorModel::ringOf(2 * deg, 5 * deg);
  spec.perception.push_back(small);
  MethodSpec compliant;
  compliant.name = "compliant";
  auto step = [](const std::string& plugin, const std::string& role, double budget_s,
                 std::map<std::string, ParameterValue> parameters = {}) {
    StepSpec s;
    s.plugin = plugin;
    s.role = role;
    s.time_budget_s = budget_s;
    s.parameters = std::move(parameters);
    return s;
  };
  compliant.steps = {step("compliant_landing", "landing", 15),
                     step("compliant_grasp", "grasp", 15, {{"mode", ParameterValue::of(std::string("pinch"))}}),
                     step("lift_transport", "lift", 20,
                          {{"lift_height_m", ParameterValue::of(0.15)}, {"transport_y_m", ParameterValue::of(0.08)}}),
                     step("compliant_release", "release", 25)};
  spec.methods.push_back(compliant);
  spec.success.lift_height_m = 0.10;
  spec.success.hold_s = 0.5;
  spec.success.transport_tolerance_m = 0.03;
  spec.success.release_tolerance_m = 0.01;
  spec.descriptor_text = "# built in C++ by experiments/cpp_quickstart.cpp\n";
  return spec;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " OUT_DIR [TRIALS_PER_CONDITION] [JOBS]\n";
    return 2;
  }
  try {
    grasplab::ExperimentSpec spec = quickstart();
    if (argc > 2) spec.trials_per_condition = std::stoi(argv[2]);
    const grasplab::PluginRegistry plugins(grasplab::PluginRegistry::defaultDirectories());
    const grasplab::CompiledStudy study = grasplab::compileStudy(spec, plugins);
    grasplab::StudyOptions options;
    options.out_dir = argv[1];
    options.jobs = argc > 3 ? std::stoi(argv[3]) : 1;
    const grasplab::StudyResult result = grasplab::runStudy(study, options);
    std::cout << grasplab::summaryTable(result.summary);
  } catch (const grasplab::InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  return 0;
}

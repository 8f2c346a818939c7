// grasplab: the command-line program, a thin layer over the library.
#include <iostream>
#include <map>

#include "commands.hpp"
#include "grasplab/assets.hpp"
#include "grasplab/error.hpp"
#include "grasplab/version.hpp"

namespace grasplab::cli {

std::string assetDirectory(const CommonOptions& common) {
  std::string dir = common.assets.empty() ? defaultAssetDirectory() : common.assets;
  if (dir.empty())
    throw InputError(SourceLocation{}, "no asset directory found: pass --assets DIR or set GRASPLAB_ASSETS");
  return dir;
}

}  // namespace grasplab::cli

int main(int argc, char** argv) {
  using namespace grasplab;
  CLI::App app{"GraspLab: force-compliant grasping experiments on Bullet physics"};
  app.set_version_flag("--version", std::string("grasplab ") + kVersion);
  app.require_subcommand(1);
  cli::CommonOptions common;
  std::map<CLI::App*, cli::Action> actions;
  auto add_common = [&common](CLI::App* sub) {
    sub->add_option("--assets", common.assets, "asset directory (default: $GRASPLAB_ASSETS or the built-in one)");
    sub->add_option("--package-path", common.package_path,
                    "directories holding ROS-style packages for package:// URIs (also $GRASPLAB_PACKAGE_PATH)")
        ->delimiter(':');
  };
  {
    CLI::App* sub = app.add_subcommand("inspect", "describe a URDF: links, joints, masses, shapes");
    add_common(sub);
    actions[sub] = cli::addInspect(*sub, common);
  }
  {
    CLI::App* sub = app.add_subcommand("smoke", "a short physics smoke run: every object dropped on the table");
    add_common(sub);
    actions[sub] = cli::addSmoke(*sub, common);
  }
  {
    CLI::App* sub = app.add_subcommand("plugins", "list the primitive plugins and their parameters");
    actions[sub] = cli::addPlugins(*sub, common);
  }
  {
    CLI::App* sub = app.add_subcommand("validate", "check an experiment descriptor without running it");
    add_common(sub);
    actions[sub] = cli::addValidate(*sub, common);
  }
  {
    CLI::App* sub = app.add_subcommand("run", "run a study headlessly: results.sqlite, summary.json, trials.csv");
    add_common(sub);
    actions[sub] = cli::addRun(*sub, common);
  }
  {
    CLI::App* sub = app.add_subcommand("bench", "measure GraspLab against Bullet alone, trial speed, threads and memory");
    add_common(sub);
    actions[sub] = cli::addBench(*sub, common);
  }
  {
    CLI::App* sub = app.add_subcommand("trial", "re-run one trial of a study (same seed, same result), optionally traced");
    add_common(sub);
    actions[sub] = cli::addTrial(*sub, common);
  }
  {
    CLI::App* sub = app.add_subcommand("compare", "compare methods across study folders: rates, CIs, differences, Fisher's exact test");
    actions[sub] = cli::addCompare(*sub, common);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    for (auto& [sub, action] : actions)
      if (sub->parsed()) return action();
  } catch (const InputError& e) {
    std::cerr << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "grasplab: error: " << e.what() << '\n';
    return 1;
  }
  return 1;
}

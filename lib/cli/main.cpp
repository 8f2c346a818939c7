// grasplab: the command-line program, a thin layer over the library.
#include <filesystem>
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
  // A path from the command line or the environment is relative to the working directory, not
  // to a descriptor that later receives it (a descriptor's own study.assets is relative to it).
  return std::filesystem::absolute(dir).lexically_normal().string();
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
  // name, one line of help, whether it takes --assets/--package-path, the command's factory.
  struct Subcommand {
    const char* name;
    const char* help;
    bool uses_assets;
    cli::Action (*add)(CLI::App&, const cli::CommonOptions&);
  };
  const Subcommand subcommands[] = {
      {"inspect", "describe a URDF: links, joints, masses, shapes", true, cli::addInspect},
      {"smoke", "a short physics smoke run: every object dropped on the table", true, cli::addSmoke},
      {"plugins", "list the primitive plugins and their parameters", false, cli::addPlugins},
      {"validate", "check an experiment descriptor without running it", true, cli::addValidate},
      {"run", "run a study headlessly: results.sqlite, summary.json, trials.csv", true, cli::addRun},
      {"bench", "measure GraspLab against Bullet alone, trial speed, threads and memory", true, cli::addBench},
      {"trial", "re-run one trial of a study (same seed, same result), optionally traced", true, cli::addTrial},
      {"compare", "compare methods across study folders: rates, CIs, differences, Fisher's and paired McNemar tests", false, cli::addCompare},
  };
  for (const Subcommand& c : subcommands) {
    CLI::App* sub = app.add_subcommand(c.name, c.help);
    if (c.uses_assets) add_common(sub);
    actions[sub] = c.add(*sub, common);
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
  // --assets is relative to the working directory (loadSpec hands it to descriptors, whose own
  // study.assets is relative to the descriptor's folder).
  if (!common.assets.empty()) common.assets = std::filesystem::absolute(common.assets).lexically_normal().string();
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

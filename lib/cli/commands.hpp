// Subcommands of the grasplab program: each registers its options on the CLI11 app and returns
// the exit code (0 success, 1 failure, 2 bad input).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace grasplab::cli {

struct CommonOptions {
  std::string assets;                     // asset directory (default: grasplab::defaultAssetDirectory())
  std::vector<std::string> package_path;  // --package-path DIR[:DIR...]
};

using Action = std::function<int()>;

Action addInspect(CLI::App& app, const CommonOptions& common);
Action addSmoke(CLI::App& app, const CommonOptions& common);
Action addPlugins(CLI::App& app, const CommonOptions& common);
Action addValidate(CLI::App& app, const CommonOptions& common);
Action addRun(CLI::App& app, const CommonOptions& common);
Action addBench(CLI::App& app, const CommonOptions& common);
Action addCompare(CLI::App& app, const CommonOptions& common);
Action addTrial(CLI::App& app, const CommonOptions& common);

// Resolved asset directory; throws InputError when there is none.
std::string assetDirectory(const CommonOptions& common);

}  // namespace grasplab::cli

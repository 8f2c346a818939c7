// grasplab plugins [--json]: every primitive plugin found, with its parameters.
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "grasplab/plugin_host.hpp"

namespace grasplab::cli {

namespace {

const char* typeName(grasplab_parameter_type t) {
  switch (t) {
    case GRASPLAB_PARAM_REAL: return "real";
    case GRASPLAB_PARAM_INTEGER: return "integer";
    case GRASPLAB_PARAM_BOOLEAN: return "boolean";
    case GRASPLAB_PARAM_CHOICE: return "choice";
  }
  return "?";
}

std::vector<std::string> channelNames(uint32_t bits, bool sensors) {
  static const std::pair<uint32_t, const char*> s[] = {{GRASPLAB_SENSE_WRIST_FT, "wrist_ft"},   {GRASPLAB_SENSE_STRAIN, "strain"},
                                                       {GRASPLAB_SENSE_JOINTS, "joints"},       {GRASPLAB_SENSE_HAND_POSE, "hand_pose"},
                                                       {GRASPLAB_SENSE_PERCEPTION, "perception"}, {GRASPLAB_SENSE_GROUND_TRUTH, "ground_truth"}};
  static const std::pair<uint32_t, const char*> c[] = {{GRASPLAB_COMMAND_HAND_TWIST, "hand_twist"},
                                                       {GRASPLAB_COMMAND_FINGER_TARGETS, "finger_targets"},
                                                       {GRASPLAB_COMMAND_SPREAD, "spread"},
                                                       {GRASPLAB_COMMAND_FINGER_TORQUE, "finger_torque"}};
  std::vector<std::string> out;
  if (sensors) {
    for (const auto& [bit, name] : s)
      if (bits & bit) out.push_back(name);
  } else {
    for (const auto& [bit, name] : c)
      if (bits & bit) out.push_back(name);
  }
  return out;
}

}  // namespace

Action addPlugins(CLI::App& app, const CommonOptions&) {
  auto json = std::make_shared<bool>(false);
  auto dirs = std::make_shared<std::vector<std::string>>();
  app.add_flag("--json", *json, "machine-readable output");
  app.add_option("--plugin-path", *dirs, "extra plugin directories (searched after the defaults)")->delimiter(':');
  return [json, dirs]() {
    std::vector<std::string> search = PluginRegistry::defaultDirectories();
    search.insert(search.end(), dirs->begin(), dirs->end());
    const PluginRegistry registry(search);
    if (*json) {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& lib : registry.plugins()) {
        const PluginDescription& d = lib->description();
        nlohmann::json params = nlohmann::json::array();
        for (const PluginParameter& p : d.parameters) {
          nlohmann::json j{{"name", p.name},       {"type", typeName(p.type)}, {"default", p.default_value},
                           {"min", p.min_value},   {"max", p.max_value},       {"unit", p.unit},
                           {"description", p.description}};
          if (!p.choices.empty()) j["choices"] = p.choices;
          params.push_back(j);
        }
        out.push_back({{"name", d.name},
                       {"version", d.version},
                       {"description", d.description},
                       {"library", d.library_path},
                       {"sensors", channelNames(d.sensor_channels, true)},
                       {"commands", channelNames(d.command_channels, false)},
                       {"parameters", params}});
      }
      std::cout << nlohmann::json{{"plugins", out}, {"refused", registry.refused()}, {"search_path", search}}.dump(2) << '\n';
      return 0;
    }
    // The name column as wide as the longest name (and a space), so no name runs into its type.
    std::size_t name_width = 28;
    for (const auto& lib : registry.plugins())
      for (const PluginParameter& p : lib->description().parameters) name_width = std::max(name_width, p.name.size() + 1);
    for (const auto& lib : registry.plugins()) {
      const PluginDescription& d = lib->description();
      std::cout << d.name << ' ' << d.version << "  " << d.description << "\n  " << d.library_path << "\n";
      for (const PluginParameter& p : d.parameters) {
        // Choices and booleans by name (the JSON keeps the number: the choice's index, 0 or 1).
        std::cout << "    " << std::left << std::setw(static_cast<int>(name_width)) << p.name << std::setw(8) << typeName(p.type) << " default ";
        const bool named_choice = p.type == GRASPLAB_PARAM_CHOICE && p.default_value >= 0.0 &&
                                  p.default_value < static_cast<double>(p.choices.size());
        if (named_choice) std::cout << p.choices[static_cast<std::size_t>(p.default_value)];
        else if (p.type == GRASPLAB_PARAM_BOOLEAN) std::cout << (p.default_value != 0.0 ? "true" : "false");
        else std::cout << p.default_value;
        if (!p.unit.empty()) std::cout << ' ' << p.unit;
        if (p.type == GRASPLAB_PARAM_CHOICE) {
          std::cout << " (";
          for (std::size_t i = 0; i < p.choices.size(); ++i) std::cout << (i ? ", " : "") << p.choices[i];
          std::cout << ')';
        } else if (p.type != GRASPLAB_PARAM_BOOLEAN) {
          std::cout << " [" << p.min_value << ", " << p.max_value << ']';
        }
        std::cout << "  " << p.description << '\n';
      }
    }
    for (const std::string& r : registry.refused()) std::cerr << "refused: " << r << '\n';
    if (registry.plugins().empty()) std::cerr << "no plugins found\n";
    return 0;
  };
}

}  // namespace grasplab::cli

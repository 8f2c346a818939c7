// The host side of primitive plugins: discovery, ABI checks, parameter validation, and running an
// instance so that nothing it does (throwing, NaN commands, never finishing) can take the host
// down: each becomes a recorded outcome.
#pragma once

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "grasplab/plugin_abi.h"

namespace grasplab {

struct PluginParameter {
  std::string name;
  grasplab_parameter_type type = GRASPLAB_PARAM_REAL;
  double default_value = 0.0, min_value = 0.0, max_value = 0.0;
  std::string unit, description;
  std::vector<std::string> choices;  // CHOICE parameters
};

struct PluginDescription {
  std::string name, version, description;
  std::string library_path;
  std::vector<PluginParameter> parameters;
  uint32_t sensor_channels = 0, command_channels = 0;
};

// A library that could not be used: the message names the library and, for ABI problems, both
// versions or sizes.
class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class PluginLibrary {
 public:
  // Loads and checks a plugin library; throws PluginError.
  static std::shared_ptr<PluginLibrary> open(const std::string& path);
  ~PluginLibrary();
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;
  const PluginDescription& description() const { return description_; }
  const grasplab_plugin_api& api() const { return *api_; }

 private:
  PluginLibrary() = default;
  void* handle_ = nullptr;
  const grasplab_plugin_api* api_ = nullptr;
  PluginDescription description_;
};

class PluginRegistry {
 public:
  // Scans each directory for shared libraries exporting the GraspLab entry point. Later
  // directories do not replace a plugin name found earlier.
  explicit PluginRegistry(const std::vector<std::string>& directories);
  // The build tree's plugins/, the installed lib/grasplab/plugins beside the program, the
  // configured install prefix, then $GRASPLAB_PLUGIN_PATH (colon separated).
  static std::vector<std::string> defaultDirectories();
  const std::vector<std::shared_ptr<PluginLibrary>>& plugins() const { return plugins_; }
  std::shared_ptr<PluginLibrary> find(const std::string& name) const;
  // Libraries that export the entry point but were refused, with the reason.
  const std::vector<std::string>& refused() const { return refused_; }

 private:
  std::vector<std::shared_ptr<PluginLibrary>> plugins_;
  std::vector<std::string> refused_;
};

// A parameter value as a descriptor gives it: a number, a boolean, or a choice's name.
struct ParameterValue {
  double number = 0.0;
  std::string text;   // set for choices
  bool is_text = false;
  static ParameterValue of(double v) { return ParameterValue{v, "", false}; }
  static ParameterValue of(const std::string& s) { return ParameterValue{0.0, s, true}; }
};

// Full value vector in declaration order: defaults overridden by `given`. Every problem (unknown
// name with a suggestion, wrong type, out of range, unknown choice) is appended to `problems`.
std::vector<double> resolveParameters(const PluginDescription& plugin, const std::map<std::string, ParameterValue>& given,
                                      std::vector<std::string>& problems);

struct PrimitiveStep {
  int code = GRASPLAB_RUNNING;  // grasplab_status_code
  std::string reason;
  grasplab_command command{};
  std::vector<std::pair<std::string, double>> metrics;
};

// One running primitive. Exceptions inside the plugin arrive as GRASPLAB_PLUGIN_ERROR; a
// command with NaN or infinite numbers is turned into GRASPLAB_PLUGIN_ERROR too.
class PrimitiveInstance {
 public:
  // Creates and configures; throws PluginError with the plugin's message on failure.
  PrimitiveInstance(std::shared_ptr<PluginLibrary> library, const std::vector<double>& parameter_values);
  ~PrimitiveInstance();
  PrimitiveInstance(const PrimitiveInstance&) = delete;
  PrimitiveInstance& operator=(const PrimitiveInstance&) = delete;
  const PluginDescription& description() const { return library_->description(); }
  // Returns false with the plugin's message when start fails.
  bool start(const grasplab_sensor_frame& frame, std::string& error);
  PrimitiveStep update(const grasplab_sensor_frame& frame, double dt_s);

 private:
  std::shared_ptr<PluginLibrary> library_;
  void* instance_ = nullptr;
};

// Closest of `candidates` to `word` (edit distance), or "" when nothing is close.
std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace grasplab

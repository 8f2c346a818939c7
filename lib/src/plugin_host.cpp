#include "grasplab/plugin_host.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "grasplab/urdf_loader.hpp"

namespace grasplab {

namespace fs = std::filesystem;

std::shared_ptr<PluginLibrary> PluginLibrary::open(const std::string& path) {
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) throw PluginError(path + ": cannot load: " + dlerror());
  auto entry = reinterpret_cast<grasplab_plugin_entry_fn>(dlsym(handle, GRASPLAB_PLUGIN_ENTRY_SYMBOL));
  if (!entry) {
    dlclose(handle);
    throw PluginError(path + ": not a GraspLab plugin (no " GRASPLAB_PLUGIN_ENTRY_SYMBOL ")");
  }
  const grasplab_plugin_api* api = entry();
  auto refuse = [&](const std::string& why) {
    dlclose(handle);
    throw PluginError(path + ": " + why);
  };
  if (!api) refuse("the entry point returned no plugin table");
  if (api->abi_version != GRASPLAB_PLUGIN_ABI_VERSION)
    refuse("plugin ABI version " + std::to_string(api->abi_version) + ", this GraspLab needs version " +
           std::to_string(GRASPLAB_PLUGIN_ABI_VERSION) + "; rebuild the plugin");
  if (api->struct_size != sizeof(grasplab_plugin_api) || api->frame_size != sizeof(grasplab_sensor_frame) ||
      api->command_size != sizeof(grasplab_command))
    refuse("plugin table sizes (api " + std::to_string(api->struct_size) + ", frame " + std::to_string(api->frame_size) +
           ", command " + std::to_string(api->command_size) + " bytes) differ from this GraspLab's (api " +
           std::to_string(sizeof(grasplab_plugin_api)) + ", frame " + std::to_string(sizeof(grasplab_sensor_frame)) +
           ", command " + std::to_string(sizeof(grasplab_command)) + "); rebuild the plugin");
  if (!api->name || !*api->name || !api->create || !api->destroy || !api->configure || !api->start || !api->update)
    refuse("the plugin table is incomplete (name or functions missing)");
  auto lib = std::shared_ptr<PluginLibrary>(new PluginLibrary());
  lib->handle_ = handle;
  lib->api_ = api;
  PluginDescription& d = lib->description_;
  d.name = api->name;
  d.version = api->version ? api->version : "";
  d.description = api->description ? api->description : "";
  d.library_path = path;
  d.sensor_channels = api->sensor_channels;
  d.command_channels = api->command_channels;
  for (uint32_t i = 0; i < api->parameter_count; ++i) {
    const grasplab_parameter_spec& s = api->parameters[i];
    PluginParameter p;
    p.name = s.name ? s.name : "";
    p.type = static_cast<grasplab_parameter_type>(s.type);
    p.default_value = s.default_value;
    p.min_value = s.min_value;
    p.max_value = s.max_value;
    p.unit = s.unit ? s.unit : "";
    p.description = s.description ? s.description : "";
    if (s.choices && *s.choices) {
      std::stringstream in(s.choices);
      std::string item;
      while (std::getline(in, item, ',')) p.choices.push_back(item);
    }
    d.parameters.push_back(p);
  }
  return lib;
}

PluginLibrary::~PluginLibrary() {
  if (handle_) dlclose(handle_);
}

std::vector<std::string> PluginRegistry::defaultDirectories() {
  std::vector<std::string> dirs{GRASPLAB_BUILD_PLUGIN_DIR};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back((exe.parent_path().parent_path() / "lib" / "grasplab" / "plugins").string());
  dirs.push_back(GRASPLAB_INSTALL_PLUGIN_DIR);
  if (const char* env = std::getenv("GRASPLAB_PLUGIN_PATH"); env && *env)
    for (const std::string& d : PackageResolver::splitPath(env)) dirs.push_back(d);
  return dirs;
}

PluginRegistry::PluginRegistry(const std::vector<std::string>& directories) {
  std::vector<std::string> seen_paths;
  for (const std::string& dir : directories) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
      if (it->path().extension() == ".so") files.push_back(it->path());
    std::sort(files.begin(), files.end());
    for (const fs::path& file : files) {
      const std::string canonical = fs::weakly_canonical(file, ec).string();
      if (std::find(seen_paths.begin(), seen_paths.end(), canonical) != seen_paths.end()) continue;
      seen_paths.push_back(canonical);
      // Only libraries that export the entry point are plugins; others are skipped quietly.
      void* probe = dlopen(file.c_str(), RTLD_LAZY | RTLD_LOCAL);
      if (!probe) {
        refused_.push_back(file.string() + ": cannot load: " + dlerror());
        continue;
      }
      const bool is_plugin = dlsym(probe, GRASPLAB_PLUGIN_ENTRY_SYMBOL) != nullptr;
      dlclose(probe);
      if (!is_plugin) continue;
      try {
        auto lib = PluginLibrary::open(file.string());
        if (!find(lib->description().name)) plugins_.push_back(lib);
      } catch (const PluginError& e) {
        refused_.push_back(e.what());
      }
    }
  }
}

std::shared_ptr<PluginLibrary> PluginRegistry::find(const std::string& name) const {
  for (const auto& p : plugins_)
    if (p->description().name == name) return p;
  return nullptr;
}

std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const std::string& c : candidates) {
    std::vector<std::size_t> row(c.size() + 1);
    for (std::size_t j = 0; j <= c.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= word.size(); ++i) {
      std::size_t diagonal = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= c.size(); ++j) {
        const std::size_t up = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (word[i - 1] == c[j - 1] ? 0 : 1)});
        diagonal = up;
      }
    }
    if (row[c.size()] < best_distance) {
      best_distance = row[c.size()];
      best = c;
    }
  }
  return best;
}

std::vector<double> resolveParameters(const PluginDescription& plugin, const std::map<std::string, ParameterValue>& given,
                                      std::vector<std::string>& problems) {
  std::vector<double> values;
  std::vector<std::string> names;
  for (const PluginParameter& p : plugin.parameters) {
    values.push_back(p.default_value);
    names.push_back(p.name);
  }
  for (const auto& [name, value] : given) {
    auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
      const std::string suggestion = closestMatch(name, names);
      problems.push_back("plugin '" + plugin.name + "' has no parameter '" + name + "'" +
                         (suggestion.empty() ? "" : " (did you mean '" + suggestion + "'?)"));
      continue;
    }
    const std::size_t i = static_cast<std::size_t>(it - names.begin());
    const PluginParameter& p = plugin.parameters[i];
    const std::string where = "parameter '" + name + "' of plugin '" + plugin.name + "'";
    if (p.type == GRASPLAB_PARAM_CHOICE) {
      if (!value.is_text) {
        problems.push_back(where + " must be one of the names " + [&] {
          std::string all;
          for (const auto& c : p.choices) all += (all.empty() ? "" : ", ") + c;
          return all;
        }());
        continue;
      }
      auto c = std::find(p.choices.begin(), p.choices.end(), value.text);
      if (c == p.choices.end()) {
        problems.push_back(where + ": unknown choice '" + value.text + "'");
        continue;
      }
      values[i] = static_cast<double>(c - p.choices.begin());
      continue;
    }
    if (value.is_text) {
      problems.push_back(where + " must be a number, not \"" + value.text + "\"");
      continue;
    }
    const double v = value.number;
    if (!std::isfinite(v)) {
      problems.push_back(where + " must be finite");
      continue;
    }
    if (p.type == GRASPLAB_PARAM_INTEGER && v != std::floor(v)) {
      problems.push_back(where + " must be a whole number");
      continue;
    }
    if (p.type == GRASPLAB_PARAM_BOOLEAN && v != 0.0 && v != 1.0) {
      problems.push_back(where + " must be true or false");
      continue;
    }
    if (v < p.min_value || v > p.max_value) {
      std::ostringstream msg;
      msg << where << " = " << v << " is outside [" << p.min_value << ", " << p.max_value << "]" << (p.unit.empty() ? "" : " " + p.unit);
      problems.push_back(msg.str());
      continue;
    }
    values[i] = v;
  }
  return values;
}

PrimitiveInstance::PrimitiveInstance(std::shared_ptr<PluginLibrary> library, const std::vector<double>& values)
    : library_(std::move(library)) {
  char error[256] = {0};
  instance_ = library_->api().create(error, sizeof error);
  if (!instance_) throw PluginError(library_->description().name + ": create failed: " + error);
  if (library_->api().configure(instance_, values.data(), static_cast<uint32_t>(values.size()), error, sizeof error) != 0) {
    library_->api().destroy(instance_);
    instance_ = nullptr;
    throw PluginError(library_->description().name + ": configure failed: " + error);
  }
}

PrimitiveInstance::~PrimitiveInstance() {
  if (instance_) library_->api().destroy(instance_);
}

bool PrimitiveInstance::start(const grasplab_sensor_frame& frame, std::string& error) {
  char text[256] = {0};
  if (library_->api().start(instance_, &frame, text, sizeof text) != 0) {
    error = text;
    return false;
  }
  return true;
}

PrimitiveStep PrimitiveInstance::update(const grasplab_sensor_frame& frame, double dt_s) {
  PrimitiveStep step;
  step.command.struct_size = sizeof(grasplab_command);
  grasplab_status status{};
  status.struct_size = sizeof(grasplab_status);
  status.code = GRASPLAB_PLUGIN_ERROR;
  std::strcpy(status.reason, "the plugin did not set a status");
  library_->api().update(instance_, &frame, dt_s, &step.command, &status);
  step.code = status.code;
  status.reason[sizeof status.reason - 1] = '\0';
  step.reason = status.reason;
  for (uint32_t i = 0; i < std::min<uint32_t>(status.metric_count, GRASPLAB_MAX_METRICS); ++i) {
    status.metrics[i].name[sizeof status.metrics[i].name - 1] = '\0';
    step.metrics.emplace_back(status.metrics[i].name, status.metrics[i].value);
  }
  if (step.code < GRASPLAB_RUNNING || step.code > GRASPLAB_PLUGIN_ERROR) {
    step.code = GRASPLAB_PLUGIN_ERROR;
    step.reason = "invalid status code " + std::to_string(status.code);
  }
  // Commands must be finite numbers.
  const grasplab_command& c = step.command;
  bool finite = true;
  for (int k = 0; k < 3; ++k) finite = finite && std::isfinite(c.twist_linear_mps[k]) && std::isfinite(c.twist_angular_radps[k]);
  for (int f = 0; f < GRASPLAB_FINGERS; ++f)
    finite = finite && std::isfinite(c.finger_target_rad[f]) && std::isfinite(c.finger_torque_limit_nm[f]);
  finite = finite && std::isfinite(c.spread_target_rad) && std::isfinite(c.arm_hold_gain_per_s[0]) && std::isfinite(c.arm_hold_gain_per_s[1]);
  if (!finite) {
    step.code = GRASPLAB_PLUGIN_ERROR;
    step.reason = "command with a NaN or infinite value";
  }
  return step;
}

}  // namespace grasplab

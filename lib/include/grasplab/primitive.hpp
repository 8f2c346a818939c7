// Writing a GraspLab primitive in C++: derive from grasplab::plugin::Primitive, describe it in a
// static info(), and end the source file with GRASPLAB_REGISTER_PRIMITIVE(Class). This layer
// (header only) turns the class into the C ABI of plugin_abi.h and catches every exception at the
// boundary, so that a throwing primitive becomes a recorded plugin_error, never a crash.
//
// A primitive sees only what a real robot measures (the SensorFrame) and returns what a real robot
// accepts (the Command). It never touches Bullet or ground truth.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstring>
#include <exception>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "grasplab/plugin_abi.h"

namespace grasplab::plugin {

using Vec3 = Eigen::Vector3d;

inline Vec3 vec3(const double* v) { return Vec3(v[0], v[1], v[2]); }
inline Eigen::Quaterniond quat(const double* xyzw) { return Eigen::Quaterniond(xyzw[3], xyzw[0], xyzw[1], xyzw[2]); }

// rad: the BH8-280's inner finger joint fully closed (140 deg); finger targets never exceed it.
inline constexpr double kFingerClosedInnerRad = 2.44;

// Read-only view of one control cycle's measurements (see grasplab_sensor_frame for frames).
class SensorFrame {
 public:
  explicit SensorFrame(const grasplab_sensor_frame& raw) : raw_(raw) {}
  const grasplab_sensor_frame& raw() const { return raw_; }
  double time() const { return raw_.time_s; }                        // s since start
  Vec3 wristForce() const { return vec3(raw_.wrist_force_n); }        // N, sensor frame
  Vec3 wristTorque() const { return vec3(raw_.wrist_torque_nm); }     // N m, sensor frame
  // The wrist force expressed in the palm frame.
  Vec3 wristForcePalm() const { return quat(raw_.sensor_in_palm_xyzw) * wristForce(); }
  // The sensor frame's origin (m, palm frame): the point wristTorque() is about.
  Vec3 sensorOriginPalm() const { return vec3(raw_.sensor_in_palm_m); }
  // The wrist torque about a point given in the palm frame (N m, palm axes): about a fingertip,
  // a push on that tip alone shows no torque.
  Vec3 wristTorquePalmAbout(const Vec3& point_palm_m) const {
    return quat(raw_.sensor_in_palm_xyzw) * wristTorque() + (sensorOriginPalm() - point_palm_m).cross(wristForcePalm());
  }
  int strain(int finger) const { return raw_.strain_counts[finger]; }  // raw counts
  Vec3 fingertip(int finger) const { return vec3(raw_.fingertip_palm_m[finger]); }  // m, palm frame
  double fingerInner(int finger) const { return raw_.finger_inner_rad[finger]; }  // rad, inner joint
  // rad, inner-joint units: the finger motor's position, the one its target is compared with
  // (above fingerInner after the TorqueSwitch broke away, when the motor drives the outer link).
  double fingerMotor(int finger) const { return raw_.finger_motor_rad[finger]; }
  bool fingerReached(int finger) const { return raw_.finger_reached[finger] != 0; }
  bool fingerStuck(int finger) const { return raw_.finger_stuck[finger] != 0; }
  double spread() const { return raw_.spread_rad; }
  Eigen::Isometry3d palmPose() const {  // palm frame in world (from encoders)
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = quat(raw_.palm_orientation_xyzw).toRotationMatrix();
    t.translation() = vec3(raw_.palm_position_m);
    return t;
  }
  Eigen::Isometry3d objectPose() const {  // perceived
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = quat(raw_.object_orientation_xyzw).toRotationMatrix();
    t.translation() = vec3(raw_.object_position_m);
    return t;
  }
  Vec3 surfacePoint() const { return vec3(raw_.surface_point_m); }    // perceived, world
  Vec3 surfaceNormal() const { return vec3(raw_.surface_normal); }
  // The host's geometric grasp planner (declare GRASPLAB_SENSE_GRASP_PLANNER to get it). It plans
  // on the perceived object model and table; the plan is in the world frame. Throws
  // std::runtime_error when the host offers no planner or the planner failed to run (a plan that
  // found nothing is returned with found == 0 and its reason).
  bool hasGraspPlanner() const { return raw_.services != nullptr && raw_.services->plan_grasp != nullptr; }
  grasplab_grasp_plan planGrasp(grasplab_grasp_request request) const {
    if (!hasGraspPlanner()) throw std::runtime_error("the host offers no grasp planner (declare GRASPLAB_SENSE_GRASP_PLANNER)");
    request.struct_size = sizeof request;
    grasplab_grasp_plan plan{};
    plan.struct_size = sizeof plan;
    if (raw_.services->plan_grasp(raw_.services->context, &request, &plan) != 0)
      throw std::runtime_error(std::string("grasp planner: ") + plan.reason);
    return plan;
  }

 private:
  const grasplab_sensor_frame& raw_;
};

enum class TwistFrame { Palm = 0, World = 1 };

// What the primitive asks of the robot this cycle. Channels not set keep their last command.
// The command of the cycle that returns `succeeded` is applied too, and what it sets carries over
// to the next primitive (a grasp's last finger stop and squeeze, a stopped hand); the command of
// a cycle that returns `failed` is not applied.
class Command {
 public:
  explicit Command(grasplab_command& raw) : raw_(raw) {}
  void handTwist(const Vec3& linear_mps, const Vec3& angular_radps, TwistFrame frame = TwistFrame::Palm) {
    raw_.flags |= GRASPLAB_COMMAND_HAND_TWIST;
    raw_.twist_frame = static_cast<int32_t>(frame);
    for (int k = 0; k < 3; ++k) raw_.twist_linear_mps[k] = linear_mps[k], raw_.twist_angular_radps[k] = angular_radps[k];
  }
  void fingerTargets(const std::array<double, GRASPLAB_FINGERS>& inner_rad) {
    raw_.flags |= GRASPLAB_COMMAND_FINGER_TARGETS;
    for (int f = 0; f < GRASPLAB_FINGERS; ++f) raw_.finger_target_rad[f] = inner_rad[static_cast<std::size_t>(f)];
  }
  void spread(double rad) {
    raw_.flags |= GRASPLAB_COMMAND_SPREAD;
    raw_.spread_target_rad = rad;
  }
  // How stiffly the arm holds the hand on its commanded path (1/s; negative: the arm's configured
  // gain); this primitive's alone: the next starts with the configured gains.
  void armHoldGains(double position_per_s, double orientation_per_s) {
    raw_.flags |= GRASPLAB_COMMAND_ARM_HOLD;
    raw_.arm_hold_gain_per_s[0] = position_per_s;
    raw_.arm_hold_gain_per_s[1] = orientation_per_s;
  }
  void fingerTorqueLimits(const std::array<double, GRASPLAB_FINGERS>& nm) {
    raw_.flags |= GRASPLAB_COMMAND_FINGER_TORQUE;
    for (int f = 0; f < GRASPLAB_FINGERS; ++f) raw_.finger_torque_limit_nm[f] = nm[static_cast<std::size_t>(f)];
  }

 private:
  grasplab_command& raw_;
};

class Status {
 public:
  static Status running() { return Status(GRASPLAB_RUNNING, ""); }
  static Status succeeded() { return Status(GRASPLAB_SUCCEEDED, ""); }
  static Status failed(std::string reason) { return Status(GRASPLAB_FAILED, std::move(reason)); }
  // A figure for the trial record (s, N, m, ...); at most GRASPLAB_MAX_METRICS are kept.
  Status& metric(std::string name, double value) {
    metrics_.emplace_back(std::move(name), value);
    return *this;
  }
  int code() const { return code_; }
  const std::string& reason() const { return reason_; }
  const std::vector<std::pair<std::string, double>>& metrics() const { return metrics_; }

 private:
  Status(int code, std::string reason) : code_(code), reason_(std::move(reason)) {}
  int code_;
  std::string reason_;
  std::vector<std::pair<std::string, double>> metrics_;
};

// A parameter declaration: name, type, default, allowed range, unit, one line of description.
struct ParameterSpec {
  std::string name;
  grasplab_parameter_type type = GRASPLAB_PARAM_REAL;
  double default_value = 0.0, min_value = 0.0, max_value = 0.0;
  std::string unit, choices, description;
};

inline ParameterSpec real(std::string name, double def, double lo, double hi, std::string unit, std::string description) {
  return ParameterSpec{std::move(name), GRASPLAB_PARAM_REAL, def, lo, hi, std::move(unit), "", std::move(description)};
}
inline ParameterSpec integer(std::string name, int def, int lo, int hi, std::string unit, std::string description) {
  return ParameterSpec{std::move(name), GRASPLAB_PARAM_INTEGER, double(def), double(lo), double(hi), std::move(unit), "", std::move(description)};
}
inline ParameterSpec boolean(std::string name, bool def, std::string description) {
  return ParameterSpec{std::move(name), GRASPLAB_PARAM_BOOLEAN, def ? 1.0 : 0.0, 0.0, 1.0, "", "", std::move(description)};
}
inline ParameterSpec choice(std::string name, std::string choices, int def, std::string description) {
  int n = 1;
  for (char c : choices) n += c == ',' ? 1 : 0;
  return ParameterSpec{std::move(name), GRASPLAB_PARAM_CHOICE, static_cast<double>(def), 0.0, static_cast<double>(n - 1),
                       "", std::move(choices), std::move(description)};
}

struct PrimitiveInfo {
  std::string name, version, description;
  std::vector<ParameterSpec> parameters;
  uint32_t sensor_channels = 0;
  uint32_t command_channels = 0;
};

// Validated parameter values by name (the host checked names, types and ranges).
class Parameters {
 public:
  Parameters() = default;
  explicit Parameters(std::map<std::string, double> values) : values_(std::move(values)) {}
  double get(const std::string& name) const {
    auto it = values_.find(name);
    if (it == values_.end()) throw std::invalid_argument("no parameter '" + name + "'");
    return it->second;
  }
  int getInt(const std::string& name) const { return static_cast<int>(get(name)); }

 private:
  std::map<std::string, double> values_;
};

class Primitive {
 public:
  virtual ~Primitive() = default;
  virtual void configure(const Parameters& /*parameters*/) {}
  virtual void start(const SensorFrame& frame) = 0;
  virtual Status update(const SensorFrame& frame, double dt_s, Command& command) = 0;
};

namespace detail {

inline void copyText(char* out, uint32_t size, const std::string& text) {
  if (!out || size == 0) return;
  std::strncpy(out, text.c_str(), size - 1);
  out[size - 1] = '\0';
}

template <typename P>
struct Adapter {
  struct Storage {
    PrimitiveInfo info;
    std::vector<grasplab_parameter_spec> specs;
    grasplab_plugin_api api{};
  };
  static Storage& storage() {
    static Storage s = [] {
      Storage st;
      st.info = P::info();
      for (const ParameterSpec& p : st.info.parameters)
        st.specs.push_back(grasplab_parameter_spec{p.name.c_str(), p.type, p.default_value, p.min_value, p.max_value,
                                                   p.unit.c_str(), p.choices.c_str(), p.description.c_str()});
      return st;
    }();
    return s;
  }
  static void* create(char* error, uint32_t size) {
    try {
      return new P();
    } catch (const std::exception& e) {
      copyText(error, size, e.what());
    } catch (...) {
      copyText(error, size, "unknown exception in create");
    }
    return nullptr;
  }
  static void destroy(void* instance) { delete static_cast<P*>(instance); }
  static int configure(void* instance, const double* values, uint32_t count, char* error, uint32_t size) {
    try {
      const auto& specs = storage().info.parameters;
      if (count != specs.size()) throw std::invalid_argument("parameter count mismatch");
      std::map<std::string, double> m;
      for (uint32_t i = 0; i < count; ++i) m[specs[i].name] = values[i];
      static_cast<P*>(instance)->configure(Parameters(std::move(m)));
      return 0;
    } catch (const std::exception& e) {
      copyText(error, size, e.what());
    } catch (...) {
      copyText(error, size, "unknown exception in configure");
    }
    return 1;
  }
  static int start(void* instance, const grasplab_sensor_frame* frame, char* error, uint32_t size) {
    try {
      static_cast<P*>(instance)->start(SensorFrame(*frame));
      return 0;
    } catch (const std::exception& e) {
      copyText(error, size, e.what());
    } catch (...) {
      copyText(error, size, "unknown exception in start");
    }
    return 1;
  }
  static void update(void* instance, const grasplab_sensor_frame* frame, double dt, grasplab_command* command,
                     grasplab_status* status) {
    try {
      Command c(*command);
      const Status s = static_cast<P*>(instance)->update(SensorFrame(*frame), dt, c);
      status->code = s.code();
      copyText(status->reason, sizeof status->reason, s.reason());
      status->metric_count = 0;
      for (const auto& [name, value] : s.metrics()) {
        if (status->metric_count >= GRASPLAB_MAX_METRICS) break;
        grasplab_metric& m = status->metrics[status->metric_count++];
        copyText(m.name, sizeof m.name, name);
        m.value = value;
      }
    } catch (const std::exception& e) {
      status->code = GRASPLAB_PLUGIN_ERROR;
      copyText(status->reason, sizeof status->reason, e.what());
    } catch (...) {
      status->code = GRASPLAB_PLUGIN_ERROR;
      copyText(status->reason, sizeof status->reason, "unknown exception in update");
    }
  }
  static const grasplab_plugin_api* api() {
    Storage& s = storage();
    if (s.api.abi_version == 0) {
      s.api.abi_version = GRASPLAB_PLUGIN_ABI_VERSION;
      s.api.struct_size = sizeof(grasplab_plugin_api);
      s.api.frame_size = sizeof(grasplab_sensor_frame);
      s.api.command_size = sizeof(grasplab_command);
      s.api.name = s.info.name.c_str();
      s.api.version = s.info.version.c_str();
      s.api.description = s.info.description.c_str();
      s.api.parameter_count = static_cast<uint32_t>(s.specs.size());
      s.api.parameters = s.specs.data();
      s.api.sensor_channels = s.info.sensor_channels;
      s.api.command_channels = s.info.command_channels;
      s.api.create = &create;
      s.api.destroy = &destroy;
      s.api.configure = &configure;
      s.api.start = &start;
      s.api.update = &update;
    }
    return &s.api;
  }
};

}  // namespace detail
}  // namespace grasplab::plugin

// Ends a primitive's source file: exports the plugin entry point for class `Class`, which must
// have `static grasplab::plugin::PrimitiveInfo info()` and a default constructor.
#define GRASPLAB_REGISTER_PRIMITIVE(Class)                                                  \
  extern "C" __attribute__((visibility("default"))) const grasplab_plugin_api* grasplab_plugin_entry(void) { \
    return ::grasplab::plugin::detail::Adapter<Class>::api();                               \
  }

// Header-only helpers shared by the force-compliant primitives: the compliant velocity along one
// axis, v = K_fp * deadband(F_target - f) with f low-pass filtered and v limited (paper Eq. 3-4),
// and its four declared parameters.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "grasplab/primitive.hpp"

namespace grasplab::plugin {

inline double deadband(double x, double width) {
  if (std::fabs(x) <= width) return 0.0;
  return x > 0 ? x - width : x + width;
}

struct ComplianceDefaults {
  double gain_mps_per_n = 0.004;  // K_fp
  double deadband_n = 0.5;
  double filter_hz = 10.0;
  double max_speed_mps = 0.03;
};

// The parameters force_gain_mps_per_n, deadband_n, force_filter_hz and max_speed_mps.
inline std::vector<ParameterSpec> complianceParameters(const ComplianceDefaults& d = {}) {
  return {real("force_gain_mps_per_n", d.gain_mps_per_n, 0.0, 0.2, "m/s/N", "K_fp: compliant velocity per newton of force error"),
          real("deadband_n", d.deadband_n, 0.0, 10.0, "N", "force errors smaller than this give no motion"),
          real("force_filter_hz", d.filter_hz, 0.0, 250.0, "Hz", "first-order low-pass on the wrist force (0: none)"),
          real("max_speed_mps", d.max_speed_mps, 0.001, 0.5, "m/s", "limit on the compliant velocity")};
}

class ForceCompliance {
 public:
  void configure(const Parameters& p) {
    gain_ = p.get("force_gain_mps_per_n");
    deadband_ = p.get("deadband_n");
    filter_hz_ = p.get("force_filter_hz");
    max_speed_ = p.get("max_speed_mps");
  }
  void reset(double force = 0.0) { filtered_ = force; }
  // Feeds one force sample (N) taken `dt_s` after the last; returns the filtered force.
  double filter(double force, double dt_s) {
    const double alpha = filter_hz_ > 0 ? 1.0 - std::exp(-2.0 * M_PI * filter_hz_ * dt_s) : 1.0;
    filtered_ += alpha * (force - filtered_);
    return filtered_;
  }
  double filtered() const { return filtered_; }
  // The compliant velocity toward `target_n` from the filtered force, with an optional wider
  // deadband and a lower speed limit.
  double velocity(double target_n, double deadband_n = -1.0, double max_speed_mps = -1.0) const {
    const double width = deadband_n >= 0 ? deadband_n : deadband_;
    const double limit = max_speed_mps >= 0 ? std::min(max_speed_mps, max_speed_) : max_speed_;
    return std::clamp(gain_ * deadband(target_n - filtered_, width), -limit, limit);
  }

 private:
  double gain_ = 0.004, deadband_ = 0.5, filter_hz_ = 10.0, max_speed_ = 0.03, filtered_ = 0.0;
};

}  // namespace grasplab::plugin

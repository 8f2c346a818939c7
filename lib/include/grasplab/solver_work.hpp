// What Bullet's constraint solver did: rows and Gauss-Seidel sweeps, summed over solves. A step's
// cost is about its rows times its sweeps, each row touching every degree of freedom of the
// bodies it couples (BENCHMARKS.md), so these say where a phase's time goes without a profiler.
#pragma once

#include <cstdint>

namespace grasplab {

struct SolverWork {
  std::int64_t solves = 0;                // constraint solves (one per island per step)
  std::int64_t iterations = 0;            // Gauss-Seidel sweeps, summed over the solves
  std::int64_t joint_rows = 0;            // rows of joint limits and mimic couplings, summed over the solves
  std::int64_t contact_rows = 0;          // normal rows, one per contact point, summed over the solves
  std::int64_t friction_rows = 0;         // tangential friction rows (two per contact point), summed
  std::int64_t friction_torque_rows = 0;  // rolling and spinning (torsional) friction rows, summed

  std::int64_t rows() const { return joint_rows + contact_rows + friction_rows + friction_torque_rows; }
};

// The work between two readings of a running total (later - earlier).
inline SolverWork operator-(const SolverWork& later, const SolverWork& earlier) {
  return {later.solves - earlier.solves,
          later.iterations - earlier.iterations,
          later.joint_rows - earlier.joint_rows,
          later.contact_rows - earlier.contact_rows,
          later.friction_rows - earlier.friction_rows,
          later.friction_torque_rows - earlier.friction_torque_rows};
}

inline SolverWork& operator+=(SolverWork& total, const SolverWork& more) {
  total.solves += more.solves;
  total.iterations += more.iterations;
  total.joint_rows += more.joint_rows;
  total.contact_rows += more.contact_rows;
  total.friction_rows += more.friction_rows;
  total.friction_torque_rows += more.friction_torque_rows;
  return total;
}

}  // namespace grasplab

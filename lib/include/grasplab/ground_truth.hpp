// GROUND TRUTH, for evaluation, plots and tests only. A real robot cannot measure these; a
// primitive never receives them unless an experiment deliberately grants it (and the results then
// say so).
#pragma once

#include <LinearMath/btTransform.h>

#include <array>
#include <vector>

#include "grasplab/rig.hpp"

class btMultiBodyDynamicsWorld;

namespace grasplab {

struct GroundTruthContacts {
  std::vector<double> finger_normal_force_n;  // per finger: total normal force on its links, N
  std::vector<double> finger_object_force_n;  // per finger: the part of it from `object` (0 without one), N
  std::vector<double> finger_outer_force_n;   // per finger: the part of it on the outer (distal, fingertip) link, N
  double palm_normal_force_n = 0.0;           // on the tip (palm) link, N
  double peak_finger_force_n = 0.0;           // largest per-finger total (inner and outer links), N
  double peak_outer_link_force_n = 0.0;       // largest per-finger outer-link force, N: what the BH8-280's
                                              // fingertip-force rating (15 N active) is about
};

// Sums the normal forces of the last step's contacts on each finger's links (inner and outer)
// and on the palm, against anything outside the robot; with `object`, each finger's share from
// it alone as well (what the finger does to the object, apart from its push on the table). The
// sums are of magnitudes: an object caught in a finger's crook, pressed on the inner link by the
// outer one, counts both contacts' forces although they mostly cancel on the object.
GroundTruthContacts measureContactForces(btMultiBodyDynamicsWorld& world, const HandArmRig& rig, const btMultiBody* object = nullptr);

// The total normal force of the last step's contacts between two multibodies (any of their
// links), N; 0 when they do not touch.
double contactForceBetween(btMultiBodyDynamicsWorld& world, const btMultiBody& a, const btMultiBody& b);

// Two bodies whose contacts carry more normal force than this touch, N (the trial judge's
// "lifted clear of the table" and the traces' contact flags).
inline constexpr double kTouchingForceN = 0.05;

}  // namespace grasplab

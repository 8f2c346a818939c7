// Internal: the angle of a rotation given as a unit quaternion.
#pragma once

#include <LinearMath/btQuaternion.h>

#include <cmath>

namespace grasplab {

// The angle (rad, in [0, pi]) of the rotation `q`, the shorter way round: 2 atan2(|v|, |w|) of
// its vector part v and scalar part w. No acos, so no NaN when rounding puts |w| above 1.
inline double rotationAngle(const btQuaternion& q) {
  return 2.0 * std::atan2(btVector3(q.x(), q.y(), q.z()).length(), std::fabs(q.w()));
}

}  // namespace grasplab

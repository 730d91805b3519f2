#pragma once

// Angles around the chimney's axis, for the chimney model's own files (chimney*.cc; not part of
// its API): the octagon's panels and the wrapping of angles to [0, 2 pi).

#include <cmath>

#include "simulation/noise.h"

namespace flue::sim {

inline constexpr double kTwoPi = 2 * M_PI;
inline constexpr double kInvTwoPi = 1 / kTwoPi;
inline constexpr double kPanelAngle = M_PI / 4;  // octagon
inline constexpr double kPanelsPerRadian = 4 / M_PI;

// Angles here come from atan2 or small offsets of it: a floor is enough (fmod is slow).
inline double WrapAngle(double theta) { return theta - kTwoPi * FastFloor(theta * kInvTwoPi); }

// Signed difference a - b wrapped to [-pi, pi).
inline double AngleDiff(double a, double b) { return WrapAngle(a - b + M_PI) - M_PI; }

}  // namespace flue::sim

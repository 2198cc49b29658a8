#pragma once
// ScrewValveGait: the claw's turning gait, which the valve's scripted expert runs clockwise and
// its scripted probe counter-clockwise.
#include <array>

#include "lirf/envs/bullet/valve/world.hpp"

namespace lirf::envs {

// A four-phase turning gait for all three fingers at once, repeated: sweep (closed fingers
// abduct across the prongs), open (fingers swing out, clear of the prongs), return (abduct back
// while open), close (swing in between the prongs). `direction` +1 turns the valve clockwise
// (tightens), -1 counter-clockwise. At the servos' speed limit an abduction stroke outlasts its
// phase, so the phases blend. How fast it tightens the valve is checked by
// tests/envs/test_valve.cpp ("valve scripted turning gait tightens the valve from random
// starts").
class ScrewValveGait {
 public:
  static constexpr int phases = 4;
  static constexpr double sweep = 0.45;                   // abduction amplitude (rad)
  static constexpr double closed[2] = {0.25, -0.2};       // proximal, distal flexion (rad)
  static constexpr double opened[2] = {-0.55, 0.0};

  // The joint targets of `phase` (taken modulo the cycle) as an action.
  static ScrewValve::Action action(int phase, int direction) {
    const double d = direction >= 0 ? 1.0 : -1.0;
    const int k = ((phase % phases) + phases) % phases;
    const double abduction = (k == 0 || k == 1) ? -d * sweep : d * sweep;  // sweep, open: far end
    const double* flexion = (k == 0 || k == 3) ? closed : opened;          // sweep, close: closed
    std::array<double, ScrewValve::num_joints> q{};
    for (int f = 0; f < ScrewValve::num_fingers; ++f) {
      q[3 * f] = abduction;
      q[3 * f + 1] = flexion[0];
      q[3 * f + 2] = flexion[1];
    }
    return ScrewValve::action_for(q);
  }
};

}  // namespace lirf::envs

// Compile-time checks of units.hpp against the C library's M_PI.
#include "suma/core/units.hpp"

#include <cmath>

namespace suma {
static_assert(kPi == M_PI, "kPi must be the same double as M_PI");
static_assert(kDegToRad == M_PI / 180.0, "kDegToRad must be the same double as M_PI / 180");
static_assert(deg2rad(180.0) == kPi && rad2deg(kPi) == 180.0);
}  // namespace suma

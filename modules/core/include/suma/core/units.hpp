#pragma once
// Angle units: the one definition of pi and of the degree for the C++ code (shaders have their own).
namespace suma {

/// The same double as M_PI (checked in units.cpp).
inline constexpr double kPi = 3.14159265358979323846;
/// One degree in radians: kPi / 180, the same double as M_PI / 180.0.
inline constexpr double kDegToRad = kPi / 180.0;

/// Degrees to radians: `deg * kDegToRad` (bit for bit what `deg * (M_PI / 180.0)` gives).
constexpr double deg2rad(double deg) { return deg * kDegToRad; }
/// Radians to degrees: `rad / kDegToRad`, the inverse of deg2rad written as a division (multiplying
/// by 180 / kPi differs from it in the last bit for some inputs).
constexpr double rad2deg(double rad) { return rad / kDegToRad; }

}  // namespace suma

#pragma once
#include <string>

namespace suma {
/// The project version, "MAJOR.MINOR.PATCH".
std::string version();
}  // namespace suma

namespace suma {
/// The Eigen version this build uses, "3.4.0".
std::string eigenVersion();
}  // namespace suma

#pragma once
#include <string>

namespace suma::geo {
/// "2.1.2": the GeographicLib this build links.
std::string geographiclibVersion();
}  // namespace suma::geo

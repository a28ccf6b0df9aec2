#include "suma/geo/version.hpp"

#include <GeographicLib/Config.h>

std::string suma::geo::geographiclibVersion() { return GEOGRAPHICLIB_VERSION_STRING; }

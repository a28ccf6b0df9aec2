#include <GeographicLib/Config.h>

#include "suma/geo/version.hpp"

std::string suma::geo::geographiclibVersion() { return GEOGRAPHICLIB_VERSION_STRING; }

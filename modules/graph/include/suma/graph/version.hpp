#pragma once
#include <string>

namespace suma::graph {
/// "3.0.14": the CHOLMOD library found at run time (cholmod_version()).
std::string cholmodVersion();
}  // namespace suma::graph

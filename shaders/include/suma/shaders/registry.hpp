#pragma once
// The SPIR-V of every compute shader, compiled and validated at build time (cmake/SumaShaders.cmake).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace suma::shaders {

struct SpirvView {
  const std::uint32_t* words;
  std::size_t count;  // number of 32-bit words
};

/// The embedded SPIR-V of shader `name` ("preprocess/project"); throws std::out_of_range if unknown.
SpirvView spirv(const std::string& name);

/// Names of all embedded shaders, sorted.
std::vector<std::string> names();

}  // namespace suma::shaders

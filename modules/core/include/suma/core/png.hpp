#pragma once
// A small PNG writer (8-bit grey or RGB; each row filtered as libpng would choose, then zlib's
// deflate): no image library needed for range images, map pictures and plots.
#include <cstdint>
#include <string>
#include <vector>

namespace suma {

/// Writes `pixels` (row-major, `channels` = 1 or 3 bytes per pixel) to `path`; throws suma::Error.
void writePng(const std::string& path, int width, int height, int channels,
              const std::vector<std::uint8_t>& pixels);

}  // namespace suma

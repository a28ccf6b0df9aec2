#include "suma/core/png.hpp"

#include <cstdlib>
#include <fstream>

#include <zlib.h>

#include "suma/core/crc32.hpp"
#include "suma/core/errors.hpp"

namespace suma {

namespace {

void putU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}

void putChunk(std::vector<std::uint8_t>& out, const char* type, const std::vector<std::uint8_t>& body) {
  putU32(out, static_cast<std::uint32_t>(body.size()));
  std::vector<std::uint8_t> typed(type, type + 4);
  typed.insert(typed.end(), body.begin(), body.end());
  out.insert(out.end(), typed.begin(), typed.end());
  putU32(out, crc32(typed.data(), typed.size()));
}

/// Paeth's predictor (PNG filter type 4).
std::uint8_t paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return static_cast<std::uint8_t>(pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
}

/// The scanlines, each filtered with the PNG filter (None, Sub, Up or Paeth) whose output has the
/// least sum of absolute values as signed bytes (libpng's heuristic), the filter byte before it.
std::vector<std::uint8_t> filteredScanlines(int width, int height, int channels,
                                            const std::vector<std::uint8_t>& pixels) {
  const std::size_t stride = static_cast<std::size_t>(width) * channels;
  const auto bpp = static_cast<std::size_t>(channels);
  std::vector<std::uint8_t> out;
  out.reserve((stride + 1) * height);
  std::vector<std::uint8_t> zero(stride, 0), candidate(stride);
  std::vector<std::uint8_t> best(stride);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* row = pixels.data() + static_cast<std::size_t>(y) * stride;
    const std::uint8_t* up = y > 0 ? row - stride : zero.data();
    std::uint64_t best_cost = ~std::uint64_t{0};
    std::uint8_t best_type = 0;
    for (std::uint8_t type : {0, 1, 2, 4}) {
      std::uint64_t cost = 0;
      for (std::size_t i = 0; i < stride; ++i) {
        const int a = i >= bpp ? row[i - bpp] : 0, b = up[i], c = i >= bpp ? up[i - bpp] : 0;
        const int pred = type == 0 ? 0 : type == 1 ? a : type == 2 ? b : paeth(a, b, c);
        candidate[i] = static_cast<std::uint8_t>(row[i] - pred);
        const auto v = static_cast<std::int8_t>(candidate[i]);
        cost += static_cast<std::uint64_t>(std::abs(static_cast<int>(v)));
      }
      if (cost < best_cost) {
        best_cost = cost;
        best_type = type;
        best.swap(candidate);
      }
    }
    out.push_back(best_type);
    out.insert(out.end(), best.begin(), best.end());
  }
  return out;
}

/// The zlib stream of `raw` (deflate, level 6).
std::vector<std::uint8_t> zlibDeflate(const std::vector<std::uint8_t>& raw, const std::string& path) {
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<std::uint8_t> z(size);
  if (compress2(z.data(), &size, raw.data(), static_cast<uLong>(raw.size()), 6) != Z_OK)
    throw Error("writePng(" + path + "): zlib could not compress the image");
  z.resize(size);
  return z;
}

}  // namespace

void writePng(const std::string& path, int width, int height, int channels,
              const std::vector<std::uint8_t>& pixels) {
  if (width <= 0 || height <= 0 || (channels != 1 && channels != 3) ||
      pixels.size() != static_cast<std::size_t>(width) * height * channels) {
    throw Error("writePng(" + path + "): bad image size or channel count");
  }
  std::vector<std::uint8_t> ihdr;
  putU32(ihdr, static_cast<std::uint32_t>(width));
  putU32(ihdr, static_cast<std::uint32_t>(height));
  ihdr.insert(ihdr.end(), {8, static_cast<std::uint8_t>(channels == 3 ? 2 : 0), 0, 0, 0});
  std::vector<std::uint8_t> file = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  putChunk(file, "IHDR", ihdr);
  putChunk(file, "IDAT", zlibDeflate(filteredScanlines(width, height, channels, pixels), path));
  putChunk(file, "IEND", {});
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(file.data()), static_cast<std::streamsize>(file.size()));
  out.close();  // a full disk shows only when the buffer is written
  if (!out) throw Error("cannot write PNG file '" + path + "': check that the directory exists and has room");
}

}  // namespace suma

#pragma once
// Host copies of the per-pixel maps of paper step 2 (vertex, normal and index maps).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace suma {

inline constexpr std::uint32_t kInvalidIndex = 0xFFFFFFFFu;

struct RangeImage {
  int width = 0;
  int height = 0;
  /// (x, y, z, range) per pixel, row-major; range == 0 marks an empty pixel.
  std::vector<Eigen::Vector4f> vertices;
  /// (nx, ny, nz, 1) per pixel; w == 0 marks an invalid normal.
  std::vector<Eigen::Vector4f> normals;
  /// Index of the point that won the pixel, kInvalidIndex where empty.
  std::vector<std::uint32_t> indices;

  void resize(int w, int h) {
    width = w;
    height = h;
    const auto n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    vertices.assign(n, Eigen::Vector4f::Zero());
    normals.assign(n, Eigen::Vector4f::Zero());
    indices.assign(n, kInvalidIndex);
  }
  std::size_t pixel(int u, int v) const { return static_cast<std::size_t>(v) * width + u; }
  std::size_t validVertices() const;
  std::size_t validNormals() const;
};

inline std::size_t RangeImage::validVertices() const {
  std::size_t n = 0;
  for (const auto& v : vertices) n += v.w() > 0.0f;
  return n;
}
inline std::size_t RangeImage::validNormals() const {
  std::size_t n = 0;
  for (const auto& v : normals) n += v.w() > 0.0f;
  return n;
}

}  // namespace suma

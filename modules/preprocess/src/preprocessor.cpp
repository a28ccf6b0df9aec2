#include "suma/preprocess/preprocessor.hpp"

#include <chrono>

#include "suma/core/errors.hpp"

namespace suma::preprocess {

namespace {
std::size_t pixelCount(const SensorGeometry& g) {
  g.validate();
  return static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height);
}
}  // namespace

Preprocessor::Preprocessor(const gpu::Context& ctx, const SensorGeometry& geometry,
                           std::uint32_t initial_point_capacity)
    : ctx_(&ctx),
      geometry_(geometry),
      pixels_(pixelCount(geometry)),
      project_(ctx),
      vertex_(ctx),
      normal_(ctx),
      keys_(ctx, pixels_ * sizeof(std::uint64_t), gpu::MemoryUsage::DeviceLocal, "preprocess keys"),
      vertices_(ctx, pixels_ * 16, gpu::MemoryUsage::DeviceLocal, "vertex map"),
      normals_(ctx, pixels_ * 16, gpu::MemoryUsage::DeviceLocal, "normal map"),
      indices_(ctx, pixels_ * sizeof(std::uint32_t), gpu::MemoryUsage::DeviceLocal, "index map"),
      cmd_(ctx),
      timer_(ctx, 8) {
  point_capacity_ = std::max<std::uint32_t>(initial_point_capacity, 1024);
  points_ = std::make_unique<gpu::Buffer>(ctx, point_capacity_ * sizeof(Point), gpu::MemoryUsage::HostUpload,
                                          "scan points");
  times_ = std::make_unique<gpu::Buffer>(ctx, point_capacity_ * sizeof(float), gpu::MemoryUsage::HostUpload,
                                         "scan point times");
}

void Preprocessor::run(const Scan& scan, PreprocessTiming* timing, const Deskew& deskew) {
  const auto t0 = std::chrono::steady_clock::now();
  if (scan.points.size() > 0xFFFFFFFEu) throw Error("scan has more than 2^32 - 2 points");
  const auto n = static_cast<std::uint32_t>(scan.points.size());
  if (n > point_capacity_) {  // grow geometrically; scans rarely change size much
    while (point_capacity_ < n) point_capacity_ *= 2;
    points_ = std::make_unique<gpu::Buffer>(*ctx_, point_capacity_ * sizeof(Point),
                                            gpu::MemoryUsage::HostUpload, "scan points");
    times_ = std::make_unique<gpu::Buffer>(*ctx_, point_capacity_ * sizeof(float),
                                           gpu::MemoryUsage::HostUpload, "scan point times");
  }
  points_->upload(scan.points.data(), n * sizeof(Point));
  if (deskew.mode == Deskew::Mode::Times) {
    if (scan.time_offset_s.size() != scan.points.size()) {
      throw Error("deskewing by per-point times needs one time per point (the scan has " +
                  std::to_string(scan.time_offset_s.size()) + " for " + std::to_string(n) + " points)");
    }
    times_->upload(scan.time_offset_s.data(), n * sizeof(float));
  }

  auto passes = gpu::submitTimed(cmd_, timer_, [&] {
    timer_.scope(cmd_, "project",
                 [&] { project_.record(cmd_, *points_, *times_, n, keys_, geometry_, deskew); });
    timer_.scope(cmd_, "vertex_map", [&] {
      vertex_.record(cmd_, *points_, *times_, keys_, vertices_, indices_, geometry_, deskew);
    });
    timer_.scope(cmd_, "normal_map", [&] { normal_.record(cmd_, vertices_, normals_, geometry_); });
  });

  if (timing) {
    timing->gpu_ms = std::move(passes);
    timing->wall_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
}

RangeImage Preprocessor::download() const {
  RangeImage img;
  img.resize(geometry_.width, geometry_.height);
  vertices_.download(img.vertices.data(), pixels_ * 16);
  normals_.download(img.normals.data(), pixels_ * 16);
  indices_.download(img.indices.data(), pixels_ * sizeof(std::uint32_t));
  return img;
}

}  // namespace suma::preprocess

#pragma once
// Paper step 2, front door: a scan in, vertex / normal / index maps out (on the GPU).
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "suma/core/range_image.hpp"
#include "suma/core/scan.hpp"
#include "suma/core/sensor.hpp"
#include "suma/gpu/buffer.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/gpu/timer.hpp"
#include "suma/preprocess/normal_map_pass.hpp"
#include "suma/preprocess/projection_pass.hpp"
#include "suma/preprocess/vertex_map_pass.hpp"

namespace suma::preprocess {

struct PreprocessTiming {
  std::vector<std::pair<std::string, double>> gpu_ms;  ///< per pass, from timestamp queries
  double wall_ms = 0.0;                                ///< upload + record + submit + wait
};

class Preprocessor {
 public:
  Preprocessor(const gpu::Context& ctx, const SensorGeometry& geometry,
               std::uint32_t initial_point_capacity = 131072);

  /// Uploads the scan, runs projection, vertex map and normal map, and waits for the GPU. A deskew in
  /// Times mode needs the scan's per-point times (one per point; else an Error).
  void run(const Scan& scan, PreprocessTiming* timing = nullptr, const Deskew& deskew = {});
  /// The maps of the last run, copied to the host.
  RangeImage download() const;

  const SensorGeometry& geometry() const { return geometry_; }
  const gpu::Buffer& vertexMap() const { return vertices_; }
  const gpu::Buffer& normalMap() const { return normals_; }
  const gpu::Buffer& indexMap() const { return indices_; }

 private:
  const gpu::Context* ctx_;
  SensorGeometry geometry_;
  std::size_t pixels_;
  ProjectionPass project_;
  VertexMapPass vertex_;
  NormalMapPass normal_;
  std::unique_ptr<gpu::Buffer> points_;
  std::unique_ptr<gpu::Buffer> times_;  ///< per-point times (Deskew::Mode::Times), same capacity
  std::uint32_t point_capacity_ = 0;
  gpu::Buffer keys_;
  gpu::Buffer vertices_;
  gpu::Buffer normals_;
  gpu::Buffer indices_;
  gpu::CommandBuffer cmd_;
  gpu::GpuTimer timer_;
};

}  // namespace suma::preprocess

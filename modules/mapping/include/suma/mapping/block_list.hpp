#pragma once
// The blocks of surfel slots (SUMA_WG_1D each, one workgroup of the per-surfel passes) that a pass
// dispatches: chosen on the host from the block bounds (SurfelMap::blockBoundsInUse), uploaded, and
// read by the shader as gl_WorkGroupID.x -> block (docs/decisions.md 56). A culled block then costs
// nothing; dispatching it to return at once cost a few microseconds per block and pass on lavapipe,
// which on a long drive's map (thousands of old blocks) was the larger part of a render.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "suma/gpu/buffer.hpp"

namespace suma::mapping {

class BlockList {
 public:
  BlockList(const gpu::Context& ctx, std::string name);
  /// Uploads `blocks` (ascending block indices); record the dispatch after this and before the next
  /// set() (one list per submission).
  void set(std::vector<std::uint32_t> blocks);
  std::uint32_t size() const { return static_cast<std::uint32_t>(blocks_.size()); }
  /// The slots in use (of `slots_in_use`) that the listed blocks cover: what the pass dispatched
  /// work for (stats.csv's surfels_render_model).
  std::uint32_t slots(std::uint32_t slots_in_use) const;
  const gpu::Buffer& buffer() const { return *buffer_; }

 private:
  const gpu::Context* ctx_;
  std::string name_;
  std::unique_ptr<gpu::Buffer> buffer_;  ///< host-visible, grown geometrically
  std::vector<std::uint32_t> blocks_;    ///< the host's copy of the list
};

/// The blocks b < blocks with keep(bounds[b]), ascending.
template <typename Keep>
std::vector<std::uint32_t> selectBlocks(const std::vector<std::uint32_t>& bounds, Keep keep) {
  std::vector<std::uint32_t> out;
  out.reserve(bounds.size());
  for (std::uint32_t b = 0; b < bounds.size(); ++b) {
    if (keep(bounds[b])) out.push_back(b);
  }
  return out;
}

}  // namespace suma::mapping

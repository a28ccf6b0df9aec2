#include "suma/mapping/surfel_map.hpp"

#include <algorithm>
#include <string>

#include "suma/core/errors.hpp"

namespace suma::mapping {

namespace {

std::size_t hostBudgetBytes(const MapConfig& config) {
  if (!(config.host_memory_mib >= 0.0)) {
    throw ConfigError("map.host_memory_mib must be >= 0 (0: no limit), got " +
                      std::to_string(config.host_memory_mib));
  }
  return static_cast<std::size_t>(config.host_memory_mib * 1024.0 * 1024.0);
}

}  // namespace

SurfelMap::SurfelMap(const gpu::Context& ctx, const MapConfig& config)
    : config_(config), host_(hostBudgetBytes(config)) {
  if (config.capacity < 1024) throw ConfigError("map.capacity must be at least 1024 surfels");
  const VkDeviceSize bytes = VkDeviceSize(config.capacity) * sizeof(GpuSurfel);
  for (int i = 0; i < 2; ++i) {
    surfels_[i] = std::make_unique<gpu::Buffer>(ctx, bytes, gpu::MemoryUsage::DeviceLocal,
                                                i == 0 ? "surfels A" : "surfels B");
  }
  block_bounds_ = std::make_unique<gpu::Buffer>(ctx, VkDeviceSize(numBlocks()) * 4,
                                                gpu::MemoryUsage::DeviceLocal, "surfel block bounds");
  block_oldest_ = std::make_unique<gpu::Buffer>(ctx, VkDeviceSize(numBlocks()) * 4,
                                                gpu::MemoryUsage::DeviceLocal, "surfel block oldest");
  invalidateBlockBounds();
  // An empty map: no block holds a surfel, so creation's lowering makes each block's bound exact.
  const std::vector<std::uint32_t> empty(numBlocks(), SUMA_BLOCK_EMPTY);
  block_oldest_->upload(empty.data(), empty.size() * 4);
}

void SurfelMap::setPose(std::uint32_t id, const Eigen::Isometry3d& T_world_scan) {
  if (id >= poses_.size()) poses_.resize(id + 1, Eigen::Isometry3d::Identity());
  if (id + 1 < poses_.size() && !poses_[id].isApprox(T_world_scan, 0.0)) ++pose_revision_;
  poses_[id] = T_world_scan;
}

void SurfelMap::append(const std::vector<GpuSurfel>& surfels) {
  if (surfels.empty()) return;
  if (surfels.size() > capacity() - count_) {
    throw Error("SurfelMap::append: " + std::to_string(surfels.size()) + " surfels do not fit (" +
                std::to_string(count_) + " of " + std::to_string(capacity()) + " slots in use)");
  }
  this->surfels().upload(surfels.data(), surfels.size() * sizeof(GpuSurfel),
                         VkDeviceSize(count_) * sizeof(GpuSurfel));
  boundAppended(count_, surfels);
  count_ += static_cast<std::uint32_t>(surfels.size());
}

void SurfelMap::invalidateBlockBounds() {
  const std::vector<std::uint32_t> unknown(numBlocks(), SUMA_BLOCK_UNKNOWN);
  block_bounds_->upload(unknown.data(), unknown.size() * 4);
  const std::vector<std::uint32_t> oldest_unknown(numBlocks(), 0u);
  block_oldest_->upload(oldest_unknown.data(), oldest_unknown.size() * 4);
}

std::vector<std::uint32_t> SurfelMap::blockBoundsInUse() const {
  std::vector<std::uint32_t> bounds((count_ + SUMA_WG_1D - 1) / SUMA_WG_1D);
  if (!bounds.empty()) block_bounds_->download(bounds.data(), bounds.size() * 4);
  return bounds;
}

std::vector<std::uint32_t> SurfelMap::blockOldestInUse() const {
  std::vector<std::uint32_t> oldest((count_ + SUMA_WG_1D - 1) / SUMA_WG_1D);
  if (!oldest.empty()) block_oldest_->download(oldest.data(), oldest.size() * 4);
  return oldest;
}

void SurfelMap::boundAppended(std::uint32_t first, const std::vector<GpuSurfel>& appended) {
  if (appended.empty()) return;
  const std::uint32_t b0 = first / SUMA_WG_1D;
  const std::uint32_t b1 = (first + static_cast<std::uint32_t>(appended.size()) - 1) / SUMA_WG_1D;
  std::vector<std::uint32_t> bounds(b1 - b0 + 1, 0u), oldest(b1 - b0 + 1, SUMA_BLOCK_EMPTY);
  for (std::size_t k = 0; k < appended.size(); ++k) {
    const std::size_t b = (first + k) / SUMA_WG_1D - b0;
    bounds[b] = std::max(bounds[b], appended[k].updated);
    oldest[b] = std::min(oldest[b], appended[k].created);
  }
  if (first % SUMA_WG_1D != 0) {  // older surfels share it
    bounds[0] = SUMA_BLOCK_UNKNOWN;
    oldest[0] = 0u;
  }
  block_bounds_->upload(bounds.data(), bounds.size() * 4, VkDeviceSize(b0) * 4);
  block_oldest_->upload(oldest.data(), oldest.size() * 4, VkDeviceSize(b0) * 4);
}

void SurfelMap::swapAfterCompaction(std::uint32_t count) {
  current_ = 1 - current_;
  count_ = count;
}

std::vector<GpuSurfel> SurfelMap::download() const {
  std::vector<GpuSurfel> live;
  forEachLive([&](const GpuSurfel* s, std::size_t n) { live.insert(live.end(), s, s + n); });
  return live;
}

std::vector<GpuSurfel> SurfelMap::downloadGpu() const {
  std::vector<GpuSurfel> live;
  forEachLiveOnGpu([&](const GpuSurfel* s, std::size_t n) { live.insert(live.end(), s, s + n); });
  return live;
}

std::size_t SurfelMap::liveOnGpu() const {
  std::size_t n = 0;
  forEachLiveOnGpu([&](const GpuSurfel*, std::size_t count) { n += count; });
  return n;
}

void SurfelMap::forEachLiveOnGpu(const std::function<void(const GpuSurfel*, std::size_t)>& visit) const {
  constexpr std::uint32_t kChunk = 1u << 18;  // 12 MiB at a time
  std::vector<GpuSurfel> chunk, live;
  for (std::uint32_t first = 0; first < count_; first += kChunk) {
    const std::uint32_t n = std::min(kChunk, count_ - first);
    chunk.resize(n);
    surfels().download(chunk.data(), VkDeviceSize(n) * sizeof(GpuSurfel),
                       VkDeviceSize(first) * sizeof(GpuSurfel));
    live.clear();
    for (const GpuSurfel& s : chunk) {
      if (s.flags & SUMA_SURFEL_ALIVE) live.push_back(s);
    }
    if (!live.empty()) visit(live.data(), live.size());
  }
}

std::vector<Eigen::Vector3f> SurfelMap::createdSince(std::uint32_t first_scan,
                                                     std::uint32_t tail_slots) const {
  std::vector<Eigen::Vector3f> out;
  const std::uint32_t n = std::min(tail_slots, count_);
  if (n == 0) return out;
  std::vector<GpuSurfel> tail(n);
  surfels().download(tail.data(), VkDeviceSize(n) * sizeof(GpuSurfel),
                     VkDeviceSize(count_ - n) * sizeof(GpuSurfel));
  for (const GpuSurfel& s : tail) {
    if (!(s.flags & SUMA_SURFEL_ALIVE) || s.created < first_scan || s.pose_id >= poses_.size()) continue;
    const Eigen::Vector3d p(s.position.x, s.position.y, s.position.z);
    out.push_back((poses_[s.pose_id] * p).cast<float>());
  }
  return out;
}

void SurfelMap::forEachLive(const std::function<void(const GpuSurfel*, std::size_t)>& visit) const {
  forEachLiveOnGpu(visit);
  host_.forEach([&](std::uint32_t, const GpuSurfel* s, std::size_t n) { visit(s, n); });
}

}  // namespace suma::mapping

#include "suma/mapping/host_store.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <string>

#include <unistd.h>

#include "suma/core/errors.hpp"

namespace suma::mapping {

namespace {

std::string systemError() { return std::strerror(errno); }

// An unnamed file in TMPDIR (default /tmp): created, then unlinked at once, so that the system
// removes it when the process ends, however it ends.
std::string spillDirectory() {
  const char* env = std::getenv("TMPDIR");
  return env && *env ? env : "/tmp";
}

std::FILE* openSpillFile(const std::string& dir) {
  std::string path = dir + "/suma-spill-XXXXXX";
  const int fd = ::mkstemp(path.data());
  if (fd < 0) {
    throw Error("cannot create the surfel map's spill file in '" + dir + "' (" + systemError() +
                "): set TMPDIR to a writable directory, or raise map.host_memory_mib");
  }
  ::unlink(path.c_str());
  std::FILE* f = ::fdopen(fd, "w+b");
  if (!f) {
    ::close(fd);
    throw Error("cannot open the surfel map's spill file (" + systemError() + ")");
  }
  return f;
}

}  // namespace

HostSurfelStore::HostSurfelStore(std::size_t memory_budget_bytes) : budget_(memory_budget_bytes) {}
HostSurfelStore::~HostSurfelStore() = default;
HostSurfelStore::HostSurfelStore(HostSurfelStore&&) noexcept = default;
HostSurfelStore& HostSurfelStore::operator=(HostSurfelStore&&) noexcept = default;

void HostSurfelStore::add(const Surfel* surfels, std::size_t count) {
  // Room for exactly what arrives (push_back's doubling would hold up to twice the payload).
  std::map<std::uint32_t, std::size_t> arriving;
  for (std::size_t i = 0; i < count; ++i) ++arriving[surfels[i].pose_id];
  for (const auto& [id, n] : arriving) {
    if (auto m = memory_.find(id); m != memory_.end()) m->second.reserve(m->second.size() + n);
  }
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint32_t id = surfels[i].pose_id;
    auto it = memory_.find(id);
    if (it == memory_.end()) {
      // A spilled group that grows comes back to memory first: one extent per group.
      std::vector<Surfel> group;
      if (auto s = spilled_.find(id); s != spilled_.end()) {
        group = unspill(s);
        memory_size_ += group.size();
      }
      group.reserve(group.size() + arriving[id]);
      it = memory_.emplace(id, std::move(group)).first;
    }
    it->second.push_back(surfels[i]);
  }
  size_ += count;
  memory_size_ += count;
  spillOverBudget();
}

void HostSurfelStore::spillOverBudget() {
  if (budget_ == 0) return;
  while (memoryBytes() > budget_ && !memory_.empty()) {
    auto it = memory_.begin();  // the oldest scan's group
    if (!file_) {
      spill_dir_ = spillDirectory();
      file_.reset(openSpillFile(spill_dir_));
    }
    const std::vector<Surfel>& g = it->second;
    Extent e;
    e.count = g.size();
    e.pieces = allocate(static_cast<std::int64_t>(g.size() * sizeof(Surfel)));
    const auto* bytes = reinterpret_cast<const unsigned char*>(g.data());
    for (const Piece& p : e.pieces) {
      if (std::fseek(file_.get(), static_cast<long>(p.offset), SEEK_SET) != 0 ||
          std::fwrite(bytes, 1, static_cast<std::size_t>(p.bytes), file_.get()) !=
              static_cast<std::size_t>(p.bytes)) {
        throw Error("cannot write the surfel map's spill file in '" + spill_dir_ + "' (" + systemError() +
                    "): is the temporary directory full? (set TMPDIR, or raise map.host_memory_mib)");
      }
      bytes += p.bytes;
    }
    spilled_[it->first] = std::move(e);
    memory_size_ -= g.size();
    memory_.erase(it);
    spilled_peak_ = std::max(spilled_peak_, spilledBytes());
  }
}

std::vector<HostSurfelStore::Piece> HostSurfelStore::allocate(std::int64_t bytes) {
  std::vector<Piece> out;
  if (bytes == 0) return out;
  // The smallest free range that holds the whole group: one piece, the least left over.
  auto best = free_.end();
  for (auto f = free_.begin(); f != free_.end(); ++f) {
    if (f->second >= bytes && (best == free_.end() || f->second < best->second)) best = f;
  }
  if (best != free_.end()) {
    const std::int64_t offset = best->first, left = best->second - bytes;
    free_.erase(best);
    if (left > 0) free_.emplace(offset + bytes, left);
    out.push_back({offset, bytes});
    return out;
  }
  // None holds it: every free range, largest first (the fewest pieces), the last one perhaps in
  // part, then the end of the file for the rest. The file grows only with the free list empty.
  std::vector<std::pair<std::int64_t, std::int64_t>> ranges(free_.begin(), free_.end());
  std::stable_sort(ranges.begin(), ranges.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  std::int64_t need = bytes;
  for (const auto& [offset, size] : ranges) {
    if (need == 0) break;
    const std::int64_t take = std::min(size, need);
    free_.erase(offset);
    if (take < size) free_.emplace(offset + take, size - take);
    out.push_back({offset, take});
    need -= take;
  }
  if (need > 0) {
    if (!out.empty() && out.back().offset + out.back().bytes == file_end_) {
      out.back().bytes += need;  // the range that ended the file goes on into the new end
    } else {
      out.push_back({file_end_, need});
    }
    file_end_ += need;
  }
  return out;
}

void HostSurfelStore::release(const Extent& e) {
  for (const Piece& p : e.pieces) {
    std::int64_t offset = p.offset, bytes = p.bytes;
    if (bytes == 0) continue;
    auto next = free_.lower_bound(offset);
    if (next != free_.end() && offset + bytes == next->first) {  // merge with the range after
      bytes += next->second;
      next = free_.erase(next);
    }
    if (next != free_.begin()) {  // and with the one before
      const auto prev = std::prev(next);
      if (prev->first + prev->second == offset) {
        offset = prev->first;
        bytes += prev->second;
        free_.erase(prev);
      }
    }
    free_.emplace(offset, bytes);
  }
}

std::vector<HostSurfelStore::Surfel> HostSurfelStore::unspill(std::map<std::uint32_t, Extent>::iterator s) {
  std::vector<Surfel> out = readBack(s->second);
  release(s->second);
  spilled_.erase(s);
  return out;
}

std::size_t HostSurfelStore::spillFileFreeBytes() const {
  std::size_t bytes = 0;
  for (const auto& [offset, n] : free_) bytes += static_cast<std::size_t>(n);
  return bytes;
}

std::vector<HostSurfelStore::Surfel> HostSurfelStore::readBack(const Extent& e) const {
  std::vector<Surfel> out(e.count);
  auto* bytes = reinterpret_cast<unsigned char*>(out.data());
  if (std::fflush(file_.get()) != 0) {
    throw Error("cannot read back the surfel map's spill file in '" + spill_dir_ + "' (" + systemError() +
                "): was the temporary directory full?");
  }
  for (const Piece& p : e.pieces) {
    if (std::fseek(file_.get(), static_cast<long>(p.offset), SEEK_SET) != 0 ||
        std::fread(bytes, 1, static_cast<std::size_t>(p.bytes), file_.get()) !=
            static_cast<std::size_t>(p.bytes)) {
      throw Error("cannot read back the surfel map's spill file in '" + spill_dir_ + "' (" + systemError() +
                  "): was the temporary directory full?");
    }
    bytes += p.bytes;
  }
  return out;
}

std::size_t HostSurfelStore::reservedBytes() const {
  std::size_t bytes = 0;
  // Per group: its payload, the vector object itself (sizeof on purpose) and the map node.
  for (const auto& [id, g] : memory_) {
    bytes +=
        g.capacity() * sizeof(Surfel) + sizeof(g) + 4 * sizeof(void*);  // NOLINT(bugprone-sizeof-container)
  }
  for (const auto& [id, e] : spilled_)
    bytes += sizeof(Extent) + e.pieces.capacity() * sizeof(Piece) + 4 * sizeof(void*);
  return bytes + free_.size() * (2 * sizeof(std::int64_t) + 4 * sizeof(void*));
}

std::vector<std::uint32_t> HostSurfelStore::poseIds() const {
  std::vector<std::uint32_t> ids;
  ids.reserve(memory_.size() + spilled_.size());
  auto m = memory_.begin();
  auto s = spilled_.begin();
  while (m != memory_.end() || s != spilled_.end()) {  // merge: both maps are sorted, disjoint
    if (s == spilled_.end() || (m != memory_.end() && m->first < s->first)) {
      ids.push_back((m++)->first);
    } else {
      ids.push_back((s++)->first);
    }
  }
  return ids;
}

std::size_t HostSurfelStore::groupSize(std::uint32_t pose_id) const {
  if (auto m = memory_.find(pose_id); m != memory_.end()) return m->second.size();
  if (auto s = spilled_.find(pose_id); s != spilled_.end()) return s->second.count;
  return 0;
}

std::vector<HostSurfelStore::Surfel> HostSurfelStore::group(std::uint32_t pose_id) const {
  if (auto m = memory_.find(pose_id); m != memory_.end()) return m->second;
  if (auto s = spilled_.find(pose_id); s != spilled_.end()) return readBack(s->second);
  return {};
}

std::vector<HostSurfelStore::Surfel> HostSurfelStore::take(std::uint32_t pose_id) {
  if (auto m = memory_.find(pose_id); m != memory_.end()) {
    std::vector<Surfel> out = std::move(m->second);
    memory_.erase(m);
    size_ -= out.size();
    memory_size_ -= out.size();
    return out;
  }
  if (auto s = spilled_.find(pose_id); s != spilled_.end()) {
    std::vector<Surfel> out = unspill(s);
    size_ -= out.size();
    return out;
  }
  return {};
}

void HostSurfelStore::put(std::uint32_t pose_id, std::vector<Surfel> surfels) {
  take(pose_id);  // drops any group there (take keeps the sizes right)
  if (surfels.empty()) return;
  size_ += surfels.size();
  memory_size_ += surfels.size();
  memory_[pose_id] = std::move(surfels);
  spillOverBudget();
}

void HostSurfelStore::forEach(
    const std::function<void(std::uint32_t, const Surfel*, std::size_t)>& visit) const {
  for (const std::uint32_t id : poseIds()) {
    if (auto m = memory_.find(id); m != memory_.end()) {
      visit(id, m->second.data(), m->second.size());
    } else {
      const std::vector<Surfel> g = readBack(spilled_.at(id));
      visit(id, g.data(), g.size());
    }
  }
}

std::vector<HostSurfelStore::Surfel> HostSurfelStore::all() const {
  std::vector<Surfel> out;
  out.reserve(size_);
  forEach([&](std::uint32_t, const Surfel* s, std::size_t n) { out.insert(out.end(), s, s + n); });
  return out;
}

std::vector<std::uint32_t> farPoseFlags(const std::vector<Eigen::Isometry3d>& poses,
                                        const Eigen::Vector3d& sensor_position, double threshold_m) {
  std::vector<std::uint32_t> far(poses.size());
  const double t2 = threshold_m * threshold_m;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    far[i] = (poses[i].translation() - sensor_position).squaredNorm() > t2 ? 1u : 0u;
  }
  return far;
}

}  // namespace suma::mapping

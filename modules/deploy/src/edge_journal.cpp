#include "suma/deploy/edge_journal.hpp"

#include <cerrno>
#include <cstring>

#include <sys/stat.h>
#include <unistd.h>

#include <fcntl.h>

#include "suma/core/crc32.hpp"
#include "suma/core/errors.hpp"

namespace suma::deploy {

namespace {

constexpr char kMagic[8] = {'S', 'U', 'M', 'A', 'J', 'N', 'L', '1'};

std::string sysError(const std::string& what, const std::string& path) {
  return "journal " + path + ": " + what + ": " + std::strerror(errno);
}

void putU32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

std::uint32_t getU32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) |
         (std::uint32_t{p[3]} << 24);
}

void writeAll(int fd, const std::uint8_t* data, std::size_t n, const std::string& path) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw Error(sysError("write failed", path));
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
}

// Reads bytes [0, size) of the file.
std::vector<std::uint8_t> readFile(int fd, std::size_t size, const std::string& path) {
  std::vector<std::uint8_t> data(size);
  std::size_t got = 0;
  while (got < data.size()) {
    const ssize_t r = ::pread(fd, data.data() + got, data.size() - got, static_cast<off_t>(got));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) throw Error(sysError("cannot read", path));
    got += static_cast<std::size_t>(r);
  }
  return data;
}

// Calls on_record for every intact record after the magic; returns the intact end.
std::size_t parseRecords(
    const std::vector<std::uint8_t>& data,
    const std::function<void(std::uint8_t type, const std::vector<std::uint8_t>& payload)>& on_record) {
  std::size_t end = sizeof(kMagic);
  while (end < data.size()) {
    const std::size_t left = data.size() - end;
    if (left < 9) break;  // length, type and crc do not fit
    const std::uint32_t len = getU32(&data[end]);
    if (len > EdgeJournal::kMaxPayload || left < 9 + std::size_t{len}) break;
    const std::uint32_t crc = getU32(&data[end + 5 + len]);
    if (crc32(&data[end], 5 + std::size_t{len}) != crc) break;
    const std::vector<std::uint8_t> payload(data.begin() + static_cast<std::ptrdiff_t>(end + 5),
                                            data.begin() + static_cast<std::ptrdiff_t>(end + 5 + len));
    on_record(data[end + 4], payload);
    end += 9 + len;
  }
  return end;
}

}  // namespace

EdgeJournal::EdgeJournal(
    const std::string& path,
    const std::function<void(std::uint8_t type, const std::vector<std::uint8_t>& payload)>& on_record)
    : path_(path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(sysError("cannot open", path));
  try {
    struct stat st {};
    if (::fstat(fd_, &st) != 0) throw Error(sysError("cannot stat", path));
    const std::vector<std::uint8_t> data = readFile(fd_, static_cast<std::size_t>(st.st_size), path);
    std::size_t end = 0;  // the intact end
    if (data.size() >= sizeof(kMagic)) {
      if (std::memcmp(data.data(), kMagic, sizeof(kMagic)) != 0) {
        throw InputError(path, InputError::kNoFrame,
                         "not a suma journal (no SUMAJNL1 magic); refusing to touch it");
      }
      end = parseRecords(data, [&](std::uint8_t type, const std::vector<std::uint8_t>& payload) {
        on_record(type, payload);
        ++replay_.records;
      });
      if (end < data.size()) {
        replay_.torn = 1;
        replay_.torn_bytes = data.size() - end;
        if (::ftruncate(fd_, static_cast<off_t>(end)) != 0) throw Error(sysError("cannot truncate", path));
        if (::fdatasync(fd_) != 0) throw Error(sysError("fdatasync failed", path));
      }
    } else {
      // New, or torn within the magic itself: start over.
      if (!data.empty()) {
        replay_.torn = 1;
        replay_.torn_bytes = data.size();
      }
      if (::ftruncate(fd_, 0) != 0) throw Error(sysError("cannot truncate", path));
      if (::pwrite(fd_, kMagic, sizeof(kMagic), 0) != static_cast<ssize_t>(sizeof(kMagic))) {
        throw Error(sysError("cannot write the header", path));
      }
      if (::fdatasync(fd_) != 0) throw Error(sysError("fdatasync failed", path));
      end = sizeof(kMagic);
    }
    size_ = end;
    if (::lseek(fd_, static_cast<off_t>(end), SEEK_SET) < 0) throw Error(sysError("cannot seek", path));
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

EdgeJournal::~EdgeJournal() {
  if (dirty_) ::fdatasync(fd_);
  ::close(fd_);
}

void EdgeJournal::append(std::uint8_t type, const std::uint8_t* payload, std::size_t size) {
  if (size > kMaxPayload) throw Error("journal " + path_ + ": record of " + std::to_string(size) + " bytes");
  std::vector<std::uint8_t> rec(9 + size);
  putU32(rec.data(), static_cast<std::uint32_t>(size));
  rec[4] = type;
  if (size > 0) std::memcpy(&rec[5], payload, size);
  putU32(&rec[5 + size], crc32(rec.data(), 5 + size));
  writeAll(fd_, rec.data(), rec.size(), path_);
  size_ += rec.size();
  dirty_ = true;
}

void EdgeJournal::sync() {
  if (!dirty_) return;
  if (::fdatasync(fd_) != 0) throw Error(sysError("fdatasync failed", path_));
  dirty_ = false;
}

void EdgeJournal::truncateTo(std::uint64_t size) {
  if (size > size_ || size < sizeof(kMagic)) throw Error("journal " + path_ + ": cannot truncate forwards");
  if (::ftruncate(fd_, static_cast<off_t>(size)) != 0) throw Error(sysError("cannot truncate", path_));
  if (::lseek(fd_, static_cast<off_t>(size), SEEK_SET) < 0) throw Error(sysError("cannot seek", path_));
  size_ = size;
  dirty_ = true;
}

void EdgeJournal::forEachRecord(
    const std::function<void(std::uint8_t type, const std::vector<std::uint8_t>& payload)>& on_record) const {
  const std::vector<std::uint8_t> data = readFile(fd_, static_cast<std::size_t>(size_), path_);
  parseRecords(data, on_record);
}

}  // namespace suma::deploy

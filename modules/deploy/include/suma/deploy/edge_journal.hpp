#pragma once
// An append-only journal of records on disk, each made durable (fdatasync) before the caller
// acknowledges what it holds. Layout: an 8-byte magic "SUMAJNL1", then records
//   u32 length (little-endian) | u8 type | payload[length] | u32 crc32(length, type, payload)
// Opening replays every intact record; the first record that is cut short or fails its CRC (a
// crash in the middle of a write) ends the journal: it and everything after it are dropped
// (counted) and the file is truncated there, so that appends continue from an intact end.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace suma::deploy {

struct JournalReplay {
  std::size_t records = 0;       ///< intact records replayed
  std::size_t torn = 0;          ///< records dropped at the end (0 or 1: the first bad one ends it)
  std::uint64_t torn_bytes = 0;  ///< bytes truncated away
};

class EdgeJournal {
 public:
  static constexpr std::uint32_t kMaxPayload = 1u << 20;

  /// Opens or creates `path` and calls on_record(type, payload) for every intact record in order.
  /// Throws suma::InputError when the file exists but is not a journal (wrong magic), suma::Error
  /// when it cannot be opened, read or truncated.
  EdgeJournal(
      const std::string& path,
      const std::function<void(std::uint8_t type, const std::vector<std::uint8_t>& payload)>& on_record);
  ~EdgeJournal();
  EdgeJournal(const EdgeJournal&) = delete;
  EdgeJournal& operator=(const EdgeJournal&) = delete;

  /// Writes one record (not yet durable). Throws suma::Error on a failed write.
  void append(std::uint8_t type, const std::uint8_t* payload, std::size_t size);
  /// Makes every appended record durable (fdatasync). Throws suma::Error when it fails.
  void sync();
  /// Cuts the file back to `size` bytes (a sizeBytes() from before a failed append or sync), so that
  /// nothing unacknowledged stays in it. Throws suma::Error when it fails.
  void truncateTo(std::uint64_t size);

  /// Reads the journal back from the file and calls on_record(type, payload) for every record in
  /// order (what a replay would see now). Throws suma::Error when the file cannot be read.
  void forEachRecord(const std::function<void(std::uint8_t type, const std::vector<std::uint8_t>& payload)>&
                         on_record) const;

  const JournalReplay& replay() const { return replay_; }
  const std::string& path() const { return path_; }
  std::uint64_t sizeBytes() const { return size_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
  bool dirty_ = false;
  JournalReplay replay_;
};

}  // namespace suma::deploy

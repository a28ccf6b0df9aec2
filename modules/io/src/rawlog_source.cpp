// MRPT rawlog input: observation-only and sensory-frame rawlogs, gzip or plain. Opening reads the
// file once to index the LiDAR observations and GNSS fixes; read(i) then deserializes forward from
// an open stream (reopened for an earlier i), so no more than one object is in memory.
// Decisions (intensity scaling, rotating-scan geometry, gzip checks): docs/io-rawlog.md.
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <new>
#include <optional>
#include <sstream>

#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/io/lazy_load_path.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CObservationGPS.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationRotatingScan.h>
#include <mrpt/obs/CObservationVelodyneScan.h>
#include <mrpt/obs/CRawlog.h>
#include <mrpt/serialization/CArchive.h>

#include "sources.hpp"
#include "suma/core/crc32.hpp"
#include "suma/core/errors.hpp"
#include "suma/io/rawlog_writer.hpp"

// MRPT 2.5's aligned allocator (mrpt::aligned_allocator_cpp11: the buffers of CMatrixDynamic,
// CVectorDynamic and the point maps) returns the null pointer of a failed aligned_alloc, and the
// containers then write through it. A rawlog's objects state their sizes before their data, so a
// corrupt 1 KB rawlog that states a 2^40-byte matrix crashed suma (SIGSEGV in memset) instead of
// being refused (the rawlog fuzzer's finding; docs/reliability.md, decision 89). This definition
// takes the place of libmrpt-core's (the same mangled name: the executable's wins at dynamic
// linking, for every MRPT library; MRPT calls it through the PLT, aligned_calloc included) and does
// what libmrpt-core 2.5.8's does (aligned_alloc with the size rounded up to the alignment;
// mrpt::aligned_free is free()), except that it throws std::bad_alloc where that returned null:
// the deserialisation then fails as any other, and the reader names the file and the object.
namespace mrpt {
void* aligned_malloc(size_t size, size_t alignment) {
  if (alignment != 0 && size % alignment != 0) size = (size / alignment + 1) * alignment;
  void* p = std::aligned_alloc(alignment, size);
  if (p == nullptr && size != 0) throw std::bad_alloc();
  return p;
}
}  // namespace mrpt

namespace suma::io {

namespace {

using mrpt::obs::CObservation;
using mrpt::serialization::CSerializable;
constexpr std::int64_t kNoFrame = InputError::kNoFrame;

/// The root cause of an MRPT exception (its innermost "Message:" line, no backtrace), with the class
/// being parsed where MRPT names one; else the first line of what().
std::string mrptMessage(const std::exception& e) {
  std::istringstream in(e.what());
  std::string line, cause, object;
  while (std::getline(in, line)) {
    const auto at = line.find("Message:");
    if (at == std::string::npos) continue;
    const auto text = line.find_first_not_of(' ', at + 8);
    if (text != std::string::npos) cause = line.substr(text);
    const auto typed = line.find("typed object '");
    if (typed != std::string::npos && object.empty()) {
      object = line.substr(typed + 14, line.find('\'', typed + 14) - typed - 14);
    }
  }
  if (cause.empty()) {
    const std::string what = e.what();
    return what.substr(0, what.find('\n'));
  }
  return object.empty() ? cause : object + ": " + cause;
}

/// A CFileGZInputStream that counts the decompressed bytes, keeps their CRC-32 and turns gzread's
/// error return (-1, which MRPT passes on as SIZE_MAX) into a flag. Bytes handed back with unread()
/// are served again before the file's (the reader's look-ahead past a CActionCollection); `bytes`
/// and `crc` count the file's bytes once each, position() is where the next Read() starts.
class CountingInput {
 public:
  std::size_t Read(void* buf, std::size_t n) {
    auto* out = static_cast<std::uint8_t*>(buf);
    const std::size_t back = std::min(n, pushback_.size() - pushback_at_);
    if (back > 0) {  // (memcpy from an empty vector's null data() is undefined, even of 0 bytes)
      std::memcpy(out, pushback_.data() + pushback_at_, back);
      pushback_at_ += back;
      if (pushback_at_ == pushback_.size()) {
        pushback_.clear();
        pushback_at_ = 0;
      }
    }
    if (back == n) return n;
    const std::size_t got = file.Read(out + back, n - back);
    if (got > n - back) {
      gz_error = true;
      return back;
    }
    bytes += got;
    crc = suma::crc32(out + back, got, crc);
    return back + got;
  }
  std::size_t Write(const void*, std::size_t) { return 0; }
  std::string getStreamDescription() const { return file.getStreamDescription(); }
  /// Hands `n` bytes back: the next Read() returns them first.
  void unread(const std::uint8_t* p, std::size_t n) {
    pushback_.erase(pushback_.begin(), pushback_.begin() + static_cast<std::ptrdiff_t>(pushback_at_));
    pushback_at_ = 0;
    pushback_.insert(pushback_.begin(), p, p + n);
  }
  std::uint64_t position() const { return bytes - (pushback_.size() - pushback_at_); }

  mrpt::io::CFileGZInputStream file;
  std::uint64_t bytes = 0;
  std::uint32_t crc = 0;
  bool gz_error = false;

 private:
  std::vector<std::uint8_t> pushback_;
  std::size_t pushback_at_ = 0;
};

/// Whether a class may stand right after an object in a rawlog: a sensory frame, an action
/// collection or an observation (never one of the poses, PDFs, images or maps that objects nest).
bool startsAnObject(const std::string& name) {
  const mrpt::rtti::TRuntimeClassId* id = mrpt::rtti::findRegisteredClass(name);
  if (id == nullptr) return false;
  return id == CLASS_ID(mrpt::obs::CSensoryFrame) || id == CLASS_ID(mrpt::obs::CActionCollection) ||
         id->derivedFrom(CLASS_ID(CObservation));
}

/// The classes suma reads: the LiDAR observations and the GNSS one. Every other object is passed
/// over without MRPT's reader (RawlogArchive).
bool readBySuma(const mrpt::rtti::TRuntimeClassId* id) {
  return id == CLASS_ID(mrpt::obs::CObservationPointCloud) ||
         id == CLASS_ID(mrpt::obs::CObservationVelodyneScan) ||
         id == CLASS_ID(mrpt::obs::CObservationRotatingScan) || id == CLASS_ID(mrpt::obs::CObservationGPS);
}

/// MRPT's archive over the counted input, reading a top-level object as `ReadObject()` does for the
/// classes suma uses, and nothing more: MRPT 2.5.8's own readers crash or run out of memory on
/// corrupt data of classes suma never looks at (the rawlog fuzzer's findings, each input kept under
/// tests/fuzz/regressions/fuzz_rawlog/; decisions 103 and 105):
/// - Any object but a LiDAR or GNSS observation (a CActionCollection, a 2D scan, an image, beacon
///   ranges, ...) is passed over, not parsed. Its readers dereference null when a nested object
///   reads back as the wrong class (a collection's actions, CActionRobotMovement2D's pose PDF), or
///   grow a container to a stated count (CObservationBeaconRanges: 2 GB of deque from a 4 KB file),
///   and MRPT's format has no object lengths, so nothing can be skipped by size either. The
///   object's bytes are read up to the first end-of-object flag (0x88; none in MRPT's pre-0.5.5
///   format) that is followed by the header of an object that may follow it (a CSensoryFrame, a
///   CActionCollection or an observation, by MRPT's class registry; inside a sensory frame also the
///   frame's own flag, then such a header or the end of the file); what follows the flag goes back
///   to the stream, and a default object of the class stands for it (its class is all the index
///   counts). An object that ends the file ends with its flag.
/// - A CSensoryFrame (versions 0-2, MRPT's layout: [uint32 ID if < 2] [timestamp if 0] uint32
///   count, then each observation as an object) is read here: MRPT's reader writes the version 0
///   timestamp through each observation pointer, null for a "nullptr" or non-observation object;
///   here such an object is refused with its index and class.
/// - A top-level "nullptr" object is refused: MRPT returns a null pointer for it, which the reader
///   would take for the end of the file (every object after it silently dropped).
class RawlogArchive : public mrpt::serialization::CArchiveStreamBase<CountingInput> {
 public:
  explicit RawlogArchive(CountingInput& in) : CArchiveStreamBase<CountingInput>(in), in_(in) {}

  CSerializable::Ptr readTopLevel() {
    std::string name;
    bool old_format = false;
    std::int8_t version = -1;
    internal_ReadObjectHeader(name, old_format, version);
    if (name == "nullptr") throw std::runtime_error("a null object (\"nullptr\") at the top level");
    const mrpt::rtti::TRuntimeClassId* id = registered(name);
    if (id == CLASS_ID(mrpt::obs::CSensoryFrame)) return readSensoryFrame(old_format, version);
    return readObject(id, name, old_format, version, false);
  }

 private:
  static constexpr std::uint8_t kEndFlag = 0x88;
  static constexpr std::size_t kMaxPassOverBytes = std::size_t{64} << 20;

  static const mrpt::rtti::TRuntimeClassId* registered(const std::string& name) {
    const mrpt::rtti::TRuntimeClassId* id = mrpt::rtti::findRegisteredClass(name);
    if (id == nullptr)
      throw std::runtime_error("stored object has class '" + name + "', which is not registered");
    return id;
  }

  /// The object whose header was just read: MRPT's reader for the classes suma uses, else passed over.
  CSerializable::Ptr readObject(const mrpt::rtti::TRuntimeClassId* id, const std::string& name,
                                bool old_format, std::int8_t version, bool in_frame) {
    CSerializable::Ptr obj = mrpt::ptr_cast<CSerializable>::from(id->createObject());
    if (!obj) throw std::runtime_error("stored object has class '" + name + "', which is not serializable");
    if (readBySuma(id)) {
      internal_ReadObject(obj.get(), name, old_format, version);  // reads the end flag too
    } else {
      passOver(name, old_format, in_frame);
    }
    return obj;
  }

  /// Where at `at` in buf an object header that may follow an object starts: 1 (it does), 0 (it
  /// does not), -1 (buf ends before the header could be judged).
  static int headerFollows(const std::vector<std::uint8_t>& buf, std::size_t at) {
    if (at >= buf.size()) return -1;
    const std::uint8_t first = buf[at];
    std::size_t len = first & 0x7F, name_at = at + 1;
    if ((first & 0x80) == 0) {  // MRPT's old format: a little-endian uint32 length
      if (at + 4 > buf.size()) return -1;
      if (buf[at + 1] != 0 || buf[at + 2] != 0 || buf[at + 3] != 0) return 0;
      name_at = at + 4;
    }
    if (len == 0 || len > 120) return 0;
    if (name_at + len > buf.size()) return -1;
    const std::string name(buf.begin() + static_cast<std::ptrdiff_t>(name_at),
                           buf.begin() + static_cast<std::ptrdiff_t>(name_at + len));
    return startsAnObject(name) ? 1 : 0;
  }

  /// Whether the object ends at `at` (its end flag there, new format; the next header there, old
  /// format): 1, 0, or -1 when buf ends before it can be judged. `eof`: nothing comes after buf.
  static int endsAt(const std::vector<std::uint8_t>& buf, std::size_t at, bool old_format, bool in_frame,
                    bool eof) {
    if (old_format) return at == 0 ? 0 : headerFollows(buf, at);
    if (buf[at] != kEndFlag) return 0;
    // A header at `from`, where the end of the file means none can come.
    const auto header = [&](std::size_t from) {
      if (from == buf.size()) return eof ? 1 : -1;  // the flag ends the file
      const int h = headerFollows(buf, from);
      return h == -1 && eof ? 0 : h;
    };
    const int next = header(at + 1);
    if (next != 0 || !in_frame || buf[at + 1] != kEndFlag) return next;
    return header(at + 2);  // in a sensory frame, its own flag may follow: then a header or the end
  }

  void passOver(const std::string& name, bool old_format, bool in_frame) {
    std::vector<std::uint8_t> buf;
    std::size_t at = 0;  // positions before it are no end
    bool eof = false;
    for (;;) {
      for (; at < buf.size(); ++at) {
        const int ends = endsAt(buf, at, old_format, in_frame, eof);
        if (ends == 1) {
          const std::size_t next = old_format ? at : at + 1;  // what follows the object goes back
          if (next < buf.size()) in_.unread(buf.data() + next, buf.size() - next);
          return;
        }
        if (ends == -1 && !eof) break;  // more bytes needed to judge
      }
      if (eof) {
        if (old_format && !buf.empty()) return;  // the file's last object
        throw mrpt::serialization::CExceptionEOF("a " + name + " without its end before the end of the file");
      }
      if (buf.size() > kMaxPassOverBytes)
        throw std::runtime_error("a " + name + " with no object after it in its first 64 MiB");
      std::uint8_t chunk[4096];
      const std::size_t got = in_.Read(chunk, sizeof chunk);
      if (got == 0) eof = true;
      buf.insert(buf.end(), chunk, chunk + got);
    }
  }

  CSerializable::Ptr readSensoryFrame(bool old_format, std::int8_t version) {
    if (version < 0 || version > 2) {
      throw std::runtime_error("a CSensoryFrame of version " + std::to_string(version) +
                               " (MRPT writes 0 to 2)");
    }
    if (version < 2) {
      std::uint32_t id = 0;
      *this >> id;
    }
    std::uint64_t stamp = 0;
    if (version == 0) *this >> stamp;
    std::uint32_t n = 0;
    *this >> n;
    auto sf = std::make_shared<mrpt::obs::CSensoryFrame>();
    for (std::uint32_t i = 0; i < n; ++i) {  // no resize to the stated count: a corrupt n reads to the end
      std::string name;
      bool old = false;
      std::int8_t v = -1;
      internal_ReadObjectHeader(name, old, v);
      const mrpt::rtti::TRuntimeClassId* id = name == "nullptr" ? nullptr : registered(name);
      if (id == nullptr || !id->derivedFrom(CLASS_ID(CObservation))) {
        throw std::runtime_error("observation " + std::to_string(i) + " of a CSensoryFrame is " +
                                 (id ? "a " + name : std::string("null")) + ", not an observation");
      }
      auto obs = std::dynamic_pointer_cast<CObservation>(readObject(id, name, old, v, true));
      if (version == 0) obs->timestamp = mrpt::Clock::time_point(mrpt::Clock::duration(stamp));
      sf->insert(obs);
    }
    if (!old_format) {
      std::uint8_t end = 0;
      if (ReadBuffer(&end, 1) != 1 || end != kEndFlag)
        throw std::runtime_error("a CSensoryFrame without its end-of-object flag");
    }
    return sf;
  }

  CountingInput& in_;
};

/// Reads the top-level objects of a rawlog one by one.
class RawlogReader {
 public:
  explicit RawlogReader(const std::string& path) : path_(path) {
    std::string err;
    bool opened = false;
    try {
      opened = in_.file.open(path, err);
    } catch (const std::exception& e) {
      err = mrptMessage(e);
    }
    if (!opened) {
      throw InputError(path, kNoFrame, "cannot open the rawlog: " + (err.empty() ? "no such file" : err));
    }
  }

  /// The next object, or nullptr at the end of the file. `frame` names the scan in errors.
  CSerializable::Ptr next(std::int64_t frame) {
    const std::uint64_t start = in_.position();
    try {
      CSerializable::Ptr obj = archive_.readTopLevel();
      ++objects_;
      return obj;
    } catch (const mrpt::serialization::CExceptionEOF&) {
      if (!in_.gz_error && in_.position() == start) return nullptr;  // clean end between objects
      fail(frame, "the file ends inside it");
    } catch (const std::bad_alloc&) {
      fail(frame, "it states a size larger than this machine can allocate (std::bad_alloc)");
    } catch (const std::exception& e) {
      fail(frame, mrptMessage(e));
    }
    return nullptr;
  }

  /// Index of the object next() reads next.
  std::uint64_t objectIndex() const { return objects_; }

  /// At the end of a gzip file: the decompressed data must match the gzip trailer (CRC-32, size).
  void verifyGzipTrailer() const {
    std::ifstream f(path_, std::ios::binary);
    unsigned char head[2] = {0, 0}, tail[8] = {};
    f.read(reinterpret_cast<char*>(head), 2);
    if (!f || head[0] != 0x1F || head[1] != 0x8B) return;  // plain rawlog: no checksum to check
    f.seekg(-8, std::ios::end);
    f.read(reinterpret_cast<char*>(tail), 8);
    const auto le32 = [](const unsigned char* p) {
      return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
             std::uint32_t{p[3]} << 24;
    };
    if (!f || le32(tail) != in_.crc || le32(tail + 4) != static_cast<std::uint32_t>(in_.bytes)) {
      throw InputError(path_, kNoFrame,
                       "gzip checksum or length mismatch after " + std::to_string(objects_) +
                           " objects. The file is truncated or corrupt: copy or download it again (several "
                           "gzip files joined into one are not read: decompress and compress it again)");
    }
  }

 private:
  [[noreturn]] void fail(std::int64_t frame, const std::string& why) const {
    throw InputError(path_, frame,
                     "cannot read rawlog object " + std::to_string(objects_) + " (decompressed byte " +
                         std::to_string(in_.position()) + "): " + (in_.gz_error ? "gzip data error" : why) +
                         ". The file is truncated or corrupt: copy or download it again");
  }

  std::string path_;
  CountingInput in_;
  RawlogArchive archive_{in_};
  std::uint64_t objects_ = 0;
};

/// Calls f(observation, index in its sensory frame) for the observations of one top-level object;
/// actions (CActionCollection) and other objects carry none.
template <class F>
void forEachObservation(const CSerializable::Ptr& obj, F&& f) {
  if (auto obs = std::dynamic_pointer_cast<CObservation>(obj)) {
    f(obs, 0);
  } else if (auto sf = std::dynamic_pointer_cast<mrpt::obs::CSensoryFrame>(obj)) {
    for (std::size_t k = 0; k < sf->size(); ++k) f(sf->getObservationByIndex(k), k);
  }
}

bool isLidar(const CObservation& o) {
  return dynamic_cast<const mrpt::obs::CObservationPointCloud*>(&o) ||
         dynamic_cast<const mrpt::obs::CObservationVelodyneScan*>(&o) ||
         dynamic_cast<const mrpt::obs::CObservationRotatingScan*>(&o);
}

/// The message of type M, or nullptr (CObservationGPS::getMsgByClassPtr() const does not compile in
/// MRPT 2.5.8, and getMsgByType() throws for a missing one).
template <class M>
const M* message(const mrpt::obs::CObservationGPS& o) {
  const auto type = static_cast<mrpt::obs::gnss::gnss_message_type_t>(M::msg_type);
  return o.hasMsgType(type) ? dynamic_cast<const M*>(o.getMsgByType(type)) : nullptr;
}

/// A bool of an MRPT message's fields, which MRPT reads from the rawlog as raw bytes: any byte value
/// may be there (255 in a corrupt file), and loading such a bool is undefined behaviour (UBSan, the
/// rawlog fuzzer). Its byte is read instead; non-zero is true.
bool rawFlag(const bool& flag) {
  unsigned char byte = 0;
  std::memcpy(&byte, &flag, 1);
  return byte != 0;
}

std::optional<GnssFix> gnssFix(const mrpt::obs::CObservationGPS& o) {
  namespace gnss = mrpt::obs::gnss;
  GnssFix fix;
  fix.timestamp_s = mrpt::Clock::toDouble(o.timestamp);
  const auto* bestpos = message<gnss::Message_NV_OEM6_BESTPOS>(o);
  if (const auto* gga = message<gnss::Message_NMEA_GGA>(o)) {
    fix.latitude_deg = gga->fields.latitude_degrees;
    fix.longitude_deg = gga->fields.longitude_degrees;
    fix.altitude_m = gga->fields.altitude_meters;
    fix.num_satellites = static_cast<int>(gga->fields.satellitesUsed);
    fix.fix_mode = gga->fields.fix_quality;
    fix.quality = gga->fields.fix_quality;
    if (rawFlag(gga->fields.thereis_HDOP)) fix.hdop = gga->fields.HDOP;
  } else if (bestpos) {
    fix.latitude_deg = bestpos->fields.lat;
    fix.longitude_deg = bestpos->fields.lon;
    fix.altitude_m = bestpos->fields.hgt;
    fix.num_satellites = bestpos->fields.num_sats_sol;
    fix.fix_mode = static_cast<int>(bestpos->fields.position_type);
  } else {
    return std::nullopt;
  }
  if (bestpos) {  // the one MRPT message with metric 1-sigma errors
    const double lat = bestpos->fields.lat_sigma, lon = bestpos->fields.lon_sigma;
    fix.horizontal_accuracy_m = std::sqrt(0.5 * (lat * lat + lon * lon));
    fix.vertical_accuracy_m = bestpos->fields.hgt_sigma;
  }
  return fix;
}

struct ScanRef {
  std::uint64_t object;  ///< top-level object index in the file
  std::uint32_t sub;     ///< observation index inside a sensory frame (0 otherwise)
  double timestamp_s;
};

struct RawlogIndex {
  std::map<std::string, std::vector<ScanRef>> lidar;  ///< by sensor label
  std::map<std::string, SensorHint> hints;            ///< by sensor label: from its first scan
  std::vector<RawlogGnssFix> gnss;
  std::map<std::string, std::size_t> others;  ///< class name -> count, for error messages
  std::uint64_t objects = 0;
};

std::string className(const CSerializable& obj) {
  const std::string name = obj.GetRuntimeClass()->className;
  return name.substr(name.rfind(':') == std::string::npos ? 0 : name.rfind(':') + 1);
}

/// The preset a sensor label names ("VLP16_front", "velodyne-vlp-16", "os1_128"), if one.
std::optional<SensorHint> hintFromLabel(const std::string& label) {
  std::string key;
  for (const char c : label) {
    if (std::isalnum(static_cast<unsigned char>(c))) key += static_cast<char>(std::tolower(c));
  }
  static const std::pair<const char*, const char*> kNames[] = {
      {"vlp16", "vlp16"},       {"puck", "vlp16"},     {"vlp32", "vlp32c"},
      {"hdl64", "kitti_hdl64"}, {"os1128", "os1_128"}, {"os164", "os1_64"}};
  for (const auto& [part, preset] : kNames) {
    if (key.find(part) != std::string::npos)
      return SensorHint{preset, "sensor label '" + label + "' names it"};
  }
  return std::nullopt;
}

/// What a LiDAR observation says about its sensor: a Velodyne packet's model byte (0x22 VLP-16,
/// 0x28 VLP-32C), a rotating scan's lidarModel, else its sensor label.
std::optional<SensorHint> sensorHintOf(const CObservation& o) {
  if (const auto* velo = dynamic_cast<const mrpt::obs::CObservationVelodyneScan*>(&o)) {
    if (!velo->scan_packets.empty()) {
      const unsigned model = velo->scan_packets.front().velodyne_model_ID;
      char byte[8];
      std::snprintf(byte, sizeof byte, "0x%02x", model);
      const std::string why = std::string("CObservationVelodyneScan model byte ") + byte;
      if (model == 0x22) return SensorHint{"vlp16", why + ": VLP-16"};
      if (model == 0x28) return SensorHint{"vlp32c", why + ": VLP-32C"};
    }
  }
  if (const auto* rot = dynamic_cast<const mrpt::obs::CObservationRotatingScan*>(&o)) {
    if (rot->lidarModel == "VLP-16" || rot->lidarModel == "VLP16")
      return SensorHint{"vlp16", "CObservationRotatingScan lidarModel '" + rot->lidarModel + "'"};
  }
  return hintFromLabel(o.sensorLabel);
}

RawlogIndex buildIndex(const std::string& path) {
  RawlogIndex index;
  RawlogReader reader(path);
  while (const CSerializable::Ptr obj = reader.next(kNoFrame)) {
    const std::uint64_t object = reader.objectIndex() - 1;
    if (!std::dynamic_pointer_cast<CObservation>(obj) &&
        !std::dynamic_pointer_cast<mrpt::obs::CSensoryFrame>(obj)) {
      ++index.others[className(*obj)];  // e.g. CActionCollection
    }
    forEachObservation(obj, [&](const CObservation::Ptr& o, std::size_t sub) {
      if (o && !isLidar(*o)) {
        ++index.others[className(*o)];
        const auto gps = std::dynamic_pointer_cast<mrpt::obs::CObservationGPS>(o);
        const auto fix = gps ? gnssFix(*gps) : std::nullopt;
        if (fix) index.gnss.push_back({gps->sensorLabel, *fix});
      } else if (o) {
        auto& scans = index.lidar[o->sensorLabel];
        if (scans.empty()) {
          if (auto hint = sensorHintOf(*o)) index.hints.emplace(o->sensorLabel, std::move(*hint));
        }
        if (o->timestamp == INVALID_TIMESTAMP) {
          throw InputError(path, static_cast<std::int64_t>(scans.size()),
                           "LiDAR observation '" + o->sensorLabel + "' has no timestamp");
        }
        scans.push_back({object, static_cast<std::uint32_t>(sub), mrpt::Clock::toDouble(o->timestamp)});
      }
    });
  }
  reader.verifyGzipTrailer();
  index.objects = reader.objectIndex();
  std::stable_sort(index.gnss.begin(), index.gnss.end(), [](const RawlogGnssFix& a, const RawlogGnssFix& b) {
    return a.fix.timestamp_s < b.fix.timestamp_s;
  });
  return index;
}

std::string listLabels(const RawlogIndex& index) {
  std::string out;
  for (const auto& [label, scans] : index.lidar) {
    out += (out.empty() ? "'" : ", '") + label + "' (" + std::to_string(scans.size()) + " scans)";
  }
  return out;
}

std::string chooseLabel(const RawlogIndex& index, const std::string& wanted, const std::string& path) {
  if (index.lidar.empty()) {
    std::string found;
    for (const auto& [name, n] : index.others) {
      found += (found.empty() ? "" : ", ") + name + " x" + std::to_string(n);
    }
    throw InputError(path, kNoFrame,
                     "no LiDAR observations (CObservationPointCloud, CObservationVelodyneScan, "
                     "CObservationRotatingScan) in its " +
                         std::to_string(index.objects) +
                         " objects; it holds: " + (found.empty() ? "nothing" : found));
  }
  if (!wanted.empty()) {
    if (index.lidar.count(wanted)) return wanted;
    throw InputError(
        path, kNoFrame,
        "no LiDAR with sensor label '" + wanted + "'; the LiDAR labels are: " + listLabels(index));
  }
  if (index.lidar.size() == 1) return index.lidar.begin()->first;
  throw InputError(
      path, kNoFrame,
      "several LiDARs: " + listLabels(index) + "; choose one by its sensor label (--sensor-label)");
}

// ---- observations -> scans ----

/// MRPT's own decoding (generatePointCloud(), default filters), with per-point times.
void fromVelodyne(mrpt::obs::CObservationVelodyneScan& o, Scan& scan) {
  mrpt::obs::CObservationVelodyneScan::TGeneratePointCloudParameters params;
  params.generatePerPointTimestamp = true;
  o.generatePointCloud(params);
  const auto& pc = o.point_cloud;
  scan.points.resize(pc.size());
  scan.time_offset_s.resize(pc.timestamp.size() == pc.size() ? pc.size() : 0);
  for (std::size_t i = 0; i < pc.size(); ++i) {
    scan.points[i] = {pc.x[i], pc.y[i], pc.z[i], static_cast<float>(pc.intensity[i]) / 255.0f};
  }
  for (std::size_t i = 0; i < scan.time_offset_s.size(); ++i) {
    scan.time_offset_s[i] = static_cast<float>(mrpt::Clock::toDouble(pc.timestamp[i]) - scan.timestamp_s);
  }
  o.point_cloud.clear_deep();
}

void fromPointCloud(const mrpt::obs::CObservationPointCloud& o, const std::string& path, Scan& scan) {
  if (o.isExternallyStored()) {
    const std::string previous = mrpt::io::getLazyLoadPathBase();
    mrpt::io::setLazyLoadPathBase(mrpt::obs::CRawlog::detectImagesDirectory(path));
    try {
      o.load();
    } catch (...) {
      mrpt::io::setLazyLoadPathBase(previous);
      throw;
    }
    mrpt::io::setLazyLoadPathBase(previous);
  }
  if (!o.pointcloud) return;
  const auto& xs = o.pointcloud->getPointsBufferRef_x();
  const auto& ys = o.pointcloud->getPointsBufferRef_y();
  const auto& zs = o.pointcloud->getPointsBufferRef_z();
  const auto* xyzi = dynamic_cast<const mrpt::maps::CPointsMapXYZI*>(o.pointcloud.get());
  scan.points.resize(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    scan.points[i] = {xs[i], ys[i], zs[i], xyzi ? xyzi->getPointIntensity_fast(i) : 0.0f};
  }
  if (o.isExternallyStored()) o.unload();
}

/// Beam elevation of VLP-16 laser id k (the row of MRPT's fromVelodyne() range images): -15, 1, -13,
/// 3, ... 15 deg, as in the VLP-16 manual and MRPT's default VLP-16 calibration.
double vlp16ElevationRad(int k) { return (k % 2 == 0 ? -15.0 + k : static_cast<double>(k)) * M_PI / 180.0; }

void fromRotatingScan(const mrpt::obs::CObservationRotatingScan& o, const std::string& path,
                      std::int64_t frame, Scan& scan) {
  const int rows = o.rangeImage.rows(), cols = o.rangeImage.cols();
  if (o.lidarModel != "VLP-16" || rows != 16) {
    throw InputError(path, frame,
                     "CObservationRotatingScan of lidarModel '" + o.lidarModel + "' with " +
                         std::to_string(rows) +
                         " rows: MRPT 2.5 stores no beam elevations and suma knows "
                         "them for VLP-16 (16 rows) only; store the scans as CObservationPointCloud or "
                         "CObservationVelodyneScan");
  }
  // One column per firing, evenly spaced over the sweep. MRPT 2.5's fromVelodyne() allocates `rows`
  // times as many columns as there are firings and fills only the first 1/rows of them.
  int firings = cols;
  if (cols % rows == 0 && (o.rangeImage.asEigen().rightCols(cols - cols / rows).array() == 0).all()) {
    firings = cols / rows;
  }
  const bool has_intensity = o.intensityImage.rows() == rows && o.intensityImage.cols() == cols;
  for (int c = 0; c < firings; ++c) {
    // Velodyne azimuths grow clockwise: yaw = -azimuth, as MRPT's own Velodyne decoding gives.
    const double yaw = -(o.startAzimuth + o.azimuthSpan * c / firings);
    for (int r = 0; r < rows; ++r) {
      const double range = o.rangeImage(r, c) * o.rangeResolution;
      if (o.rangeImage(r, c) == 0 || range < o.minRange || range > o.maxRange) continue;
      const double elev = vlp16ElevationRad(r);
      const float intensity = has_intensity ? o.intensityImage(r, c) / 255.0f : 0.0f;
      scan.points.push_back({static_cast<float>(range * std::cos(elev) * std::cos(yaw)),
                             static_cast<float>(range * std::cos(elev) * std::sin(yaw)),
                             static_cast<float>(range * std::sin(elev)), intensity});
      scan.time_offset_s.push_back(static_cast<float>(o.sweepDuration * c / firings));
    }
  }
}

void validate(const Scan& scan, const std::string& path, std::int64_t frame) {
  if (scan.points.empty()) throw InputError(path, frame, "the LiDAR observation has no points");
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const Point& p = scan.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(p.intensity)) {
      throw InputError(path, frame, "point " + std::to_string(i) + " has a NaN or infinite value");
    }
  }
}

Scan toScan(CObservation& obs, const std::string& path, std::int64_t frame) {
  Scan scan;
  scan.timestamp_s = mrpt::Clock::toDouble(obs.timestamp);
  try {
    if (auto* pc = dynamic_cast<mrpt::obs::CObservationPointCloud*>(&obs)) fromPointCloud(*pc, path, scan);
    if (auto* velo = dynamic_cast<mrpt::obs::CObservationVelodyneScan*>(&obs)) fromVelodyne(*velo, scan);
    if (auto* rot = dynamic_cast<mrpt::obs::CObservationRotatingScan*>(&obs)) {
      fromRotatingScan(*rot, path, frame, scan);
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, frame, "cannot decode " + className(obs) + ": " + mrptMessage(e));
  }
  validate(scan, path, frame);
  return scan;
}

// ---- the source ----

class RawlogSource final : public ScanSource {
 public:
  RawlogSource(std::string path, std::string label, std::vector<ScanRef> scans,
               const std::vector<RawlogGnssFix>& gnss, std::optional<SensorHint> hint)
      : path_(std::move(path)), label_(std::move(label)), scans_(std::move(scans)), hint_(std::move(hint)) {
    for (const auto& g : gnss) gnss_.push_back(g.fix);
  }

  std::size_t size() const override { return scans_.size(); }
  double timestamp(std::size_t i) const override { return scans_.at(i).timestamp_s; }
  std::string sensorLabel() const override { return label_; }
  std::vector<GnssFix> gnss() const override { return gnss_; }
  std::optional<SensorHint> sensorHint() const override { return hint_; }
  std::string describe() const override {
    return "MRPT rawlog " + path_ + ", LiDAR '" + label_ + "', " + std::to_string(scans_.size()) +
           " scans, " + std::to_string(gnss_.size()) + " GNSS fixes";
  }

  Scan read(std::size_t i) const override {
    if (i >= scans_.size()) {
      throw InputError(
          path_, static_cast<std::int64_t>(i),
          "no such scan: the rawlog has " + std::to_string(scans_.size()) + " scans of '" + label_ + "'");
    }
    const auto frame = static_cast<std::int64_t>(i);
    const ScanRef& ref = scans_[i];
    if (!cached_ || cached_object_ != ref.object) seekTo(ref.object, frame);
    CObservation::Ptr obs;
    forEachObservation(cached_, [&](const CObservation::Ptr& o, std::size_t sub) {
      if (sub == ref.sub) obs = o;
    });
    if (!obs || !isLidar(*obs) || obs->sensorLabel != label_) {
      throw InputError(path_, frame, "the rawlog changed since it was opened; open it again");
    }
    return toScan(*obs, path_, frame);
  }

 private:
  /// Leaves object `object` in cached_, reading forward (or from the start when it lies behind).
  void seekTo(std::uint64_t object, std::int64_t frame) const {
    cached_.reset();
    if (!reader_ || reader_->objectIndex() > object) reader_ = std::make_unique<RawlogReader>(path_);
    while (reader_->objectIndex() <= object) {
      cached_ = reader_->next(frame);
      if (!cached_) throw InputError(path_, frame, "the rawlog ends early: it changed since it was opened");
    }
    cached_object_ = object;
  }

  std::string path_, label_;
  std::vector<ScanRef> scans_;
  std::vector<GnssFix> gnss_;
  std::optional<SensorHint> hint_;
  mutable std::unique_ptr<RawlogReader> reader_;
  mutable CSerializable::Ptr cached_;
  mutable std::uint64_t cached_object_ = 0;
};

}  // namespace

std::vector<RawlogGnssFix> readRawlogGnss(const std::string& path) { return buildIndex(path).gnss; }

std::unique_ptr<ScanSource> detail::openRawlog(const std::string& path, const SourceOptions& options) {
  RawlogIndex index = buildIndex(path);
  std::string label = chooseLabel(index, options.sensor_label, path);
  std::optional<SensorHint> hint;
  if (auto h = index.hints.find(label); h != index.hints.end()) hint = h->second;
  return std::make_unique<RawlogSource>(path, label, std::move(index.lidar[label]), index.gnss,
                                        std::move(hint));
}

}  // namespace suma::io

// libFuzzer target over suma's MRPT rawlog reader (fuzz_rawlog_input.hpp says what counts as a bug).
// Seeds: SUMA_FUZZ_SEEDS=DIR SUMA_FUZZ_RAWLOGS=DIR fuzz_rawlog writes, for every *.rawlog in the
// second directory (mrpt-common's datasets), a plain rawlog of its first objects (up to 16 KiB, at
// least one object; files whose first object is larger than 128 KiB are skipped), and two small
// rawlogs of suma's own writer (CObservationPointCloud scans and CObservationGPS fixes, in both
// rawlog forms), and exits.
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <string>

#include <malloc.h>
#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/io/CFileOutputStream.h>
#include <mrpt/serialization/CArchive.h>

#include "fuzz_rawlog_input.hpp"
#include "suma/io/rawlog_writer.hpp"

// MRPT's deserialisers allocate the sizes a rawlog states (a string's length, a vector's count, a
// matrix's rows x cols, a sensory frame's number of observations) before they read the data, so a
// corrupt rawlog asks for gigabytes, in one allocation or in a million. Here the reader has the
// memory of a small machine: an operator new that would take the live heap it allocated above 1 GiB,
// or any one above 256 MiB, throws std::bad_alloc (below); an aligned_alloc above 256 MiB returns
// null (ASan's max_allocation_size_mb=256 with allocator_may_return_null=1, set by tools/fuzz.sh).
// A finding is suma not refusing the file then with a typed error (decision 89). ASan still checks
// the memory (malloc is its own); it no longer pairs new with delete.
namespace {
std::atomic<std::size_t> g_live{0};
constexpr std::size_t kOne = std::size_t{256} << 20, kLive = std::size_t{1} << 30;

void* counted(void* p) {
  if (p == nullptr) throw std::bad_alloc();
  g_live += malloc_usable_size(p);
  return p;
}
void release(void* p) {
  if (p == nullptr) return;
  g_live -= malloc_usable_size(p);
  std::free(p);
}
}  // namespace

void* operator new(std::size_t size) {
  if (size > kOne || g_live + size > kLive) throw std::bad_alloc();
  return counted(std::malloc(size == 0 ? 1 : size));
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return operator new(size);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t align) {
  const auto a = static_cast<std::size_t>(align);
  if (size > kOne || g_live + size > kLive) throw std::bad_alloc();
  return counted(std::aligned_alloc(a, (size + a - 1) / a * a + (size == 0 ? a : 0)));
}
void* operator new(std::size_t size, std::align_val_t align, const std::nothrow_t&) noexcept {
  try {
    return operator new(size, align);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { release(p); }
void operator delete(void* p, std::size_t) noexcept { release(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { release(p); }
void operator delete(void* p, std::align_val_t) noexcept { release(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { release(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { release(p); }

namespace {

/// Two scans of 64 points and two GNSS fixes, for suma's writer.
class TinySource final : public suma::io::ScanSource {
 public:
  std::size_t size() const override { return 2; }
  suma::Scan read(std::size_t i) const override {
    suma::Scan scan;
    scan.timestamp_s = timestamp(i);
    for (int k = 0; k < 64; ++k) scan.points.push_back({1.0f + k * 0.1f, 0.5f * k, -1.0f, k / 64.0f});
    return scan;
  }
  double timestamp(std::size_t i) const override { return 1.6e9 + 0.1 * static_cast<double>(i); }
  std::string sensorLabel() const override { return "VLP16_front"; }
  std::string describe() const override { return "two tiny scans"; }
  std::vector<suma::GnssFix> gnss() const override {
    suma::GnssFix a;
    a.timestamp_s = 1.6e9;
    a.latitude_deg = 49.0;
    a.longitude_deg = 8.4;
    a.altitude_m = 110.0;
    a.num_satellites = 9;
    a.quality = 4;
    a.hdop = 0.8;
    suma::GnssFix b = a;
    b.timestamp_s += 0.1;
    return {a, b};
  }
};

void writeSeeds(const std::string& from, const std::string& to) {
  namespace fs = std::filesystem;
  fs::create_directories(to);
  int written = 0;
  for (const auto& e : fs::directory_iterator(from)) {
    if (e.path().extension() != ".rawlog") continue;
    std::string name = e.path().stem().string();
    for (char& c : name)
      if (c == ' ') c = '_';
    const std::string out_path = to + "/" + name + ".rawlog";
    try {
      mrpt::io::CFileGZInputStream in(e.path().string());
      auto ar_in = mrpt::serialization::archiveFrom(in);
      {
        mrpt::io::CFileOutputStream out(out_path);
        auto ar_out = mrpt::serialization::archiveFrom(out);
        int objects = 0;
        while (objects == 0 || out.getPosition() < 16 * 1024) {
          mrpt::serialization::CSerializable::Ptr obj;
          try {
            obj = ar_in.ReadObject();
          } catch (const mrpt::serialization::CExceptionEOF&) {
            break;
          }
          ar_out << *obj;
          ++objects;
        }
      }
      if (fs::file_size(out_path) > 128 * 1024) {
        fs::remove(out_path);
        continue;
      }
      ++written;
    } catch (const std::exception& ex) {
      std::fprintf(stderr, "fuzz_rawlog: seed from %s skipped: %.200s\n", e.path().c_str(), ex.what());
      fs::remove(out_path);
    }
  }
  for (const bool frames : {false, true}) {
    suma::io::RawlogWriteOptions options;
    options.compression_level = 0;
    options.sensory_frames = frames;
    suma::io::writeRawlog(TinySource(), to + (frames ? "/suma_writer_frames.rawlog" : "/suma_writer.rawlog"),
                          options);
    ++written;
  }
  std::fprintf(stderr, "fuzz_rawlog: %d seeds written to %s\n", written, to.c_str());
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* seeds = std::getenv("SUMA_FUZZ_SEEDS");
  const char* rawlogs = std::getenv("SUMA_FUZZ_RAWLOGS");
  if (seeds && rawlogs) {
    writeSeeds(rawlogs, seeds);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return suma::fuzz::fuzzRawlogInput(data, size);
}

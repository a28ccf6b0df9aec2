// map.ply (suma's surfel PLY) -> map.las (LAS 1.4, point format 7, UTM), both streamed.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>

#include "suma/core/version.hpp"
#include "suma/geo/georef_io.hpp"
#include "surfel_ply.hpp"

namespace suma::geo {

namespace {

using detail::forEachChunk;
using detail::PlySurfel;

class Bytes {
 public:
  template <class T>
  Bytes& put(T v) {
    const auto* p = reinterpret_cast<const char*>(&v);  // little-endian host (x86-64, aarch64)
    data_.insert(data_.end(), p, p + sizeof(T));
    return *this;
  }
  Bytes& text(const std::string& s, std::size_t n) {  // fixed-width, NUL-padded
    for (std::size_t i = 0; i < n; ++i) data_.push_back(i < s.size() ? s[i] : '\0');
    return *this;
  }
  Bytes& zeros(std::size_t n) {
    data_.insert(data_.end(), n, '\0');
    return *this;
  }
  const std::vector<char>& data() const { return data_; }
  std::size_t size() const { return data_.size(); }

 private:
  std::vector<char> data_;
};

constexpr std::uint16_t kHeaderSize = 375;
constexpr std::uint16_t kPointFormat = 7;
constexpr std::uint16_t kCoreRecord = 36;  // format 7
constexpr const char* kExtraNames[] = {"radius", "stability", "normal_east", "normal_north", "normal_up"};
constexpr const char* kExtraDescriptions[] = {"surfel radius (m)", "surfel stability (log-odds)",
                                              "normal, east component", "normal, north component",
                                              "normal, up component"};
constexpr std::size_t kExtras = std::size(kExtraNames);
constexpr std::uint16_t kRecord = kCoreRecord + 4 * kExtras;
constexpr double kScale = 0.001;

Bytes vlrHeader(const char* user, std::uint16_t record, std::size_t length, const char* description) {
  Bytes b;
  b.put<std::uint16_t>(0).text(user, 16).put<std::uint16_t>(record).put<std::uint16_t>(
      static_cast<std::uint16_t>(length));
  b.text(description, 32);
  return b;
}

Bytes header(std::uint32_t offset_to_points, std::uint64_t count, const Eigen::Vector3d& offset,
             const Eigen::AlignedBox3d& box) {
  Bytes h;
  std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  h.text("LASF", 4).put<std::uint16_t>(0);
  h.put<std::uint16_t>(16);  // global encoding: bit 4, the CRS is WKT (required for formats 6-10)
  h.zeros(16);               // project GUID
  h.put<std::uint8_t>(1).put<std::uint8_t>(4);
  h.text("OTHER", 32).text("suma " + version(), 32);
  h.put<std::uint16_t>(static_cast<std::uint16_t>(tm.tm_yday + 1))
      .put<std::uint16_t>(static_cast<std::uint16_t>(tm.tm_year + 1900));
  h.put<std::uint16_t>(kHeaderSize).put<std::uint32_t>(offset_to_points).put<std::uint32_t>(2);
  h.put<std::uint8_t>(static_cast<std::uint8_t>(kPointFormat)).put<std::uint16_t>(kRecord);
  h.put<std::uint32_t>(0).zeros(20);  // legacy counts: zero for formats 6-10
  for (int k = 0; k < 3; ++k) h.put<double>(kScale);
  for (int k = 0; k < 3; ++k) h.put<double>(offset[k]);
  for (int k = 0; k < 3; ++k)
    h.put<double>(box.isEmpty() ? 0.0 : box.max()[k]).put<double>(box.isEmpty() ? 0.0 : box.min()[k]);
  h.put<std::uint64_t>(0).put<std::uint64_t>(0).put<std::uint32_t>(0);  // no waveforms, no EVLRs
  h.put<std::uint64_t>(count).put<std::uint64_t>(count);                // all first (single) returns
  h.zeros(std::size_t{14} * 8);
  return h;
}

std::array<std::uint16_t, 3> heightColour(double z, double z0, double z1) {
  const double s = z1 > z0 ? std::clamp((z - z0) / (z1 - z0), 0.0, 1.0) : 0.5;
  // blue -> cyan -> green -> yellow -> red
  const double r = std::clamp(2.0 * s - 1.0, 0.0, 1.0) * 2.0, g = 1.0 - std::abs(2.0 * s - 1.0),
               b = std::clamp(1.0 - 2.0 * s, 0.0, 1.0) * 2.0;
  auto c = [](double v) {
    return static_cast<std::uint16_t>(std::lround(std::clamp(v, 0.0, 1.0) * 65535.0));
  };
  return {c(r), c(std::min(1.0, g * 1.5)), c(b)};
}

}  // namespace

std::size_t writeLasFromPly(const std::string& ply_path, const std::string& las_path,
                            const Georeferencer& geo, const Trajectory& poses,
                            const std::vector<Eigen::Isometry3d>& corrections) {
  const Georeference& g = geo.georeference();
  // A surfel follows the correction of the scan that created it (map frame), as in the pipeline.
  auto correct = [&](const PlySurfel& s, Eigen::Vector3d& p, Eigen::Vector3d& n) {
    detail::correctedSurfel(s, corrections, p, n);
  };
  const std::string wkt = utmWkt(g.utm_zone, g.north);
  // Pass 1: height range for the colours (ENU up; within centimetres of the height over a map's extent).
  double zmin = INFINITY, zmax = -INFINITY;
  forEachChunk(ply_path, [&](const PlySurfel* s, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) {
      Eigen::Vector3d p, nrm;
      correct(s[k], p, nrm);
      const double z = geo.toEnu(p).z();
      zmin = std::min(zmin, z), zmax = std::max(zmax, z);
    }
  });
  // Most of a street map is ground: stretch the colours over the lower 20 m above the lowest point.
  const double z0 = zmin, z1 = std::min(zmax, zmin + 20.0);

  std::ofstream out(las_path, std::ios::binary);
  if (!out)
    throw InputError(las_path, InputError::kNoFrame, "cannot write (check the directory and permissions)");
  Bytes vlrs = vlrHeader("LASF_Projection", 2112, wkt.size() + 1, "OGC WKT coordinate system");
  vlrs.text(wkt, wkt.size() + 1);
  Bytes extra = vlrHeader("LASF_Spec", 4, 192 * kExtras, "extra bytes");
  for (std::size_t e = 0; e < kExtras; ++e) {
    extra.zeros(2).put<std::uint8_t>(9).put<std::uint8_t>(0).text(kExtraNames[e], 32).zeros(4);
    extra.zeros(8 + 16 + 8 + 16 + 8 + 16).put<double>(0.0).zeros(16).put<double>(0.0).zeros(16);
    extra.text(kExtraDescriptions[e], 32);
  }
  const auto offset_to_points = static_cast<std::uint32_t>(kHeaderSize + vlrs.size() + extra.size());
  const Eigen::Vector3d origin_utm = geo.toUtm(g.T_enu_map.inverse() * Eigen::Vector3d::Zero());
  const Eigen::Vector3d offset(std::floor(origin_utm.x() / 1000.0) * 1000.0,
                               std::floor(origin_utm.y() / 1000.0) * 1000.0, 0.0);
  out.write(header(offset_to_points, 0, offset, {}).data().data(), kHeaderSize);  // rewritten at the end
  out.write(vlrs.data().data(), static_cast<std::streamsize>(vlrs.size()));
  out.write(extra.data().data(), static_cast<std::streamsize>(extra.size()));

  Eigen::AlignedBox3d box;
  std::uint64_t count = 0;
  const Eigen::Matrix3d R = g.T_enu_map.linear();
  std::vector<char> buf;
  // Pass 2: every surfel through ENU and WGS84 into UTM (GeographicLib), quantised to millimetres.
  forEachChunk(ply_path, [&](const PlySurfel* s, std::size_t n) {
    buf.resize(n * kRecord);
    for (std::size_t k = 0; k < n; ++k) {
      Eigen::Vector3d p_map, n_map;
      correct(s[k], p_map, n_map);
      const Eigen::Vector3d u = geo.toUtm(p_map);
      std::int32_t q[3];
      Eigen::Vector3d snapped;
      for (int a = 0; a < 3; ++a) {
        q[a] = static_cast<std::int32_t>(std::llround((u[a] - offset[a]) / kScale));
        snapped[a] = q[a] * kScale + offset[a];
      }
      box.extend(snapped);
      const Eigen::Vector3f nrm = (R * n_map).cast<float>();
      const auto rgb = heightColour(geo.toEnu(p_map).z(), z0, z1);
      const double t = s[k].created < poses.size() ? poses[s[k].created].timestamp_s : 0.0;
      char* r = &buf[k * kRecord];
      std::memcpy(r, q, 12);
      const std::uint16_t intensity = 0;
      std::memcpy(r + 12, &intensity, 2);
      r[14] = 0x11;  // return 1 of 1
      r[15] = 0;     // classification flags, channel, scan direction, edge
      r[16] = 0;     // never classified
      r[17] = 0;     // user data
      const std::int16_t angle = 0;
      std::memcpy(r + 18, &angle, 2);
      const auto source = static_cast<std::uint16_t>(s[k].created & 0xFFFFu);
      std::memcpy(r + 20, &source, 2);
      std::memcpy(r + 22, &t, 8);
      std::memcpy(r + 30, rgb.data(), 6);
      const float extras[kExtras] = {s[k].radius, s[k].stability, nrm.x(), nrm.y(), nrm.z()};
      std::memcpy(r + kCoreRecord, extras, sizeof(extras));
    }
    out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
    count += n;
  });
  out.seekp(0);
  out.write(header(offset_to_points, count, offset, box).data().data(), kHeaderSize);
  out.flush();
  if (!out) throw InputError(las_path, InputError::kNoFrame, "write error");
  return static_cast<std::size_t>(count);
}

}  // namespace suma::geo

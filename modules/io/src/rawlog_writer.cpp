// MRPT rawlog output: CObservationPointCloud (CPointsMapXYZI) and CObservationGPS (GGA) objects in
// time order, observation-only (default) or sensory-frame form, gzip (default) or plain. docs/io-rawlog.md.
#include "suma/io/rawlog_writer.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/io/CFileOutputStream.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CObservationGPS.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/serialization/CArchive.h>

#include "suma/core/errors.hpp"

namespace suma::io {

namespace {

namespace fs = std::filesystem;

/// The first "Message:" line of an MRPT exception, else its first line.
std::string firstMessage(const std::exception& e) {
  const std::string what = e.what();
  const auto at = what.find("Message:");
  const std::string text = at == std::string::npos ? what : what.substr(what.find_first_not_of(' ', at + 8));
  return text.substr(0, text.find('\n'));
}

mrpt::obs::CObservationPointCloud::Ptr cloudObservation(const Scan& scan, const std::string& label) {
  auto map = std::make_shared<mrpt::maps::CPointsMapXYZI>();
  map->resize(scan.points.size());
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const Point& p = scan.points[i];
    map->setPointFast(i, p.x, p.y, p.z);
    map->setPointIntensity(i, p.intensity);
  }
  auto obs = std::make_shared<mrpt::obs::CObservationPointCloud>();
  obs->sensorLabel = label;
  obs->timestamp = mrpt::Clock::fromDouble(scan.timestamp_s);
  obs->pointcloud = map;  // sensorPose stays the identity: the points are in the sensor frame
  return obs;
}

/// GGA carries position, satellites and fix quality; it has no metric accuracy (HDOP is unitless),
/// so the accuracies of a fix are not written.
mrpt::obs::CObservationGPS::Ptr gpsObservation(const GnssFix& fix, const std::string& label) {
  mrpt::obs::gnss::Message_NMEA_GGA gga;
  gga.fields.latitude_degrees = fix.latitude_deg;
  gga.fields.longitude_degrees = fix.longitude_deg;
  gga.fields.altitude_meters = fix.altitude_m;
  gga.fields.satellitesUsed = static_cast<std::uint32_t>(std::max(fix.num_satellites, 0));
  // fix_mode is receiver-specific and stored as it is; unknown (-1) becomes 1, "GPS fix".
  const bool known_mode = fix.fix_mode >= 0 && fix.fix_mode <= 255;
  gga.fields.fix_quality = static_cast<std::uint8_t>(known_mode ? fix.fix_mode : 1);
  const double day_s = std::fmod(std::floor(fix.timestamp_s), 86400.0);
  gga.fields.UTCTime.hour = static_cast<std::uint8_t>(day_s / 3600.0);
  gga.fields.UTCTime.minute = static_cast<std::uint8_t>(std::fmod(day_s, 3600.0) / 60.0);
  gga.fields.UTCTime.sec = std::fmod(day_s, 60.0) + (fix.timestamp_s - std::floor(fix.timestamp_s));

  auto obs = std::make_shared<mrpt::obs::CObservationGPS>();
  obs->sensorLabel = label;
  obs->timestamp = mrpt::Clock::fromDouble(fix.timestamp_s);
  obs->originalReceivedTimestamp = obs->timestamp;
  obs->setMsg(gga);
  return obs;
}

/// Writes observations in the form the options ask for.
template <class Stream>
class ObservationWriter {
 public:
  ObservationWriter(Stream& out, bool sensory_frames) : archive_(out), sensory_frames_(sensory_frames) {}
  void write(const mrpt::obs::CObservation::Ptr& obs) {
    if (!sensory_frames_) {
      archive_ << *obs;
      return;
    }
    mrpt::obs::CSensoryFrame frame;
    frame.insert(obs);
    archive_ << mrpt::obs::CActionCollection() << frame;
  }

 private:
  mrpt::serialization::CArchiveStreamBase<Stream> archive_;
  bool sensory_frames_;
};

template <class Stream>
void writeObservations(const ScanSource& src, Stream& out, const RawlogWriteOptions& opts,
                       const RawlogProgressFn& progress) {
  std::vector<GnssFix> fixes = src.gnss();
  std::stable_sort(fixes.begin(), fixes.end(),
                   [](const GnssFix& a, const GnssFix& b) { return a.timestamp_s < b.timestamp_s; });
  const std::string label = opts.lidar_sensor_label.empty() ? src.sensorLabel() : opts.lidar_sensor_label;
  ObservationWriter<Stream> writer(out, opts.sensory_frames);
  std::size_t g = 0;
  for (std::size_t i = 0; i < src.size(); ++i) {
    const Scan scan = src.read(i);
    for (; g < fixes.size() && fixes[g].timestamp_s <= scan.timestamp_s; ++g) {
      writer.write(gpsObservation(fixes[g], opts.gnss_sensor_label));
    }
    writer.write(cloudObservation(scan, label));
    if (progress) progress(i + 1, src.size());
  }
  for (; g < fixes.size(); ++g) writer.write(gpsObservation(fixes[g], opts.gnss_sensor_label));
}

void writeAll(const ScanSource& src, const std::string& file, const RawlogWriteOptions& opts,
              const RawlogProgressFn& progress) {
  std::string err;
  if (opts.compression_level <= 0) {
    mrpt::io::CFileOutputStream out;
    if (!out.open(file)) throw Error(file + ": cannot create the output file");
    writeObservations(src, out, opts, progress);
    out.close();
    return;
  }
  mrpt::io::CFileGZOutputStream out;
  if (!out.open(file, std::min(opts.compression_level, 9), err)) {
    throw Error(file + ": cannot create the output file: " + err);
  }
  writeObservations(src, out, opts, progress);
  out.close();
}

}  // namespace

void writeRawlog(const ScanSource& src, const std::string& path, const RawlogWriteOptions& opts,
                 const RawlogProgressFn& progress) {
  const std::string partial = path + ".partial";
  std::error_code ec;
  try {
    writeAll(src, partial, opts, progress);
    fs::rename(partial, path);
  } catch (const suma::Error&) {
    fs::remove(partial, ec);
    throw;
  } catch (const std::exception& e) {
    fs::remove(partial, ec);
    throw Error(path + ": cannot write the rawlog: " + firstMessage(e));
  }
}

}  // namespace suma::io

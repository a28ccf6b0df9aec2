#pragma once
// An LCM log (lcm-logger's file) as an io::ScanSource, so that `suma driver LOG` replays a recorded
// deployment: every scan_t on the scan channel is one scan (in the log's order), every gnss_t on
// the GNSS channel one fix. Opening indexes the file once (the offset and the scan's utime of each
// event, from the message's header: no scan is decoded); read(i) seeks and decodes scan i.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "suma/io/scan_source.hpp"

namespace suma::deploy {

/// True when `path` is a file that starts like an LCM log (the event sync word 0xEDA1DA01).
bool isLcmLog(const std::string& path);

class LcmLogSource : public io::ScanSource {
 public:
  /// Throws InputError naming the file when it is no LCM log or holds no scan on `channel`.
  explicit LcmLogSource(const std::string& path, const std::string& channel = "SUMA_SCAN",
                        const std::string& gnss_channel = "SUMA_GNSS");
  ~LcmLogSource() override;

  std::size_t size() const override { return offsets_.size(); }
  /// Throws InputError(path, i, ...) for an event that is no valid scan_t.
  Scan read(std::size_t i) const override;
  double timestamp(std::size_t i) const override { return times_.at(i); }
  std::string sensorLabel() const override { return sensor_; }
  std::string describe() const override;
  std::vector<GnssFix> gnss() const override { return fixes_; }
  /// The calibration the fixes carried (the last one seen), nullopt where none did.
  std::optional<Eigen::Isometry3d> T_sensor_gnss() const override { return T_sensor_gnss_; }

 private:
  std::string path_, channel_, sensor_;
  std::vector<long> offsets_;
  std::vector<double> times_;
  std::vector<GnssFix> fixes_;
  std::optional<Eigen::Isometry3d> T_sensor_gnss_;
  std::size_t gnss_unusable_ = 0;  ///< gnss_t events that did not decode or failed ipc::fromMessage
};

/// The driver's sources: an LCM log as above, else io::openSource (KITTI, rawlogs).
std::unique_ptr<io::ScanSource> openDriverSource(const std::string& path, const io::SourceOptions& options);

}  // namespace suma::deploy

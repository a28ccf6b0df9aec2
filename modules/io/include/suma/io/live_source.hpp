#pragma once
// A source that delivers scans and GNSS fixes as they come (a sensor on the network or a serial
// port, or a capture file read like one), unlike io::ScanSource, which is indexed and sized. The
// live drivers (modules/hwdrivers: MRPT's CVelodyneScanner and CGPSInterface parser) implement it;
// deploy::DriverNode::runLive publishes what it delivers. No MRPT in this header.
#include <string>
#include <vector>

#include "suma/core/gnss.hpp"
#include "suma/core/scan.hpp"

namespace suma::io {

struct LiveEvent {
  enum class Kind { kScan, kFix, kRejectedFix };
  Kind kind = Kind::kScan;
  Scan scan;    ///< kScan
  GnssFix fix;  ///< kFix, kRejectedFix (as far as it was read)
  std::string
      reason;  ///< kRejectedFix: why it is not a usable fix (geo::rejectReason's words, or the parser's)
};

class LiveSource {
 public:
  virtual ~LiveSource() = default;
  /// Does a bounded amount of work (at most about 50 ms of waiting), appends what it produced to
  /// `out` and returns true; false once the source has ended (end of a file; a live sensor never
  /// ends). Throws InputError naming the device or file for what cannot go on (cannot open it, not
  /// a capture of this sensor).
  virtual bool poll(std::vector<LiveEvent>& out) = 0;
  /// One line: driver, device or file, model.
  virtual std::string describe() const = 0;
  /// Whether the driver may hold the source back (a file: yes; a sensor on the wire: no). Lossless
  /// publishing needs it.
  virtual bool canWait() const = 0;
};

}  // namespace suma::io

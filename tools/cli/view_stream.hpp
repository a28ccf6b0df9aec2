#pragma once
// suma run --view: the run's poses and map stream published over LCM (pose_t, map_points_t, the
// deployment's channels) and `suma-view live` started on the same URL as a child process. It only
// reads what the pipeline returns, after each scan: the poses cannot change (tested).
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <sys/types.h>

#include "suma/core/scan.hpp"
#include "suma/pipeline/suma_pipeline.hpp"

namespace lcm {
class LCM;
}

namespace suma::cli {

class ViewStream {
 public:
  /// Opens `lcm_url` (Error when it cannot) and starts the viewer on it (its output in
  /// out_dir/view_live.log); a viewer that cannot start is said on stderr, the run goes on.
  ViewStream(const std::string& lcm_url, const std::filesystem::path& out_dir);
  ~ViewStream();
  ViewStream(const ViewStream&) = delete;
  ViewStream& operator=(const ViewStream&) = delete;

  /// pose_t of every scan; map_points_t every 0.25 s of scan time: at most 3000 of the surfels
  /// the map gained since the previous one (SumaPipeline::takeNewSurfelCentres; decision 106) and
  /// 2000 of the scan's points at its pose.
  void publish(const Scan& scan, const pipeline::ScanResult& r, pipeline::SumaPipeline& suma);
  pid_t viewerPid() const { return pid_; }

 private:
  std::unique_ptr<lcm::LCM> lcm_;
  pid_t pid_ = -1;
  std::optional<double> last_map_s_;
};

}  // namespace suma::cli

#include "view_stream.hpp"

#include <iostream>
#include <vector>

#include <unistd.h>

#include <lcm/lcm-cpp.hpp>

#include "run_report.hpp"
#include "suma/core/errors.hpp"
#include "suma/deploy/odometry_node.hpp"
#include "suma/ipc/graph_codec.hpp"

namespace suma::cli {

ViewStream::ViewStream(const std::string& url, const std::filesystem::path& out_dir)
    : lcm_(std::make_unique<lcm::LCM>(url)) {
  if (!lcm_->good())
    throw Error("--view: cannot open LCM '" + url + "' (docs/deployment.md: the multicast route)");
  const std::string bin = viewerBinary().string();
  const std::string log = (out_dir / "view_live.log").string();
  pid_ = spawnLogged({bin, "live", "--lcm", url}, log);
  if (pid_ < 0) {
    std::cerr << "suma run --view: cannot start " << bin << " (the run goes on, publishing on " << url
              << ")\n";
  } else {
    std::cerr << "suma run --view: viewer pid " << pid_ << " on " << url << " (its output: " << log << ")\n";
  }
}

ViewStream::~ViewStream() = default;

void ViewStream::publish(const Scan& scan, const pipeline::ScanResult& r, pipeline::SumaPipeline& suma) {
  const auto utime = static_cast<std::int64_t>(r.timestamp_s * 1e6);
  pose_t p;
  p.utime = utime;
  p.scan_id = r.index;
  p.frame = "world";
  p.child_frame = "velodyne";
  double a[7];
  ipc::poseToArray(r.T_world_sensor, a);
  for (int i = 0; i < 3; ++i) p.position[i] = a[i];
  for (int i = 0; i < 4; ++i) p.orientation[i] = a[3 + i];
  p.status = deploy::poseStatusCode(r.status);
  lcm_->publish(ipc::kPoseChannel, &p);
  if (last_map_s_ && r.timestamp_s - *last_map_s_ < 0.25 && r.timestamp_s >= *last_map_s_) return;
  last_map_s_ = r.timestamp_s;
  const map_points_t m =
      ipc::mapPointsMessage(suma.takeNewSurfelCentres(), r.index, utime, 3000, &scan, r.T_world_sensor);
  lcm_->publish(ipc::kMapPointsChannel, &m);
}

}  // namespace suma::cli

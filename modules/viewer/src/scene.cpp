#include "scene.hpp"

#include <algorithm>
#include <cmath>

#include <mrpt/opengl/CPointCloudColoured.h>
#include <mrpt/opengl/CSetOfLines.h>

namespace suma::viewer::detail {

namespace {

float unit(std::uint8_t v) { return unitColour(v); }

/// Low and high quantiles of the map's heights, so that a few far points do not flatten the ramp.
std::pair<float, float> heightRange(const MapPoints& map) {
  if (map.xyz.empty()) return {0.0f, 1.0f};
  std::vector<float> z;
  z.reserve(map.xyz.size());
  for (const auto& p : map.xyz) z.push_back(p.z());
  const auto q = [&](double f) {
    auto it = z.begin() + static_cast<std::ptrdiff_t>(f * static_cast<double>(z.size() - 1));
    std::nth_element(z.begin(), it, z.end());
    return *it;
  };
  const float lo = q(0.02), hi = q(0.98);
  return {lo, hi > lo ? hi : lo + 1.0f};
}

mrpt::opengl::CSetOfLines::Ptr lines(const Rgb& c, float width) {
  auto l = mrpt::opengl::CSetOfLines::Create();
  l->setColor_u8(c[0], c[1], c[2]);
  l->setLineWidth(width);
  return l;
}

std::size_t scansShown(const RunData& run, const SceneOptions& o) {
  const std::size_t n = run.trajectory.size();
  return o.last_scan < 0 ? n : std::min(n, static_cast<std::size_t>(o.last_scan) + 1);
}

}  // namespace

mrpt::opengl::CRenderizable::Ptr mapCloud(const MapPoints& map, const SceneOptions& options) {
  auto cloud = mrpt::opengl::CPointCloudColoured::Create();
  cloud->setPointSize(options.map_point_size);
  cloud->reserve(map.xyz.size());
  const auto [lo, hi] = heightRange(map);
  std::uint32_t newest = 1;
  for (const std::uint32_t s : map.created_scan) newest = std::max(newest, s);
  for (std::size_t i = 0; i < map.xyz.size(); ++i) {
    const Eigen::Vector3f& p = map.xyz[i];
    float r = 0, g = 0, b = 0;
    if (options.colouring == MapColouring::Normal) {
      const Eigen::Vector3f n = map.normal[i].cwiseAbs();
      r = 0.15f + 0.7f * n.x();
      g = 0.15f + 0.7f * n.y();
      b = 0.15f + 0.7f * n.z();
    } else {
      const double t = options.colouring == MapColouring::Height
                           ? (p.z() - lo) / (hi - lo)
                           : static_cast<double>(map.created_scan[i]) / static_cast<double>(newest);
      const Rgb c = heightRamp(t);
      r = unit(c[0]);
      g = unit(c[1]);
      b = unit(c[2]);
    }
    cloud->push_back(p.x(), p.y(), p.z(), r, g, b);
  }
  return cloud;
}

mrpt::opengl::CSetOfObjects::Ptr overlays(const RunData& run, const SceneOptions& options) {
  auto set = mrpt::opengl::CSetOfObjects::Create();
  const std::size_t n = scansShown(run, options);
  // Ground truth goes in after the estimate: where two lines coincide, MRPT shows the one inserted first.
  if (options.show_loops) {
    auto ok = lines(kLoopConfirmedColour, 2.0f), bad = lines(kLoopRejectedColour, 1.0f);
    for (const LoopMark& m : run.loops) {
      if (m.scan >= n || m.candidate >= n) continue;
      const auto& a = run.trajectory[m.scan];
      const auto& b = run.trajectory[m.candidate];
      (m.confirmed ? ok : bad)->appendLine(a.x(), a.y(), a.z() + 0.5, b.x(), b.y(), b.z() + 0.5);
    }
    if (!bad->empty()) set->insert(bad);  // an empty object has no bounding box: MRPT refuses it
    if (!ok->empty()) set->insert(ok);
  }
  auto traj = lines(kTrajectoryColour, 3.0f);
  auto marks = mrpt::opengl::CPointCloudColoured::Create();
  marks->setPointSize(options.trajectory_point_size);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = run.trajectory[i];
    if (i > 0) {
      const auto& q = run.trajectory[i - 1];
      traj->appendLine(q.x(), q.y(), q.z(), p.x(), p.y(), p.z());
    }
    const Rgb c = statusColour(i < run.status.size() ? run.status[i] : ScanStatus::Tracking);
    marks->push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()),
                     unit(c[0]), unit(c[1]), unit(c[2]));
  }
  if (!traj->empty()) set->insert(traj);
  if (!marks->empty()) set->insert(marks);
  if (options.show_ground_truth && run.ground_truth.size() > 1) {
    auto gt = lines(kGroundTruthColour, 2.0f);
    const std::size_t m = std::min(n, run.ground_truth.size());
    for (std::size_t i = 1; i < m; ++i) {
      const auto& a = run.ground_truth[i - 1];
      const auto& b = run.ground_truth[i];
      // 0.2 m below: where estimate and ground truth agree, the estimate stays visible
      gt->appendLine(a.x(), a.y(), a.z() - 0.2, b.x(), b.y(), b.z() - 0.2);
    }
    if (!gt->empty()) set->insert(gt);
  }
  if (!run.current_scan.empty()) {  // live: the newest scan's points, over the map
    auto scan = mrpt::opengl::CPointCloudColoured::Create();
    scan->setPointSize(options.map_point_size + 2.0f);
    scan->reserve(run.current_scan.size());
    for (const Eigen::Vector3f& p : run.current_scan)
      scan->push_back(p.x(), p.y(), p.z(), unit(kCurrentScanColour[0]), unit(kCurrentScanColour[1]),
                      unit(kCurrentScanColour[2]));
    set->insert(scan);
  }
  if (options.last_scan >= 0 && n > 0) {  // the newest scan shown (replay, follow): a large white dot
    auto now = mrpt::opengl::CPointCloudColoured::Create();
    now->setPointSize(3.0f * options.trajectory_point_size);
    const auto& p = run.trajectory[n - 1];
    now->push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), 1, 1, 1);
    set->insert(now);
  }
  return set;
}

void applyCamera(mrpt::opengl::CCamera& c, const ViewCamera& v) {
  c.setProjectiveModel(true);
  c.setPointingAt(static_cast<float>(v.target.x()), static_cast<float>(v.target.y()),
                  static_cast<float>(v.target.z()));
  c.setZoomDistance(static_cast<float>(v.distance_m));
  c.setAzimuthDegrees(static_cast<float>(v.azimuth_deg));
  c.setElevationDegrees(static_cast<float>(v.elevation_deg));
  c.setProjectiveFOVdeg(static_cast<float>(v.fov_deg));
}

}  // namespace suma::viewer::detail

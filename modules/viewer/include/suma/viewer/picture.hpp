#pragma once
// The perspective picture of a run, rendered offscreen (MRPT CFBORender on EGL: no X server, no
// window), and the camera it used as JSON so that pixels relate to map coordinates.
#include <filesystem>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "suma/viewer/run_data.hpp"
#include "suma/viewer/scene_style.hpp"
#include "suma/viewer/view_camera.hpp"

namespace suma::viewer {

struct PictureOptions {
  int width = 1280, height = 720;
  SceneOptions scene;
  std::optional<ViewCamera> camera;  ///< default: fitCamera over the trajectory
};

struct Picture {
  ViewCamera camera;
  int width = 0, height = 0;
  std::string map_file = "map.ply";                  ///< the run's map drawn (RunData::map_file)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< map.las: UTM less this (RunData::origin)
};

/// Renders `run` to the PNG `png`; throws suma::Error when EGL or the file fails.
Picture renderPicture(const RunData& run, const PictureOptions& options, const std::filesystem::path& png);

/// {"width", "height", "target", "distance_m", "azimuth_deg", "elevation_deg", "fov_deg", "eye",
/// "map_file", "origin"}: the camera in the picture's frame (map.ply: the map frame; map.las: UTM
/// less origin).
void writeCameraJson(const std::filesystem::path& path, const Picture& picture);

}  // namespace suma::viewer

#pragma once
// The MRPT scene objects of a run (internal: only the viewer's .cpp files include MRPT).
#include <mrpt/opengl/CCamera.h>
#include <mrpt/opengl/CSetOfObjects.h>

#include "suma/viewer/run_data.hpp"
#include "suma/viewer/scene_style.hpp"
#include "suma/viewer/view_camera.hpp"

namespace suma::viewer::detail {

/// The map cloud in `options.colouring`.
mrpt::opengl::CRenderizable::Ptr mapCloud(const MapPoints& map, const SceneOptions& options);
/// Trajectory, ground truth, loop edges and status marks (up to options.last_scan).
mrpt::opengl::CSetOfObjects::Ptr overlays(const RunData& run, const SceneOptions& options);
/// Sets an MRPT camera to `camera` (orbit: pointing-at, distance, azimuth, elevation, FOV).
void applyCamera(mrpt::opengl::CCamera& mrpt_camera, const ViewCamera& camera);

}  // namespace suma::viewer::detail

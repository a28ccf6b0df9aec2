#include "suma/viewer/picture.hpp"

#include <fstream>

#include <mrpt/img/CImage.h>
#include <mrpt/opengl/CFBORender.h>
#include <mrpt/opengl/COpenGLScene.h>

#include "scene.hpp"
#include "suma/core/errors.hpp"
#include "suma/core/json.hpp"

namespace suma::viewer {

Picture renderPicture(const RunData& run, const PictureOptions& options, const std::filesystem::path& png) {
  Picture pic;
  pic.width = options.width;
  pic.height = options.height;
  pic.map_file = run.map_file;
  pic.origin = run.origin;
  pic.camera = options.camera
                   ? *options.camera
                   : fitCamera(run.trajectory, static_cast<double>(options.width) / options.height);
  auto scene = mrpt::opengl::COpenGLScene::Create();
  auto vp = scene->getViewport("main");
  vp->setCustomBackgroundColor(
      {unitColour(kBackground[0]), unitColour(kBackground[1]), unitColour(kBackground[2]), 1.0f});
  vp->setViewportClipDistances(0.5f, static_cast<float>(20.0 * pic.camera.distance_m + 1000.0));
  vp->insert(detail::mapCloud(run.map, options.scene));
  vp->insert(detail::overlays(run, options.scene));
  mrpt::img::CImage image;
  try {
    mrpt::opengl::CFBORender render(static_cast<unsigned>(options.width),
                                    static_cast<unsigned>(options.height));
    detail::applyCamera(render.getCamera(*scene), pic.camera);
    render.render_RGB(*scene, image);
  } catch (const std::exception& e) {
    throw Error(std::string("offscreen rendering (EGL) failed: ") + e.what());
  }
  if (!image.saveToFile(png.string())) throw Error("cannot write '" + png.string() + "'");
  return pic;
}

void writeCameraJson(const std::filesystem::path& path, const Picture& p) {
  const ViewCamera& c = p.camera;
  const Eigen::Vector3d e = c.eye();
  auto vec = [](const Eigen::Vector3d& v) {
    return "[" + jsonNumber(v.x(), 9) + ", " + jsonNumber(v.y(), 9) + ", " + jsonNumber(v.z(), 9) + "]";
  };
  std::ofstream out(path);
  out << "{\n  \"width\": " << p.width << ",\n  \"height\": " << p.height
      << ",\n  \"target\": " << vec(c.target) << ",\n  \"distance_m\": " << jsonNumber(c.distance_m, 9)
      << ",\n  \"azimuth_deg\": " << jsonNumber(c.azimuth_deg, 9)
      << ",\n  \"elevation_deg\": " << jsonNumber(c.elevation_deg, 9)
      << ",\n  \"fov_deg\": " << jsonNumber(c.fov_deg, 9) << ",\n  \"eye\": " << vec(e)
      << ",\n  \"map_file\": " << jsonString(p.map_file) << ",\n  \"origin\": " << vec(p.origin)
      << ",\n  \"up\": [0, 0, 1],\n  \"convention\": \"gluLookAt(eye, target, up) then "
         "gluPerspective(fov_deg "
         "vertical, width / height); pixel row 0 at the top\"\n}\n";
  if (!out) throw Error("cannot write '" + path.string() + "'");
}

}  // namespace suma::viewer

#include "suma/viewer/window.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

#include <mrpt/gui/CDisplayWindow3D.h>
#include <mrpt/opengl/CGridPlaneXY.h>
#include <mrpt/opengl/CPointCloudColoured.h>

#include "scene.hpp"
#include "suma/core/errors.hpp"

namespace suma::viewer {

namespace {

/// A point cloud that counts the times MRPT renders it: the frame counter of the window.
class CountingCloud : public mrpt::opengl::CPointCloudColoured {
 public:
  explicit CountingCloud(std::atomic<std::size_t>& frames) : frames_(frames) {}
  void render(const RenderContext& rc) const override {
    frames_.fetch_add(1);
    mrpt::opengl::CPointCloudColoured::render(rc);
  }

 private:
  std::atomic<std::size_t>& frames_;
};

struct ViewState {
  SceneOptions scene;
  bool follow = false;
  bool paused = false;
  bool help = true;
  double replay_pos = 0.0;  ///< scans shown while replaying
};

std::string overlayText(const RunData& run, const ViewState& s, std::size_t shown) {
  std::size_t ok = 0, bad = 0;
  for (const auto& l : run.loops) (l.confirmed ? ok : bad) += (l.scan < shown);
  std::size_t lost = 0;
  for (std::size_t i = 0; i < std::min(shown, run.status.size()); ++i)
    lost += run.status[i] == ScanStatus::Lost;
  std::ostringstream o;
  o << "scan " << (shown ? shown - 1 : 0) << "/" << run.trajectory.size() << "  loops " << ok << " (" << bad
    << " rejected)  lost " << lost << "  map " << run.map.xyz.size() << " of " << run.map.total
    << " surfels  colour: " << toString(s.scene.colouring) << "  camera: " << (s.follow ? "follow" : "orbit");
  return o.str();
}

}  // namespace

const char* keyHelp() {
  return "c  map colour: height / normal / age\n"
         "f  camera: follow the vehicle / orbit freely (mouse: drag, wheel)\n"
         "g  ground truth on / off\n"
         "l  loop edges on / off\n"
         "r  replay the drive from its first scan\n"
         "space  pause / resume the replay\n"
         "+ -  map point size\n"
         "h  this help on / off\n"
         "q  quit (also Esc, closing the window, SIGTERM)\n";
}

WindowResult runWindow(RunData run, const WindowOptions& o, const std::atomic<bool>& stop,
                       void (*log)(const std::string&)) {
  std::atomic<std::size_t> frames{0};
  WindowResult result;
  ViewState s;
  s.follow = o.live != nullptr;
  s.replay_pos = o.replay ? 1.0 : static_cast<double>(run.trajectory.size());
  std::string live_line;
  std::size_t live_map_messages = 0;
  auto live_map_at = std::chrono::steady_clock::now() - std::chrono::seconds(10);
  mrpt::gui::CDisplayWindow3D win("suma-view: " + run.dir.string(), static_cast<unsigned>(o.width),
                                  static_cast<unsigned>(o.height));
  const ViewCamera cam = fitCamera(run.trajectory, static_cast<double>(o.width) / o.height);
  win.setCameraPointingToPoint(static_cast<float>(cam.target.x()), static_cast<float>(cam.target.y()),
                               static_cast<float>(cam.target.z()));
  win.setCameraZoom(static_cast<float>(cam.distance_m));
  win.setCameraAzimuthDeg(static_cast<float>(cam.azimuth_deg));
  win.setCameraElevationDeg(static_cast<float>(cam.elevation_deg));
  win.setFOV(static_cast<float>(cam.fov_deg));

  auto counter = std::make_shared<CountingCloud>(frames);  // one invisible point, rendered each frame
  counter->push_back(static_cast<float>(cam.target.x()), static_cast<float>(cam.target.y()),
                     static_cast<float>(cam.target.z()), 1, 1, 1, 0);
  mrpt::opengl::CRenderizable::Ptr map;
  mrpt::opengl::CSetOfObjects::Ptr over;
  auto rebuild = [&](bool map_too) {
    s.scene.last_scan = static_cast<long>(std::max(1.0, s.replay_pos)) - 1;
    auto& scene = win.get3DSceneAndLock();
    auto vp = scene->getViewport("main");
    vp->setCustomBackgroundColor({0.16f, 0.16f, 0.19f, 1.0f});
    if ((map_too || !map) && !run.map.xyz.empty()) {  // (an empty cloud has no bounding box)
      if (map) vp->removeObject(map);
      map = detail::mapCloud(run.map, s.scene);
      vp->insert(map);
    }
    if (over) vp->removeObject(over);
    over = detail::overlays(run, s.scene);
    vp->insert(over);
    if (!vp->getByName("counter")) {
      counter->setName("counter");
      vp->insert(counter);
    }
    const std::size_t shown = static_cast<std::size_t>(s.scene.last_scan) + 1;
    mrpt::opengl::TFontParams fp;
    fp.vfont_scale = 11;
    fp.color = {0.95f, 0.95f, 0.95f, 1.0f};
    win.addTextMessage(8, -16, overlayText(run, s, shown) + live_line, 0, fp);
    std::istringstream keys(keyHelp());
    std::string line;
    std::size_t id = 1;
    fp.vfont_scale = 9;
    while (std::getline(keys, line)) {
      win.addTextMessage(8, -30 - 12.0 * static_cast<double>(id), s.help ? line : std::string(), id, fp);
      ++id;
    }
    win.unlockAccess3DScene();
    if (s.follow && shown > 0 && shown <= run.trajectory.size()) {
      const auto& p = run.trajectory[shown - 1];
      win.setCameraPointingToPoint(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                   static_cast<float>(p.z()));
      win.setCameraZoom(40.0f);
    }
  };
  auto handle = [&](int key) -> bool {               // false: quit
    if (key >= 'A' && key <= 'Z') key += 'a' - 'A';  // wx reports letters in upper case
    bool map_too = false;
    std::string what;
    switch (key) {
      case 'c':
        s.scene.colouring = next(s.scene.colouring);
        map_too = true;
        what = std::string("colour ") + toString(s.scene.colouring);
        break;
      case 'f':
        s.follow = !s.follow;
        what = s.follow ? "camera follow" : "camera orbit";
        break;
      case 'g':
        s.scene.show_ground_truth = !s.scene.show_ground_truth;
        what = "ground truth";
        break;
      case 'l':
        s.scene.show_loops = !s.scene.show_loops;
        what = "loops";
        break;
      case 'r':
        s.replay_pos = 1.0;
        s.paused = false;
        what = "replay";
        break;
      case ' ':
        s.paused = !s.paused;
        what = s.paused ? "paused" : "resumed";
        break;
      case '+':
        s.scene.map_point_size = std::min(8.0f, s.scene.map_point_size + 1);
        map_too = true;
        what = "point size +";
        break;
      case '-':
        s.scene.map_point_size = std::max(1.0f, s.scene.map_point_size - 1);
        map_too = true;
        what = "point size -";
        break;
      case 'h':
        s.help = !s.help;
        what = "help";
        break;
      case 'q':
      case 27:
        return false;
      default:
        return true;
    }
    ++result.keys;
    if (log) log("key " + std::string(1, static_cast<char>(key)) + ": " + what);
    rebuild(map_too);
    return true;
  };

  rebuild(true);
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  std::size_t tick = 0, next_key = 0;
  result.reason = "closed";
  while (true) {
    if (stop.load()) {
      result.reason = "signal";
      break;
    }
    if (!win.isOpen()) {
      result.reason = "closed";
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (o.close_after_s > 0 && std::chrono::duration<double>(now - t0).count() > o.close_after_s) {
      result.reason = "time";
      break;
    }
    bool go_on = true;
    if (win.keyHit()) go_on = handle(win.getPushedKey());
    if (go_on && next_key < o.keys.size() && frames.load() > 0 &&
        tick % static_cast<std::size_t>(std::max(1, o.key_interval_frames)) == 0)
      go_on = handle(o.keys[next_key++]);
    if (!go_on) {
      result.reason = "quit key";
      break;
    }
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    if (o.live) {
      bool got = false;
      for (int k = 0; k < 50 && o.live->poll(k ? 0 : 20); ++k) got = true;
      if (got) {
        const LiveState live = o.live->state();
        liveToRun(live, run);
        result.live_poses = live.poses;
        std::ostringstream line;
        line.precision(3);
        line << "\nlive: " << live.poses << " poses, " << live.hz << " Hz, revision " << live.revision << ", "
             << live.map_points.size() << " map points"
             << (live.bad_messages ? ", bad messages " + std::to_string(live.bad_messages) : std::string())
             << (o.live->ended() ? " (log ended)" : "") << "  " << live.odometry_status;
        live_line = line.str();
        s.replay_pos = static_cast<double>(run.trajectory.size());
        // the streamed map replaces the map drawn, at most once a second (rebuilding the cloud costs)
        const bool map_due = live.map_messages != live_map_messages &&
                             std::chrono::duration<double>(now - live_map_at).count() >= 1.0;
        if (map_due && !live.map_points.empty()) {
          live_map_messages = live.map_messages;
          live_map_at = now;
          run.map.xyz = live.map_points;
          run.map.normal.assign(live.map_points.size(), Eigen::Vector3f::UnitZ());
          run.map.created_scan = live.map_scans;
          run.map.total = live.map_points.size();
        }
        rebuild(map_due);
      }
    }
    if (!s.paused && s.replay_pos < static_cast<double>(run.trajectory.size())) {
      s.replay_pos = std::min(static_cast<double>(run.trajectory.size()), s.replay_pos + dt * o.replay_hz);
      rebuild(false);
    }
    win.forceRepaint();
    ++tick;
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  result.frames = frames.load();
  return result;
}

}  // namespace suma::viewer

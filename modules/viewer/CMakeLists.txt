# The viewer: the offscreen picture of a run (CFBORender, EGL) and the MRPT window (suma-view).
# The only module that links MRPT's OpenGL and GUI libraries; the `suma` binary never links it
# (docs/decisions.md 69).
find_package(MRPT 2.5 REQUIRED COMPONENTS opengl gui)
suma_add_module(viewer
  SOURCES src/run_data.cpp src/view_camera.cpp src/scene_style.cpp src/scene.cpp src/picture.cpp src/window.cpp src/live_feed.cpp
  PUBLIC_DEPS suma::core
  PRIVATE_DEPS suma::io suma::eval suma::ipc mrpt::opengl mrpt::gui)

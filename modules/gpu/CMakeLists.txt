find_package(Vulkan 1.2 REQUIRED)
suma_add_module(gpu
  SOURCES src/error.cpp src/context.cpp src/device_select.cpp src/buffer.cpp src/commands.cpp
          src/pipeline.cpp src/timer.cpp src/layouts.cpp
  PUBLIC_DEPS suma::core suma::shaders Vulkan::Vulkan)

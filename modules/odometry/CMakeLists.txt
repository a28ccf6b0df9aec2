suma_add_module(odometry
  SOURCES src/icp_pass.cpp src/gauss_newton.cpp src/icp_solver.cpp src/icp_cpu.cpp
  PUBLIC_DEPS suma::core suma::gpu)

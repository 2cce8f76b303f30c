add_executable(brickray main.cpp render_command.cpp)
target_link_libraries(brickray PRIVATE brickray::raycast brickray::residency brickray::bricking
  brickray::core CLI11::CLI11)
brickray_warnings(brickray)

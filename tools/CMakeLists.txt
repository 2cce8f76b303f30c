find_package(TBB REQUIRED)  # brick --threads (tbb::global_control)
add_executable(brickray main.cpp render_command.cpp render_inputs.cpp brick_command.cpp info_command.cpp
  verify_command.cpp view_command.cpp progress.cpp bench_command.cpp bench_regions.cpp bench_tf_edit.cpp bench_accuracy.cpp
  bench_first_light.cpp bench_skipping.cpp bench_residency.cpp)
target_link_libraries(brickray PRIVATE brickray::viewer brickray::distributed brickray::raycast brickray::residency brickray::bricking
  brickray::core CLI11::CLI11 TBB::tbb nlohmann_json::nlohmann_json)
brickray_warnings(brickray)
# The files that include CLI11 are compiled as one: its header costs about 16 s of compile time
# (static objects and inline code, which a precompiled header does not save) in each of them.
set_target_properties(brickray PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
set_source_files_properties(main.cpp render_command.cpp render_inputs.cpp brick_command.cpp
  info_command.cpp verify_command.cpp view_command.cpp bench_command.cpp
  PROPERTIES UNITY_GROUP cli)

find_package(TBB REQUIRED)  # brick --threads (tbb::global_control)
add_executable(brickray_tool main.cpp render_command.cpp render_inputs.cpp brick_command.cpp info_command.cpp
  verify_command.cpp view_command.cpp progress.cpp bench_command.cpp bench_regions.cpp bench_tf_edit.cpp bench_accuracy.cpp
  bench_first_light.cpp bench_skipping.cpp bench_residency.cpp)
target_link_libraries(brickray_tool PRIVATE brickray::viewer brickray::distributed brickray::raycast brickray::residency brickray::bricking
  brickray::core CLI11::CLI11 TBB::tbb nlohmann_json::nlohmann_json)
brickray_warnings(brickray_tool)
set_target_properties(brickray_tool PROPERTIES OUTPUT_NAME brickray-tool)
# The files that include CLI11 are compiled as one: its header costs about 16 s of compile time
# (static objects and inline code, which a precompiled header does not save) in each of them.
set_target_properties(brickray_tool PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
set_source_files_properties(main.cpp render_command.cpp render_inputs.cpp brick_command.cpp
  info_command.cpp verify_command.cpp view_command.cpp bench_command.cpp
  PROPERTIES UNITY_GROUP cli)

# `brickray` is a launcher that execs brickray-tool (same folder, same process id) with the
# huge-page tunable set for the commands that render, so that the tool starts once instead
# of restarting itself (launcher.cpp). Sanitized builds leave malloc alone.
add_executable(brickray launcher.cpp)
brickray_warnings(brickray)
add_dependencies(brickray brickray_tool)
if(BRICKRAY_SANITIZE OR BRICKRAY_TSAN OR BRICKRAY_FUZZ)
  target_compile_definitions(brickray PRIVATE BRICKRAY_LAUNCHER_HUGE_PAGES=0)
else()
  target_compile_definitions(brickray PRIVATE BRICKRAY_LAUNCHER_HUGE_PAGES=1)
endif()

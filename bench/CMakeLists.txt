add_executable(bench_first_light bench_first_light.cpp)
target_link_libraries(bench_first_light PRIVATE brickray::raycast)
brickray_warnings(bench_first_light)

add_executable(bench_skipping bench_skipping.cpp)
target_link_libraries(bench_skipping PRIVATE brickray::raycast)
brickray_warnings(bench_skipping)

add_executable(bench_residency bench_residency.cpp)
target_link_libraries(bench_residency PRIVATE brickray::raycast)
brickray_warnings(bench_residency)

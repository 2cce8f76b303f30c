# Small programs against the public library API.
add_executable(example_render_image render_image.cpp)
target_link_libraries(example_render_image PRIVATE brickray::raycast)
brickray_warnings(example_render_image)
if(BRICKRAY_TESTS)
  add_test(NAME example_render_image COMMAND example_render_image ${CMAKE_CURRENT_BINARY_DIR}/example.png)
endif()

add_executable(example_brick_volume brick_volume.cpp)
target_link_libraries(example_brick_volume PRIVATE brickray::bricking)
brickray_warnings(example_brick_volume)
add_executable(example_stream_volume stream_volume.cpp)
target_link_libraries(example_stream_volume PRIVATE brickray::raycast)
brickray_warnings(example_stream_volume)
if(BRICKRAY_TESTS)
  # Brick a generated volume, then stream that file under an 8 MiB budget.
  add_test(NAME example_brick_volume
           COMMAND example_brick_volume gen:vessels:96 ${CMAKE_CURRENT_BINARY_DIR}/example.brk)
  add_test(NAME example_stream_volume
           COMMAND example_stream_volume ${CMAKE_CURRENT_BINARY_DIR}/example.brk 8
                   ${CMAKE_CURRENT_BINARY_DIR}/example_stream.png)
  set_tests_properties(example_brick_volume PROPERTIES FIXTURES_SETUP example_brk)
  set_tests_properties(example_stream_volume PROPERTIES FIXTURES_REQUIRED example_brk)
endif()

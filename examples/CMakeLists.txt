# Small programs against the public library API.
add_executable(example_render_image render_image.cpp)
target_link_libraries(example_render_image PRIVATE brickray::raycast)
brickray_warnings(example_render_image)
if(BRICKRAY_TESTS)
  add_test(NAME example_render_image COMMAND example_render_image ${CMAKE_CURRENT_BINARY_DIR}/example.png)
endif()

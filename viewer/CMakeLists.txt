# The interactive viewer: the only library that knows GLFW and Dear ImGui (found in the top-level
# CMakeLists), linked into the brickray tool alone; every other stage stays window-free.
brickray_library(viewer
  SOURCES src/orbit_camera.cpp src/script.cpp src/view_volume.cpp src/streaming_view_volume.cpp src/window.cpp src/tf_editor.cpp
          src/panel.cpp src/viewer.cpp
  PUBLIC_DEPS brickray::raycast brickray::residency brickray::bricking brickray::core
  PRIVATE_DEPS PkgConfig::GLFW PkgConfig::IMGUI nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})

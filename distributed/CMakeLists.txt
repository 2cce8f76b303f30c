# Distributed rendering (issue 17): the k-d split, compositing and rendering a part are plain
# code that tests run in one process; the MPI driver (mpi_render.cpp) is built with BRICKRAY_MPI.
set(BRICKRAY_DISTRIBUTED_SOURCES src/kd_split.cpp src/composite.cpp src/part_render.cpp)
if(BRICKRAY_MPI)
  list(APPEND BRICKRAY_DISTRIBUTED_SOURCES src/mpi_render.cpp)
endif()
brickray_library(distributed
  SOURCES ${BRICKRAY_DISTRIBUTED_SOURCES}
  PUBLIC_DEPS brickray::raycast brickray::residency brickray::bricking brickray::core)
if(BRICKRAY_MPI)
  target_link_libraries(brickray_distributed PUBLIC MPI::MPI_CXX)
  target_compile_definitions(brickray_distributed PUBLIC BRICKRAY_HAVE_MPI=1)
endif()

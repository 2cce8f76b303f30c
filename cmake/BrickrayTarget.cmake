# brickray_warnings(target): the project's warning set, PRIVATE to each target.
function(brickray_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion)
  # GCC 12 reports false -Wrestrict positives inside std::string concatenation (GCC bug 105329).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  if(BRICKRAY_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# brickray_library(name SOURCES ...): one stage = one static library with public headers
# under <stage>/include/brickray/<stage>/ and private code under <stage>/src/.
function(brickray_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(brickray_${name} STATIC ${ARG_SOURCES})
  add_library(brickray::${name} ALIAS brickray_${name})
  target_include_directories(brickray_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(brickray_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  brickray_warnings(brickray_${name})
endfunction()

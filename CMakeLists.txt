cmake_minimum_required(VERSION 3.22)
project(garmentsketch VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(GARMENTSKETCH_TOP_LEVEL ON)
else()
  set(GARMENTSKETCH_TOP_LEVEL OFF)
endif()
option(GARMENTSKETCH_BUILD_TESTS "Build the Catch2 test suite" ${GARMENTSKETCH_TOP_LEVEL})
option(GARMENTSKETCH_BUILD_BENCH "Build garmentsketch-bench" ${GARMENTSKETCH_TOP_LEVEL})
option(GARMENTSKETCH_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" ON)
option(GARMENTSKETCH_NATIVE "Optimise for the build machine's CPU (-march=native)" OFF)
option(GARMENTSKETCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GARMENTSKETCH_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only; scripts/fuzz.sh)" OFF)

find_package(Threads REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(Vulkan REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

# Warnings and shared flags live on INTERFACE targets, not global flags.
add_library(garmentsketch_warnings INTERFACE)
target_compile_options(garmentsketch_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual -Wimplicit-fallthrough)
if(GARMENTSKETCH_WARNINGS_AS_ERRORS)
  target_compile_options(garmentsketch_warnings INTERFACE -Werror)
endif()

add_library(garmentsketch_flags INTERFACE)
target_compile_definitions(garmentsketch_flags INTERFACE GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
if(GARMENTSKETCH_NATIVE)
  target_compile_options(garmentsketch_flags INTERFACE -march=native)
endif()
if(GARMENTSKETCH_SANITIZE)
  target_compile_options(garmentsketch_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(garmentsketch_flags INTERFACE -fsanitize=address,undefined)
endif()

# The fuzz build instruments everything for libFuzzer's coverage and checks it with ASan and
# UBSan; the fuzz targets themselves link libFuzzer's main (tests/fuzz/CMakeLists.txt).
if(GARMENTSKETCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GARMENTSKETCH_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  target_compile_options(garmentsketch_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined
    -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g)
  target_link_options(garmentsketch_flags INTERFACE -fsanitize=address,undefined)
endif()

include(cmake/Shaders.cmake)

add_subdirectory(engine)
add_subdirectory(compute)
add_subdirectory(cli)
# The interactive viewer needs GLFW (Debian: libglfw3-dev); without it everything else builds,
# its session library (and that library's tests) included.
find_package(glfw3 3.3 CONFIG QUIET)
add_subdirectory(viewer)
if(NOT glfw3_FOUND)
  message(STATUS "GLFW not found: garmentsketch-viewer is not built")
endif()

if(GARMENTSKETCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GARMENTSKETCH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# garmentsketch-bench's smoke test (every case at a tiny size; it times nothing).
if(GARMENTSKETCH_BUILD_TESTS AND GARMENTSKETCH_BUILD_BENCH)
  add_test(NAME bench COMMAND bash ${PROJECT_SOURCE_DIR}/tests/bench_test.sh
    $<TARGET_FILE:garmentsketch-bench>)
  set_tests_properties(bench PROPERTIES ENVIRONMENT "VK_LOADER_DEBUG=none")
endif()
if(GARMENTSKETCH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

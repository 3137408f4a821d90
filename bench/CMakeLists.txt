# garmentsketch-bench: timings of every stage on the CPU and GPU paths, side by side.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(garmentsketch-bench ${bench_sources})
target_link_libraries(garmentsketch-bench PRIVATE garmentsketch_args garmentsketch_compute garmentsketch_engine
  garmentsketch_warnings nlohmann_json::nlohmann_json)
target_compile_definitions(garmentsketch-bench PRIVATE GS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The viewer case runs the viewer binary (built when GLFW is found).
if(TARGET garmentsketch-viewer)
  target_compile_definitions(garmentsketch-bench PRIVATE
    GS_VIEWER_EXE="$<TARGET_FILE:garmentsketch-viewer>")
  add_dependencies(garmentsketch-bench garmentsketch-viewer)
endif()

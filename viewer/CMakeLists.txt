# garmentsketch-viewer, the interactive viewer (docs/viewer.md). Added by the top-level
# CMakeLists only when GLFW is found. Its vertex and fragment shaders are embedded like the
# compute ones (cmake/Shaders.cmake).
file(GLOB viewer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB viewer_shaders CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.frag)
add_executable(garmentsketch-viewer ${viewer_sources})
target_include_directories(garmentsketch-viewer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders ${PROJECT_SOURCE_DIR}/compute/shaders)
target_link_libraries(garmentsketch-viewer PRIVATE garmentsketch_compute garmentsketch_engine
  garmentsketch_warnings glfw nlohmann_json::nlohmann_json)
gs_embed_shaders(garmentsketch-viewer ${viewer_shaders})
# meshoptimizer (Debian: libmeshoptimizer-dev) simplifies the body for drawing on software
# devices; without it the viewer draws the full body.
find_package(meshoptimizer CONFIG QUIET)
if(meshoptimizer_FOUND)
  target_link_libraries(garmentsketch-viewer PRIVATE meshoptimizer::meshoptimizer)
  target_compile_definitions(garmentsketch-viewer PRIVATE GS_HAVE_MESHOPTIMIZER=1)
else()
  message(STATUS "meshoptimizer not found: the viewer draws bodies unsimplified")
endif()

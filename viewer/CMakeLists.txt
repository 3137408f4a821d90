# The viewer's document and regeneration worker (session.h), a library of its own with no window
# system in it, so that tests drive it directly; and garmentsketch-viewer, the interactive viewer
# (docs/viewer.md), built only when GLFW is found. Its vertex and fragment shaders are embedded
# like the compute ones (cmake/Shaders.cmake).
add_library(garmentsketch_session STATIC ${CMAKE_CURRENT_SOURCE_DIR}/session.cpp)
target_include_directories(garmentsketch_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(garmentsketch_session PUBLIC garmentsketch_compute garmentsketch_engine
  PRIVATE garmentsketch_warnings)
# meshoptimizer (Debian: libmeshoptimizer-dev) simplifies the body for drawing on software
# devices; without it the viewer draws the full body.
find_package(meshoptimizer CONFIG QUIET)
if(meshoptimizer_FOUND)
  target_link_libraries(garmentsketch_session PRIVATE meshoptimizer::meshoptimizer)
  target_compile_definitions(garmentsketch_session PRIVATE GS_HAVE_MESHOPTIMIZER=1)
else()
  message(STATUS "meshoptimizer not found: the viewer draws bodies unsimplified")
endif()

if(NOT glfw3_FOUND)
  return()
endif()
# The panel (ui.cpp) is Dear ImGui with its Vulkan backend, both in Debian's libimgui-dev
# (libimgui.a, which needs libstb-dev's libstb).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(IMGUI QUIET IMPORTED_TARGET imgui)
endif()
if(NOT IMGUI_FOUND)
  message(STATUS "libimgui-dev not found: garmentsketch-viewer is not built")
  return()
endif()
file(GLOB viewer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM viewer_sources ${CMAKE_CURRENT_SOURCE_DIR}/session.cpp)
file(GLOB viewer_shaders CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.frag)
add_executable(garmentsketch-viewer ${viewer_sources})
target_include_directories(garmentsketch-viewer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders ${PROJECT_SOURCE_DIR}/compute/shaders)
target_link_libraries(garmentsketch-viewer PRIVATE garmentsketch_session garmentsketch_compute
  garmentsketch_engine garmentsketch_warnings glfw nlohmann_json::nlohmann_json PkgConfig::IMGUI)
gs_embed_shaders(garmentsketch-viewer ${viewer_shaders})

# The Vulkan runtime and the GPU version of every stage. Shaders in shaders/*.comp are compiled at
# build time and embedded (cmake/Shaders.cmake).
file(GLOB compute_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB shader_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.comp)
add_library(garmentsketch_compute STATIC ${compute_sources})
target_include_directories(garmentsketch_compute PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(garmentsketch_compute
  PUBLIC garmentsketch_engine Vulkan::Vulkan
  PRIVATE garmentsketch_warnings)
gs_embed_shaders(garmentsketch_compute ${shader_sources})

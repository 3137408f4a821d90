# The engine: plain C++20, never Vulkan. Sources are globbed so that each stage's files can be
# added without touching this list (CONFIGURE_DEPENDS re-globs on every build).
file(GLOB engine_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(garmentsketch_engine STATIC ${engine_sources})
target_include_directories(garmentsketch_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(garmentsketch_engine
  PUBLIC glm::glm Threads::Threads garmentsketch_flags
  PRIVATE garmentsketch_warnings TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)

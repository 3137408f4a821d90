# garmentsketch, the command line.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(garmentsketch ${cli_sources})
target_link_libraries(garmentsketch PRIVATE garmentsketch_compute garmentsketch_engine
  garmentsketch_warnings TinyGLTF::TinyGLTF)
target_compile_definitions(garmentsketch PRIVATE GS_VERSION="${PROJECT_VERSION}"
  GS_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples" GS_TINYGLTF_VERSION="${TinyGLTF_VERSION}")

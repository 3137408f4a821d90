# garmentsketch, the command line. Its option parser (args/args.h) is a library of its own, which
# garmentsketch-bench shares.
add_library(garmentsketch_args STATIC args/args.cpp)
target_include_directories(garmentsketch_args PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/args)
target_link_libraries(garmentsketch_args PRIVATE garmentsketch_warnings)

file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(garmentsketch ${cli_sources})
target_link_libraries(garmentsketch PRIVATE garmentsketch_args garmentsketch_compute
  garmentsketch_engine garmentsketch_warnings TinyGLTF::TinyGLTF)
target_compile_definitions(garmentsketch PRIVATE GS_VERSION="${PROJECT_VERSION}"
  GS_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples" GS_TINYGLTF_VERSION="${TinyGLTF_VERSION}")

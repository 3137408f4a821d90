# libFuzzer targets, built only with -DGARMENTSKETCH_FUZZ=ON and clang (scripts/fuzz.sh does
# both). Each fuzz_<name>.cpp becomes one executable; its seed corpus is tests/fuzz/corpus/<name>.
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${fuzz_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE garmentsketch_engine garmentsketch_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()

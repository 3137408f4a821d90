# One executable per tests/test_*.cpp, all sharing one compiled Catch2 main. A test file whose
# name ends in _gpu runs on Vulkan (lavapipe here) with the validation layer on.
find_package(Catch2 REQUIRED)
add_library(garmentsketch_catch_main STATIC catch_main.cpp)
target_link_libraries(garmentsketch_catch_main PUBLIC Catch2::Catch2)

set(GS_SHARED_BODIES ${PROJECT_SOURCE_DIR}/../shared/bodies)
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${test_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE garmentsketch_catch_main garmentsketch_engine
    garmentsketch_warnings)
  if(name MATCHES "_gpu$")
    target_link_libraries(${name} PRIVATE garmentsketch_compute)
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    GS_SHARED_BODIES="${GS_SHARED_BODIES}" GS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  # A hang (a deadlock) fails after 15 minutes rather than CTest's default 25.
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "VK_LOADER_DEBUG=none" TIMEOUT 900)
endforeach()

add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:garmentsketch>
  ${PROJECT_SOURCE_DIR})

# The viewer's session library, driven without a window.
target_link_libraries(test_session PRIVATE garmentsketch_session)
# The viewer test drives garmentsketch-viewer under Xvfb; without GLFW it reports a skip.
target_link_libraries(test_viewer PRIVATE nlohmann_json::nlohmann_json)
if(TARGET garmentsketch-viewer)
  target_compile_definitions(test_viewer PRIVATE
    GS_VIEWER_EXE="$<TARGET_FILE:garmentsketch-viewer>")
  add_dependencies(test_viewer garmentsketch-viewer)
endif()
# The same viewer driven through its real window with xdotool (exit 77 = skipped).
if(TARGET garmentsketch-viewer)
  add_test(NAME viewer_xdotool COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_viewer_xdotool.sh
    $<TARGET_FILE:garmentsketch-viewer> $<TARGET_FILE:garmentsketch>)
  set_tests_properties(viewer_xdotool PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
    ENVIRONMENT "VK_LOADER_DEBUG=none;GS_GLTF_VALIDATOR_DIR=${PROJECT_SOURCE_DIR}/build-tools/npm;GS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  add_test(NAME viewer_xdotool_gpu COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_viewer_xdotool.sh
    $<TARGET_FILE:garmentsketch-viewer> $<TARGET_FILE:garmentsketch> --gpu)
  set_tests_properties(viewer_xdotool_gpu PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
    ENVIRONMENT "VK_LOADER_DEBUG=none;GS_GLTF_VALIDATOR_DIR=${PROJECT_SOURCE_DIR}/build-tools/npm;GS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()

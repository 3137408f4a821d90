# gs_embed_shaders(TARGET shader.comp ...)
# Compiles each GLSL compute shader with glslangValidator at build time into a C header holding a
# `const uint32_t k<Name>Spv[]` array (Name = file stem in UpperCamelCase) under
# ${CMAKE_CURRENT_BINARY_DIR}/shaders/, and adds that folder to TARGET's include path. A shader that
# fails to compile fails the build. Dependencies on #included headers come from glslang's depfile.
function(gs_embed_shaders target)
  set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/shaders)
  file(MAKE_DIRECTORY ${out_dir})
  set(headers)
  foreach(src ${ARGN})
    get_filename_component(abs ${src} ABSOLUTE)
    get_filename_component(stem ${src} NAME_WE)
    string(REPLACE "_" ";" parts ${stem})
    set(camel "")
    foreach(part ${parts})
      string(SUBSTRING ${part} 0 1 first)
      string(TOUPPER ${first} first)
      string(SUBSTRING ${part} 1 -1 rest)
      string(APPEND camel ${first}${rest})
    endforeach()
    set(header ${out_dir}/${stem}.spv.h)
    add_custom_command(
      OUTPUT ${header}
      COMMAND ${GLSLANG_VALIDATOR} --target-env vulkan1.2 -Os
              -I${PROJECT_SOURCE_DIR}/compute/shaders -I${PROJECT_SOURCE_DIR}/engine/shared
              --vn k${camel}Spv --depfile ${header}.d -o ${header} ${abs}
      DEPENDS ${abs}
      DEPFILE ${header}.d
      COMMENT "Compiling shader ${stem}"
      VERBATIM)
    list(APPEND headers ${header})
  endforeach()
  add_custom_target(${target}_shaders DEPENDS ${headers})
  add_dependencies(${target} ${target}_shaders)
  target_include_directories(${target} PRIVATE ${out_dir})
endfunction()

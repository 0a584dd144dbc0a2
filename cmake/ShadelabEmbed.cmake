# shadelab_embed_shaders(TARGET DIR): compiles every file below DIR into TARGET as a table of
# {relative path, contents}, so the installed binary needs no shader files beside it.
function(shadelab_embed_shaders target dir)
  file(GLOB_RECURSE files CONFIGURE_DEPENDS RELATIVE ${dir} ${dir}/*.glsl ${dir}/*.vert ${dir}/*.frag
       ${dir}/*.comp ${dir}/*.brdf ${dir}/*.h)
  list(SORT files)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_shaders.cpp)
  set(deps)
  foreach(f ${files})
    list(APPEND deps ${dir}/${f})
  endforeach()
  string(REPLACE ";" "|" files_arg "${files}")
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DDIR=${dir} -DOUT=${out} -DFILES=${files_arg} -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
    DEPENDS ${deps} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
    COMMENT "Embedding shaders" VERBATIM)
  target_sources(${target} PRIVATE ${out})
endfunction()

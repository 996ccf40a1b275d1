# One folder per stage, mirroring src/popslam/<stage>/.
foreach(stage core geometry io eval synth segment lines popup backend place mapping direct pipeline cli install)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt)
    add_subdirectory(${stage})
  endif()
endforeach()

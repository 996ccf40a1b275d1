# Stages in layering order: a stage may link only stages listed before it.
set(POPSLAM_STAGES core geometry io eval synth segment lines popup backend
                   place mapping direct pipeline)

add_library(popslam INTERFACE)
add_library(popslam::popslam ALIAS popslam)
foreach(stage IN LISTS POPSLAM_STAGES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt)
    add_subdirectory(${stage})
    target_link_libraries(popslam INTERFACE popslam_${stage})
  endif()
endforeach()
install(TARGETS popslam EXPORT popslamTargets)
